#pragma once

// The node's parameters (private namespace ~, read from the parameter server at start-up by
// bridge/node.h), with the names and defaults of the CLI's options. offline_map.h turns them into
// the explorer configuration, which is the one a mission with the same options uses
// (mission::explorer_config). Plain C++17: included by the ROS side too.

#include <optional>
#include <string>

namespace burrow::ros {

struct NodeParams {
  // Topics and frames.
  std::string cloud_topic = "/points";
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  double tf_timeout_s = 0.5;  // wait this long for map -> cloud frame, then drop the cloud
  int queue_size = 1000;      // cloud subscriber queue: large, so a replay loses nothing
  // "mapping": build the map and publish it; "exploration": also plan and publish cmd_vel.
  std::string mode = "mapping";
  // Mapping (the CLI's --resolution, --storage, --robot, --gmax, --robot-radius, --local-only).
  double resolution = 0.075;  // map::kDefaultResolution (checked in offline_map.cc)
  std::string storage = "tiled";
  std::string robot = "wheeled";
  std::optional<double> gmax;          // default: the robot profile's
  std::optional<double> robot_radius;  // default: the robot profile's
  std::optional<double> window;        // window half extent, m; default: the mission's
  bool local_only = false;
  std::string strategy = "paper";       // the CLI's --strategy: paper, nearest or tour
  double fusion_conflict_sigmas = 3.0;  // map::FusionConfig::conflict_sigmas; 0: the paper's update
  double control_rate_hz = 20.0;        // cmd_vel rate in exploration mode (the mission's 0.05 s)
  // Outputs.
  int elevation_every = 10;  // publish the elevation cloud after every n-th integrated cloud
  std::string save_path = "map.burrow";  // ~save_map writes here (read at each call)
};

// Throws std::invalid_argument naming the parameter (~name) for a value out of range, an unknown
// storage, robot or mode.
void validate(const NodeParams& p);

}  // namespace burrow::ros
