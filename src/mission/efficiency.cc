#include "burrow/mission/efficiency.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace burrow::mission {
namespace {

constexpr std::array<const char*, kEfficiencyThresholds.size()> kNames{"50", "90", "99"};

void record(CoverageCrossings& c, double value, double t, double distance) {
  for (std::size_t k = 0; k < kEfficiencyThresholds.size(); ++k) {
    if (!c.at[k] && value >= kEfficiencyThresholds[k]) c.at[k] = {t, distance};
  }
}

nlohmann::json crossings_json(const CoverageCrossings& c) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < kEfficiencyThresholds.size(); ++k) {
    const std::string n = kNames[k];
    j["t" + n + "_s"] = c.at[k] ? nlohmann::json(c.at[k]->t_s) : nlohmann::json(nullptr);
    j["distance_t" + n + "_m"] =
        c.at[k] ? nlohmann::json(c.at[k]->distance_m) : nlohmann::json(nullptr);
  }
  return j;
}

CoverageCrossings crossings_from_json(const nlohmann::json& j) {
  CoverageCrossings c;
  for (std::size_t k = 0; k < kEfficiencyThresholds.size(); ++k) {
    const std::string n = kNames[k];
    const nlohmann::json& t = j.at("t" + n + "_s");
    const nlohmann::json& d = j.at("distance_t" + n + "_m");
    if (t.is_null() != d.is_null()) {
      throw std::invalid_argument("efficiency: T" + n + " has a time but no distance or back");
    }
    if (t.is_null()) continue;
    const double tv = t.get<double>(), dv = d.get<double>();
    if (!(std::isfinite(tv) && std::isfinite(dv) && tv >= 0.0 && dv >= 0.0)) {
      throw std::invalid_argument("efficiency: T" + n + " is not a time and distance >= 0");
    }
    // A higher threshold is reached no earlier than a lower one.
    if (k > 0 && (!c.at[k - 1] || tv < c.at[k - 1]->t_s)) {
      throw std::invalid_argument("efficiency: T" + n + " before a lower threshold's");
    }
    c.at[k] = CoverageCrossings::Crossing{tv, dv};
  }
  return c;
}

}  // namespace

void EfficiencyTracker::add(double t_s, double distance_m, double coverage,
                            double observed_coverage) {
  if (!(std::isfinite(t_s) && std::isfinite(distance_m) && std::isfinite(coverage) &&
        std::isfinite(observed_coverage))) {
    throw std::invalid_argument("EfficiencyTracker::add: a value is not finite");
  }
  if (t_s < last_t_s_ || distance_m < last_distance_m_) {
    throw std::invalid_argument("EfficiencyTracker::add: samples must come in time order");
  }
  last_t_s_ = t_s;
  last_distance_m_ = distance_m;
  record(coverage_, coverage, t_s, distance_m);
  record(observed_, observed_coverage, t_s, distance_m);
}

nlohmann::json EfficiencyTracker::report_json(double end_s, double end_distance_m) const {
  const auto& t99 = observed_.at.back();
  return {{"coverage", crossings_json(coverage_)},
          {"observed_coverage", crossings_json(observed_)},
          {"end_s", end_s},
          {"end_distance_m", end_distance_m},
          {"end_over_t99_observed",
           t99 && t99->t_s > 0.0 ? nlohmann::json(end_s / t99->t_s) : nlohmann::json(nullptr)}};
}

nlohmann::json EfficiencyTracker::to_json() const {
  return {{"coverage", crossings_json(coverage_)},
          {"observed_coverage", crossings_json(observed_)},
          {"last_t_s", last_t_s_},
          {"last_distance_m", last_distance_m_}};
}

EfficiencyTracker EfficiencyTracker::from_json(const nlohmann::json& j) {
  EfficiencyTracker e;
  try {
    e.coverage_ = crossings_from_json(j.at("coverage"));
    e.observed_ = crossings_from_json(j.at("observed_coverage"));
    e.last_t_s_ = j.at("last_t_s").get<double>();
    e.last_distance_m_ = j.at("last_distance_m").get<double>();
  } catch (const nlohmann::json::exception& x) {
    throw std::invalid_argument(std::string("efficiency: ") + x.what());
  }
  if (!(std::isfinite(e.last_t_s_) && std::isfinite(e.last_distance_m_) && e.last_t_s_ >= 0.0 &&
        e.last_distance_m_ >= 0.0)) {
    throw std::invalid_argument("efficiency: the last sample is not a time and distance >= 0");
  }
  for (const CoverageCrossings* c : {&e.coverage_, &e.observed_}) {
    for (const auto& x : c->at) {
      if (x && (x->t_s > e.last_t_s_ || x->distance_m > e.last_distance_m_)) {
        throw std::invalid_argument("efficiency: a crossing after the last sample");
      }
    }
  }
  return e;
}

}  // namespace burrow::mission
