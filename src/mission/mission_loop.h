#pragma once

// The loop a simulated mission runs, one control period at a time, shared by `burrow explore`
// (the explorer steers) and `burrow soak` (a scripted tour steers):
//
//   scan_if_due()    the sensor's cloud at the true pose, integrated with the estimated pose
//                    (mapping, terrain processes, frontiers, clusters, memory) and the explorer's
//                    decision step: the per-scan work, timed (wall and thread CPU time);
//   sample_if_due()  every coverage period of sim time: coverage against the ground truth (of
//                    the map, and of what the sensor measured placed with the true pose) and
//                    one row of the time series (known cells, map and resident memory, the
//                    latency of the scans since the previous row);
//   move(cmd)        the robot's motion for one control period under the command;
//   end_tick()       the localization follows the motion, time advances.
//
// Whoever owns the loop chooses the command between sample_if_due() and move(), and reacts to
// the outcome (blocked, stuck, finished) between move() and end_tick() or after it.

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "burrow/control/pose2.h"
#include "burrow/explore/replay.h"
#include "burrow/mission/efficiency.h"
#include "burrow/mission/mission.h"
#include "burrow/mission/observed_area.h"
#include "burrow/mission/simulation.h"
#include "burrow/sim/robot_motion.h"

namespace burrow::mission {

/// Resident set size of this process (Linux /proc/self/statm), or 0 where there is none.
inline std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return 0;
  return pages_resident * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

/// CPU time of the calling thread, ms: what a scan cost, whatever else the machine ran.
inline double thread_cpu_ms() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

/// The per-scan work's latency: integrate + decide.
struct ScanLatency {
  double wall_ms = 0.0;
  double cpu_ms = 0.0;
};

/// Nearest-rank percentile (the ceil(q n)-th smallest) of a sorted, non-empty sequence.
inline double sorted_percentile(const std::vector<double>& sorted, double q) {
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

/// One row of the time series.
struct SeriesRow {
  double sim_time_s = 0.0;
  double distance_m = 0.0;
  std::size_t known_cells = 0;
  std::size_t map_bytes = 0;
  std::size_t resident_bytes = 0;
  double coverage = 0.0;
  /// The scans since the previous row (0 for none: the latencies are then 0): wall ms p50, p99,
  /// max, and thread CPU ms p99.
  std::size_t window_scans = 0;
  double step_ms_p50 = 0.0;
  double step_ms_p99 = 0.0;
  double step_ms_max = 0.0;
  double cpu_ms_p99 = 0.0;
  /// The explorer's global memory, which grows with what the robot has driven and seen.
  std::size_t route_nodes = 0;
  std::size_t remembered_frontiers = 0;
};

/// Where a loop starts: a fresh mission, or the state an autosave recorded.
struct LoopStart {
  double t = 0.0;
  double next_scan = 0.0;
  double next_coverage = 0.0;
  std::int64_t scans = 0;
  double distance_m = 0.0;            ///< driven before this process started
  bool resumed = false;               ///< the localization continues from its restored estimate
  ObservedArea observed;              ///< measured before this process started
  double max_position_error_m = 0.0;  ///< the localization's, before this process started
  EfficiencyTracker efficiency;       ///< the coverage crossings before this process started
};

template <class Explorer>
class MissionLoop {
 public:
  MissionLoop(Simulation& sim, Explorer& explorer, const LoopStart& start = {})
      : sim_(&sim),
        explorer_(&explorer),
        scan_period_(1.0 / sim.scanner().rate_hz()),
        dt_(sim.config().options.control_period_s),
        t_(start.t),
        next_scan_(start.next_scan),
        next_coverage_(start.next_coverage),
        scans_(start.scans),
        distance_before_(start.distance_m),
        observed_(start.observed),
        max_position_error_m_(start.max_position_error_m),
        efficiency_(start.efficiency),
        /// A resumed localization continues from its saved estimate (the robot stands where it
        /// stood), without a drift increment.
        estimate_(start.resumed ? sim.localization().estimate()
                                : sim.localization().update(sim.motion().body_pose())) {}

  /// The scan, when one is due: on_scan (if set) sees it before the map integrates it.
  std::optional<ScanLatency> scan_if_due(const ScanCallback& on_scan = {}) {
    if (!(t_ + 1e-9 >= next_scan_)) return std::nullopt;
    const robot::RobotProfile& profile = sim_->profile();
    const sensor::Pose true_sensor = sim_->motion().sensor_pose();
    const sensor::Pose est_sensor = estimate_ * sim::sensor_mount(profile);
    const auto cloud = sim_->scanner().scan(
        sim_->world(), true_sensor,
        sim_->config().seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(scans_));
    if (on_scan) {
      on_scan({t_, scans_, &cloud, est_sensor, true_sensor, estimate_, sim::sensor_mount(profile)});
    }
    const auto wall0 = Clock::now();
    const double cpu0 = thread_cpu_ms();
    explorer_->integrate(cloud, est_sensor, estimate_planar(), t_);
    explorer_->decide(estimate_planar(), t_);
    const ScanLatency latency{
        std::chrono::duration<double, std::milli>(Clock::now() - wall0).count(),
        thread_cpu_ms() - cpu0};
    window_wall_ms_.push_back(latency.wall_ms);
    window_cpu_ms_.push_back(latency.cpu_ms);
    mark_observed(true_sensor * est_sensor.inverse());
    ++scans_;
    next_scan_ += scan_period_;
    return latency;
  }

  /// A coverage sample and a series row, when one is due.
  bool sample_if_due() {
    if (!(t_ + 1e-9 >= next_coverage_)) return false;
    sample();
    next_coverage_ += sim_->config().coverage_period_s;
    return true;
  }

  /// A coverage sample and a series row now.
  void sample() {
    const sim::GroundTruth& truth = sim_->truth();
    explored_cells_ = 0;
    std::int64_t observed_cells = 0;
    truth.for_each_reachable([&](map::CellIndex c) {
      if (explorer_->map().is_known(c)) ++explored_cells_;
      if (observed_.contains(c)) ++observed_cells;
    });
    coverage_ = static_cast<double>(explored_cells_) / static_cast<double>(truth.reachable_cells());
    observed_coverage_ =
        static_cast<double>(observed_cells) / static_cast<double>(truth.reachable_cells());
    observed_curve_.push_back({t_, observed_coverage_});
    coverage_curve_.push_back({t_, coverage_});
    distance_curve_.push_back({t_, distance_m()});
    efficiency_.add(t_, distance_m(), coverage_, observed_coverage_);
    SeriesRow row;
    row.sim_time_s = t_;
    row.distance_m = distance_m();
    row.known_cells = explorer_->map().known_cells();
    row.map_bytes = explorer_->map().memory().bytes;
    row.resident_bytes = resident_bytes();
    row.coverage = coverage_;
    row.window_scans = window_wall_ms_.size();
    row.route_nodes = explorer_->route_graph().nodes().size();
    row.remembered_frontiers = explorer_->memory().frontiers().size();
    if (!window_wall_ms_.empty()) {
      std::sort(window_wall_ms_.begin(), window_wall_ms_.end());
      std::sort(window_cpu_ms_.begin(), window_cpu_ms_.end());
      row.step_ms_p50 = sorted_percentile(window_wall_ms_, 0.5);
      row.step_ms_p99 = sorted_percentile(window_wall_ms_, 0.99);
      row.step_ms_max = window_wall_ms_.back();
      row.cpu_ms_p99 = sorted_percentile(window_cpu_ms_, 0.99);
      window_wall_ms_.clear();
      window_cpu_ms_.clear();
    }
    series_.push_back(row);
  }

  /// The robot's motion for one control period; counts the steps where a move was refused.
  sim::StepResult move(const control::Twist& cmd) {
    const sim::StepResult step = sim_->motion().step(cmd.linear, cmd.angular, dt_);
    if (step.blocked) ++blocked_steps_;
    return step;
  }

  /// The localization follows the motion; time advances by one control period.
  void end_tick() {
    estimate_ = sim_->localization().update(sim_->motion().body_pose());
    max_position_error_m_ =
        std::max(max_position_error_m_, sim_->localization().position_error().head<2>().norm());
    t_ += dt_;
  }

  MissionProgress progress() const {
    return {t_,           sim_->config().max_sim_time_s, coverage_,
            distance_m(), explorer_->decision_count(),   explorer_->map().known_cells()};
  }

  double t() const { return t_; }
  double next_scan_s() const { return next_scan_; }
  double next_coverage_s() const { return next_coverage_; }
  std::int64_t scans() const { return scans_; }
  double distance_m() const { return distance_before_ + sim_->motion().distance_travelled(); }
  /// The pose the mapping sees (map <- robot base) and its planar part.
  const sensor::Pose& estimate() const { return estimate_; }
  control::Pose2 estimate_planar() const { return explore::planar_pose(estimate_); }
  /// The robot's true planar pose.
  control::Pose2 true_planar() const {
    const sim::RobotState& s = sim_->motion().state();
    return {s.x, s.y, s.yaw};
  }
  double coverage() const { return coverage_; }
  std::int64_t explored_cells() const { return explored_cells_; }
  /// The share of the reachable area the sensor measured, each measurement placed with the true
  /// pose (see ObservedArea), at the last sample.
  double observed_coverage() const { return observed_coverage_; }
  const ObservedArea& observed() const { return observed_; }
  /// The largest horizontal error of the localization's estimate so far.
  double max_position_error_m() const { return max_position_error_m_; }
  /// The report's "localization" object: the estimate's horizontal error now and its largest so
  /// far (metres), and its yaw error now (radians).
  nlohmann::json localization_json() const {
    const sim::DriftingLocalization& loc = sim_->localization();
    return {{"position_error_m", loc.position_error().head<2>().norm()},
            {"max_position_error_m", max_position_error_m_},
            {"yaw_error_rad", loc.yaw_error()}};
  }
  std::int64_t blocked_steps() const { return blocked_steps_; }
  const std::vector<SeriesRow>& series() const { return series_; }
  const std::vector<std::array<double, 2>>& coverage_curve() const { return coverage_curve_; }
  /// observed_coverage() at the same samples.
  const std::vector<std::array<double, 2>>& observed_curve() const { return observed_curve_; }
  /// distance_m() at the same samples.
  const std::vector<std::array<double, 2>>& distance_curve() const { return distance_curve_; }
  /// When coverage and observed coverage first reached 50, 90 and 99 % (over the whole mission,
  /// a resumed one included).
  const EfficiencyTracker& efficiency() const { return efficiency_; }

 private:
  using Clock = std::chrono::steady_clock;

  /// The cells the map just measured, each moved by `to_true` (the true sensor pose times the
  /// inverse of the estimated one) to where its measurement lies in the world. Outside the timed
  /// work: the simulator's bookkeeping, not the robot's.
  void mark_observed(const sensor::Pose& to_true) {
    const map::MapGeometry& g = explorer_->map().geometry();
    for (const map::CellMeasurement& m : explorer_->last_measurements()) {
      const map::Point2 p = g.centre_of(m.index);
      const Eigen::Vector3d w =
          to_true * Eigen::Vector3d(p.x, p.y, static_cast<double>(m.measurement.height));
      if (const auto c = g.try_index_of(w.x(), w.y())) observed_.mark(*c);
    }
  }

  Simulation* sim_;
  Explorer* explorer_;
  double scan_period_;
  double dt_;
  double t_;
  double next_scan_;
  double next_coverage_;
  std::int64_t scans_;
  double distance_before_;
  ObservedArea observed_;
  double max_position_error_m_;
  EfficiencyTracker efficiency_;
  sensor::Pose estimate_;
  double coverage_ = 0.0;
  std::int64_t explored_cells_ = 0;
  double observed_coverage_ = 0.0;
  std::int64_t blocked_steps_ = 0;
  std::vector<double> window_wall_ms_;
  std::vector<double> window_cpu_ms_;
  std::vector<SeriesRow> series_;
  std::vector<std::array<double, 2>> coverage_curve_;
  std::vector<std::array<double, 2>> observed_curve_;
  std::vector<std::array<double, 2>> distance_curve_;
};

}  // namespace burrow::mission
