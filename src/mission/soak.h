#pragma once

// The soak: a long simulated run that drives a scripted tour (sim::Tour: far targets on the
// world's reachable floor, paths planned on the ground truth, followed in the true frame) while
// burrow does every scan exactly what it does in a mission (the shared MissionLoop: integrate
// the cloud with the drifting pose, terrain processes, frontiers, clusters, memory, the
// explorer's decision step). Only the motion goal comes from the tour, so the memory and the
// per-scan latency measured are the mission's. The explorer's own path is never driven, so it
// decides every T_exp (exploration_period_s).
//
// It records the mission's time series and judges it (see SoakCriteria and docs/reliability.md):
// bytes per known cell flat, resident memory growing with the map only, p99 latency flat.

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "burrow/mission/mission.h"
#include "burrow/sim/tour.h"

namespace burrow::mission {

/// What "flat" means. The half-way row is the first series row at or beyond half the distance
/// driven; the tenths are tenths of the target distance.
struct SoakCriteria {
  /// Bytes per known cell (map memory / known cells) in every row of the last half at most this
  /// fraction above its value at the half-way row.
  double bytes_per_cell_rise = 0.10;
  /// Resident memory growth minus map memory growth from the half-way row to the last row, MiB.
  double unexplained_rss_mib = 16.0;
  /// p99 step latency (wall) of the scans in the last tenth at most this many times the median
  /// of the tenths' p99 (the first tenth, from an empty map, is no reference on its own).
  double p99_ratio = 1.5;
};

struct SoakConfig {
  /// World, robot, storage, seed, localization, resolution, periods. Its max_sim_time_s is
  /// replaced by max_sim_time_s below; autosave and resume do not apply.
  MissionConfig mission;
  double distance_m = 10'000.0;  ///< the run ends when the robot has driven this far
  /// Sim time limit; default: five times the distance at the robot's top speed.
  std::optional<double> max_sim_time_s;
  /// The tour; its seed is derived from mission.seed.
  sim::TourConfig tour;
  SoakCriteria criteria;
};

struct SoakProgress {
  double sim_time_s = 0.0;
  double distance_m = 0.0;
  double target_distance_m = 0.0;
  std::size_t known_cells = 0;
  std::size_t resident_bytes = 0;
  std::int64_t legs = 0;
};
using SoakProgressCallback = std::function<void(const SoakProgress&)>;

struct SoakResult {
  nlohmann::json report;             ///< soak.json
  std::vector<std::string> verdict;  ///< one line per criterion, then the overall line
  bool flat = false;                 ///< every criterion met
};

/// Runs the soak and writes out_dir/soak.json and out_dir/soak.csv (the series). Throws
/// std::invalid_argument for a bad config (as run_mission, and a distance that is not positive).
SoakResult run_soak(const SoakConfig& config, const std::filesystem::path& out_dir,
                    const SoakProgressCallback& progress = {});

}  // namespace burrow::mission
