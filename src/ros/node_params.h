#pragma once

// The node's parameters (private namespace ~, read from the parameter server at start-up by
// bridge/node.h), with the names and defaults of the CLI's options. offline_map.h turns them into
// the explorer configuration through robot::explorer_config, as a mission with the same options
// does. Plain C++17: included by the ROS side too.

#include <optional>
#include <string>

#include "burrow/map/fusion_defaults.h"

namespace burrow::ros {

struct NodeParams {
  /// Topics and frames.
  std::string cloud_topic = "/points";
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  double tf_timeout_s = 0.5;  ///< wait this long for map -> cloud frame, then drop the cloud
  /// Clouds received and not yet mapped wait in a queue of at most queue_size; when it is full,
  /// `overflow` decides which are dropped: "drop_oldest", or "keep_every" (from half full on,
  /// every keep_every-th arriving cloud is kept). Each dropped cloud is counted
  /// (ros/cloud_queue.h).
  int queue_size = 100;
  std::string overflow = "drop_oldest";
  int keep_every = 2;
  double diagnostic_period_s = 1.0;  ///< ~diagnostics: /diagnostics at most this often
  /// "mapping": build the map and publish it; "exploration": also plan and publish cmd_vel.
  std::string mode = "mapping";
  /// Mapping (the CLI's --resolution, --storage, --robot, --gmax, --robot-radius, --local-only).
  double resolution = 0.075;  ///< map::kDefaultResolution (checked in offline_map.cc)
  std::string storage = "tiled";
  std::string robot = "wheeled";
  std::optional<double> gmax;          ///< default: the robot profile's
  std::optional<double> robot_radius;  ///< default: the robot profile's
  std::optional<double> window;        ///< window half extent, m; default: the mission's
  bool local_only = false;
  /// The CLI's --strategy: paper, nearest or tour. Not set: default_strategy(local_only).
  std::string strategy = "tour";
  double fusion_conflict_sigmas =
      map::kDefaultConflictSigmas;  ///< map::FusionConfig::conflict_sigmas; 0: the paper's update
  double control_rate_hz = 20.0;    ///< cmd_vel rate in exploration mode (the mission's 0.05 s)
  /// Outputs.
  int elevation_every = 10;  ///< publish the elevation cloud after every n-th integrated cloud
  std::string save_path = "map.burrow";  // ~save_map writes here (read at each call)
  /// The autosave: every autosave_period_s of wall time (0: never) and at shutdown, the map (and
  /// the explorer's memory in exploration mode) to save_path, the save it replaces kept as
  /// `<save_path>.previous` (ros/node_save.h).
  double autosave_period_s = 30.0;
  /// At start-up, continue the save at resume_path (empty: save_path): its map, and its
  /// explorer memory in exploration mode. Nothing there: a new map. A save that does not check
  /// out: the node refuses to start and leaves the files as they are.
  bool resume = false;
  std::string resume_path;
  /// After a resume, clouds stamped at or before the save's last cloud are skipped (counted as
  /// skipped_as_saved): a recording played again from its start continues the map where the
  /// save ended instead of fusing what it holds a second time. Off for a source whose clock
  /// starts again from zero (a restarted simulator) while the map should go on.
  bool skip_saved_clouds = true;
};

/// ~strategy when the parameter is not set: "tour", or "paper" with ~local_only (the other
/// strategies need the global memory), as the CLI chooses.
std::string default_strategy(bool local_only);

/// Throws std::invalid_argument naming the parameter (~name) for a value out of range, an unknown
/// storage, robot or mode.
void validate(const NodeParams& p);

}  // namespace burrow::ros
