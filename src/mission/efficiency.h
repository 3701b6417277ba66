#pragma once

// How fast a mission covered its world (Explore-Bench's measures): the simulated time and the
// distance driven at which coverage first reached 50, 90 and 99 %, for the map's coverage and
// for the observed coverage (what the sensor measured, placed with the true pose), and where the
// mission ended. end / T99(observed) says how long the robot drove on after the reachable ground
// had been seen: 1 is a mission that stops as soon as it is done.

#include <array>
#include <nlohmann/json.hpp>
#include <optional>

namespace burrow::mission {

/// The thresholds, in the order of CoverageCrossings::at.
inline constexpr std::array<double, 3> kEfficiencyThresholds{0.5, 0.9, 0.99};

/// When one coverage measure first reached each threshold.
struct CoverageCrossings {
  struct Crossing {
    double t_s = 0.0;
    double distance_m = 0.0;
    friend bool operator==(const Crossing&, const Crossing&) = default;
  };
  std::array<std::optional<Crossing>, kEfficiencyThresholds.size()> at;

  friend bool operator==(const CoverageCrossings&, const CoverageCrossings&) = default;
};

/// Follows a mission's coverage samples in time order and keeps the first sample at or above
/// each threshold: T_q is the time of the first sample whose coverage is >= q, so it is late by
/// at most one coverage period. Saved with an autosave, so that a resumed mission keeps the
/// crossings of the run before it.
class EfficiencyTracker {
 public:
  /// One sample: sim time, distance driven so far, coverage and observed coverage (each in
  /// [0, 1]). Throws std::invalid_argument for a time or distance before the previous sample's
  /// or a value that is not finite.
  void add(double t_s, double distance_m, double coverage, double observed_coverage);

  const CoverageCrossings& coverage() const { return coverage_; }
  const CoverageCrossings& observed() const { return observed_; }
  /// The last sample's time and distance (0 before the first).
  double last_t_s() const { return last_t_s_; }
  double last_distance_m() const { return last_distance_m_; }

  /// report.json's "efficiency": {"coverage": {"t50_s", "t90_s", "t99_s", "distance_t50_m",
  /// "distance_t90_m", "distance_t99_m"}, "observed_coverage": {...}, "end_s", "end_distance_m",
  /// "end_over_t99_observed"}; a threshold never reached is null, and so is the ratio then.
  /// (A mission adds "counted_from_s": the sim time the crossings were followed from.)
  nlohmann::json report_json(double end_s, double end_distance_m) const;

  /// What resume.json keeps: the crossings and the last sample's time and distance.
  nlohmann::json to_json() const;
  /// Throws std::invalid_argument for a value that is not one to_json() writes.
  static EfficiencyTracker from_json(const nlohmann::json& j);

  friend bool operator==(const EfficiencyTracker&, const EfficiencyTracker&) = default;

 private:
  CoverageCrossings coverage_;
  CoverageCrossings observed_;
  double last_t_s_ = 0.0;
  double last_distance_m_ = 0.0;
};

}  // namespace burrow::mission
