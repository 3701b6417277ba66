#pragma once

// One simulated exploration mission: the simulator stands in for the robot (world, sensor,
// motion, localization drift) and burrow runs on what the robot would see (mapping, terrain
// processes, exploration, path following). Deterministic from the seed: the same config gives the
// same map and the same report, wall-clock timings aside.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "burrow/explore/config.h"
#include "burrow/map/fusion.h"
#include "burrow/map/storage_kind.h"
#include "burrow/robot/explorer_config.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/sensor/point_cloud.h"
#include "burrow/sim/mesh_loader.h"
#include "burrow/sim/world.h"

namespace burrow::mission {

struct MissionConfig {
  std::string world = "demo_tunnel";  // a built-in world name, or a mesh file
  std::string robot = "wheeled";      // hexapod | wheeled
  map::StorageKind storage = map::StorageKind::kTiled;
  std::uint64_t seed = 1;
  double max_sim_time_s = 3600.0;
  bool perfect_localization = false;
  /// The localization drift's own seed (default: `seed`), so that one world and sensor noise can
  /// be run with other drifts, and a factor on its coefficients (robot::LocalizationDrift: the
  /// random walks and the heading scale error; 0 gives no drift, 2 a tracker twice as bad).
  std::optional<std::uint64_t> drift_seed;
  double drift_scale = 1.0;
  /// What is set on top of the robot profile, as for `burrow map` and the ROS node
  /// (robot::explorer_config): the map's resolution, g_max and radius (the ground truth's too),
  /// the fusion's conflict rule, the control period the simulation steps with, the follower's
  /// pass radius, the global memory, the strategy and its settings.
  robot::ExplorerOptions options;
  sim::UpAxis up = sim::UpAxis::kAuto;  ///< mesh files only
  std::optional<sim::StartPose> start;  ///< default: the world's
  double coverage_period_s = 2.0;       ///< how often coverage is measured (sim time)
  double stuck_after_s = 30.0;          ///< blocked this long while commanded: stuck
  /// Blocked this long while commanded: the robot tells the explorer, which marks the spot
  /// ahead untraversable and replans (again after each further period of being blocked).
  double report_blocked_after_s = 1.0;
  /// The robot's sensor (default: the robot profile's), e.g. a denser camera mode for a benchmark.
  std::optional<robot::SensorSpec> sensor;
  /// Autosave: every this many seconds of WALL-CLOCK time (what a crash loses is real time), at
  /// the end of a scan, the map goes to out_dir/map.burrow and the state a resume needs to
  /// out_dir/resume.json (both written atomically). 0: no autosave.
  double autosave_period_s = 0.0;
  /// Continue the mission an autosave described (out_dir/resume.json of the killed run): its
  /// world, robot, seed, storage, resolution, localization mode and drift, time limit, control
  /// period, fusion conflict rule, approach radii, frontier and travel minimums, strategy,
  /// smoothed paths, tour close looks and early decision distance replace this config's; see
  /// docs/reliability.md for what is restored exactly and what starts afresh.
  std::optional<std::filesystem::path> resume_from;
};

/// A mission that cannot resume: its resume.json cannot be read, is not a resume file, holds a
/// field that is missing, of the wrong type or out of range, or does not match its map file.
/// An std::invalid_argument, as every fault of the user's input (the CLI's exit code 2).
class ResumeError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
  /// "cannot resume from '<file>': <why>".
  static ResumeError in(const std::filesystem::path& file, const std::string& why);
};

struct MissionProgress {
  double sim_time_s = 0.0;
  double max_sim_time_s = 0.0;
  double coverage = 0.0;
  double distance_m = 0.0;
  std::int64_t decisions = 0;
  std::size_t known_cells = 0;
};

struct TrajectorySample {
  double t = 0.0;
  double x = 0.0, y = 0.0, z = 0.0, yaw = 0.0;     ///< true pose
  double est_x = 0.0, est_y = 0.0, est_yaw = 0.0;  ///< what the mapping saw
};

struct MissionResult {
  nlohmann::json report;  ///< the fields of report.json
  std::vector<TrajectorySample> trajectory;
};

using ProgressCallback = std::function<void(const MissionProgress&)>;

/// What the robot's sensor produced at one scan, as a recorder sees it (for example to write a
/// rosbag): the cloud in the sensor frame and the poses the mapping used and the simulator knew.
struct ScanRecord {
  double t = 0.0;                             ///< sim time, s
  std::int64_t index = 0;                     ///< 0, 1, 2, ... in scan order
  const sensor::PointCloud* cloud = nullptr;  ///< sensor frame
  sensor::Pose est_sensor_pose;               ///< map <- sensor, as localization estimated it
  sensor::Pose true_sensor_pose;              ///< map <- sensor, ground truth
  sensor::Pose est_body_pose;                 ///< map <- robot base, estimated
  sensor::Pose sensor_mount;                  ///< robot base <- sensor (fixed)
};
using ScanCallback = std::function<void(const ScanRecord&)>;

/// Throws std::invalid_argument naming the value when one is out of range (time limit, control,
/// coverage and blocked periods, g_max, radii, autosave period).
void validate(const MissionConfig& config);

/// The seed the localization drift is drawn from: the config's drift seed, else its seed.
inline std::uint64_t drift_seed_of(const MissionConfig& config) {
  return config.drift_seed.value_or(config.seed);
}

/// The explorer configuration a mission runs with: robot::explorer_config of the mission's robot
/// profile (mission_profile: the sensor option applied) and the config's options, so a replay of
/// a recorded mission maps exactly as the mission did. Throws std::invalid_argument for an unknown
/// robot or options out of range.
explore::ExplorerConfig explorer_config(const MissionConfig& config);
explore::ExplorerConfig explorer_config(const MissionConfig& config,
                                        const robot::RobotProfile& profile);

/// Runs the mission and writes its outputs into out_dir (report.json, report.html, map.npy,
/// map_variance.npy, map.png, trajectory.csv, map.burrow). Throws std::invalid_argument for a
/// bad config (unknown world or robot, out-of-range values), ResumeError (one of them) for a
/// resume that cannot go on, and std::runtime_error for a world file that cannot be read.
/// `on_scan`, when set, is called for every scan before the map integrates it.
MissionResult run_mission(const MissionConfig& config, const std::filesystem::path& out_dir,
                          const ProgressCallback& progress = {}, const ScanCallback& on_scan = {});

}  // namespace burrow::mission
