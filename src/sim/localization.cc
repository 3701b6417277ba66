#include "burrow/sim/localization.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace burrow::sim {
namespace {

void require_non_negative(double value, const char* name) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    throw std::invalid_argument(std::string("localization drift: ") + name +
                                " must be finite and >= 0, got " + std::to_string(value));
  }
}

double yaw_of(const Eigen::Matrix3d& r) {
  return std::atan2(r(1, 0), r(0, 0));
}

// A standard normal from the Box-Muller transform of two 53-bit uniforms. Written out rather
// than std::normal_distribution, whose algorithm differs between standard libraries: the same
// seed gives the same drift everywhere.
double standard_normal(std::mt19937_64& rng) {
  constexpr double kScale = 1.0 / 9007199254740992.0;                   // 2^-53
  const double u1 = (static_cast<double>(rng() >> 11) + 1.0) * kScale;  // (0, 1]
  const double u2 = static_cast<double>(rng() >> 11) * kScale;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// The scale error is drawn from a generator of its own, so that the random walks' draws (and with
// them every track of a drift without a scale error) are those of the seed alone.
double draw_scale(double sd, std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x5ca1e5ca1e5ca1e5ULL);
  return sd * standard_normal(rng);
}

}  // namespace

DriftingLocalization::DriftingLocalization(const robot::LocalizationDrift& drift,
                                           std::uint64_t seed, bool perfect)
    : drift_(drift), perfect_(perfect), rng_(seed) {
  require_non_negative(drift.yaw_scale_sd, "yaw_scale_sd");
  yaw_scale_ = draw_scale(drift.yaw_scale_sd, seed);
  require_non_negative(drift.position_per_m, "position_per_m");
  require_non_negative(drift.yaw_per_rad, "yaw_per_rad");
  require_non_negative(drift.yaw_per_m, "yaw_per_m");
  require_non_negative(drift.height_per_m, "height_per_m");
  require_non_negative(drift.revisit_radius_m, "revisit_radius_m");
  if (drift.revisit_radius_m > 0.0) {
    if (!(std::isfinite(drift.anchor_spacing_m) && drift.anchor_spacing_m > 0.0)) {
      throw std::invalid_argument(
          "localization drift: anchor_spacing_m must be finite and > 0, got " +
          std::to_string(drift.anchor_spacing_m));
    }
    if (!(std::isfinite(drift.realign_m) && drift.realign_m > 0.0)) {
      throw std::invalid_argument("localization drift: realign_m must be finite and > 0, got " +
                                  std::to_string(drift.realign_m));
    }
    // A query reaches at most the revisit radius (or the spacing): it touches 3 x 3 buckets.
    bucket_m_ = std::max(drift.revisit_radius_m, drift.anchor_spacing_m);
  }
}

std::int64_t DriftingLocalization::bucket_of(double v) const {
  // Poses are guarded to lie within 100 km of the origin, so this stays far inside int64.
  return static_cast<std::int64_t>(std::floor(v / bucket_m_));
}

std::int64_t DriftingLocalization::key_of(std::int64_t bx, std::int64_t by) {
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(bx) << 32) ^
                                   (static_cast<std::uint64_t>(by) & 0xffffffffu));
}

void DriftingLocalization::add_anchor(const Anchor& a) {
  anchors_.push_back(a);
  buckets_[key_of(bucket_of(a.x), bucket_of(a.y))].push_back(static_cast<int>(anchors_.size()) - 1);
}

int DriftingLocalization::nearest_anchor(double x, double y, double radius,
                                         double stamp_before) const {
  int best = -1;
  double best_d2 = radius * radius;
  for (std::int64_t bx = bucket_of(x - radius); bx <= bucket_of(x + radius); ++bx) {
    for (std::int64_t by = bucket_of(y - radius); by <= bucket_of(y + radius); ++by) {
      const auto it = buckets_.find(key_of(bx, by));
      if (it == buckets_.end()) continue;
      for (const int k : it->second) {
        const Anchor& a = anchors_[static_cast<std::size_t>(k)];
        if (!(a.stamp < stamp_before)) continue;
        const double d2 = (a.x - x) * (a.x - x) + (a.y - y) * (a.y - y);
        if (d2 < best_d2 || (d2 == best_d2 && (best < 0 || k < best))) {
          best_d2 = d2;
          best = k;
        }
      }
    }
  }
  return best;
}

double DriftingLocalization::gaussian() {
  return standard_normal(rng_);
}

sensor::Pose DriftingLocalization::update(const sensor::Pose& true_pose) {
  if (!started_) {
    started_ = true;
    last_true_ = true_pose;
    estimate_ = true_pose;
    if (!perfect_ && drift_.revisit_radius_m > 0.0) {
      add_anchor({true_pose.translation().x(), true_pose.translation().y(), 0.0, position_error_,
                  yaw_error_});
    }
    return estimate_;
  }
  const double d = (true_pose.translation() - last_true_.translation()).norm();
  const double signed_turn = std::remainder(
      yaw_of(true_pose.linear()) - yaw_of(last_true_.linear()), 2.0 * std::numbers::pi);
  const double turn = std::abs(signed_turn);
  last_true_ = true_pose;
  distance_ += d;
  turned_ += turn;
  net_turn_ += signed_turn;
  if (perfect_) {
    estimate_ = true_pose;
    return estimate_;
  }
  const double x = true_pose.translation().x(), y = true_pose.translation().y();
  registered_ = false;
  if (drift_.revisit_radius_m > 0.0) {
    // Ground driven over before (not the stretch just driven, whose anchors carry the current
    // error anyway): the scan is registered against the map built there.
    const int a =
        nearest_anchor(x, y, drift_.revisit_radius_m, distance_ - 2.0 * drift_.revisit_radius_m);
    if (a >= 0) {
      registered_ = true;
      const Anchor& anchor = anchors_[static_cast<std::size_t>(a)];
      const double share = std::min(1.0, d / drift_.realign_m);
      position_error_ += share * (anchor.position_error - position_error_);
      yaw_error_ += share * (anchor.yaw_error - yaw_error_);
    }
  }
  if (!registered_) {
    // Independent increments whose variances add up: after D metres and A radians the error has
    // the variances documented on LocalizationDrift, whatever the step sizes.
    const double sd = std::sqrt(d);
    position_error_.x() += drift_.position_per_m * sd * gaussian();
    position_error_.y() += drift_.position_per_m * sd * gaussian();
    position_error_.z() += drift_.height_per_m * sd * gaussian();
    const double yaw_var =
        drift_.yaw_per_rad * drift_.yaw_per_rad * turn + drift_.yaw_per_m * drift_.yaw_per_m * d;
    yaw_error_ += std::sqrt(yaw_var) * gaussian() + yaw_scale_ * signed_turn;
    if (drift_.revisit_radius_m > 0.0 &&
        nearest_anchor(x, y, drift_.anchor_spacing_m, std::numeric_limits<double>::infinity()) <
            0) {
      add_anchor({x, y, distance_, position_error_, yaw_error_});
    }
  }

  estimate_ = sensor::Pose::Identity();
  estimate_.translation() = true_pose.translation() + position_error_;
  estimate_.linear() = Eigen::AngleAxisd(yaw_error_, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                       true_pose.linear();
  return estimate_;
}

namespace {

void put_double(std::ostringstream& out, double v) {
  char b[40];
  std::snprintf(b, sizeof b, " %.17g", v);  // 17 digits: every double reads back exactly
  out << b;
}

void put_pose(std::ostringstream& out, const sensor::Pose& p) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) put_double(out, p.matrix()(r, c));
  }
}

void get_pose(std::istringstream& in, sensor::Pose& p) {
  p = sensor::Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) in >> p.matrix()(r, c);
  }
}

}  // namespace

std::string DriftingLocalization::save_state() const {
  std::ostringstream out;
  out << "drift3 " << (started_ ? 1 : 0);
  put_pose(out, last_true_);
  put_pose(out, estimate_);
  for (int k = 0; k < 3; ++k) put_double(out, position_error_[k]);
  put_double(out, yaw_error_);
  put_double(out, distance_);
  put_double(out, turned_);
  put_double(out, net_turn_);
  put_double(out, yaw_scale_);
  out << ' ' << rng_;
  out << ' ' << (registered_ ? 1 : 0) << ' ' << anchors_.size();
  for (const Anchor& a : anchors_) {
    put_double(out, a.x);
    put_double(out, a.y);
    put_double(out, a.stamp);
    for (int k = 0; k < 3; ++k) put_double(out, a.position_error[k]);
    put_double(out, a.yaw_error);
  }
  return out.str();
}

void DriftingLocalization::restore_state(const std::string& state) {
  std::istringstream in(state);
  std::string tag;
  int started = 0;
  in >> tag >> started;
  DriftingLocalization s = *this;
  get_pose(in, s.last_true_);
  get_pose(in, s.estimate_);
  for (int k = 0; k < 3; ++k) in >> s.position_error_[k];
  in >> s.yaw_error_ >> s.distance_ >> s.turned_;
  // drift1 (written before the scale error) has neither field: no net turn recorded, and the
  // scale error of this track's seed.
  if (tag == "drift2" || tag == "drift3") in >> s.net_turn_ >> s.yaw_scale_;
  in >> s.rng_;
  auto refuse = [] {
    throw std::invalid_argument("localization state is not one save_state() wrote");
  };
  if ((tag != "drift1" && tag != "drift2" && tag != "drift3") || !in ||
      (started != 0 && started != 1)) {
    refuse();
  }
  // drift1 and drift2 (written before the anchors) have none.
  s.anchors_.clear();
  s.buckets_.clear();
  s.registered_ = false;
  if (tag == "drift3") {
    int registered = 0;
    std::size_t count = 0;
    in >> registered >> count;
    if (!in || (registered != 0 && registered != 1)) refuse();
    // Each anchor takes at least 14 characters of text: a count the text cannot hold is refused
    // before anything is allocated for it.
    if (count > state.size() / 14) refuse();
    s.registered_ = registered == 1;
    for (std::size_t k = 0; k < count; ++k) {
      Anchor a;
      in >> a.x >> a.y >> a.stamp >> a.position_error[0] >> a.position_error[1] >>
          a.position_error[2] >> a.yaw_error;
      if (!in || !std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(a.stamp) ||
          !a.position_error.allFinite() || !std::isfinite(a.yaw_error)) {
        refuse();
      }
      s.add_anchor(a);
    }
    std::string rest;
    if (in >> rest) refuse();
  }
  s.started_ = started == 1;
  *this = s;
}

}  // namespace burrow::sim
