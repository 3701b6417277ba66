#pragma once

// The ROS side of burrow_sim_node (C++17, see bag_recorder.h): the simulated robot's clock on
// /clock, its estimated pose on /tf (map -> base_link) and sensor mount on /tf_static, its
// clouds on /points, the commands from cmd_vel, and the mapping node's ~mapped and ~state,
// which the simulator waits for so that it runs in lockstep with the node (docs/ros.md).
// No ROS header in this one.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "burrow/sensor/point_cloud.h"

namespace burrow::ros {

struct SimNodeParams {
  std::string world = "demo_tunnel";
  std::string robot = "wheeled";
  std::uint64_t seed = 1;
  double max_sim_time_s = 3600.0;
  bool perfect_localization = false;
  std::string out = "out/sim";        // report.json
  std::string node = "/burrow_node";  // the mapping node's name: its ~mapped and ~state
  double wait_timeout_s = 30.0;       // wall seconds to wait for the node, then give up
};

// ros::init for burrow_sim_node, then its private parameters (~world, ~robot, ~seed,
// ~max_sim_time, ~perfect_localization, ~out, ~node, ~wait_timeout). Throws
// std::invalid_argument naming a parameter of the wrong type.
SimNodeParams init_sim_node(int argc, char** argv);

struct SimCommand {
  double linear = 0.0, angular = 0.0;
};

class SimRosBridge {
 public:
  explicit SimRosBridge(const SimNodeParams& params);
  ~SimRosBridge();
  SimRosBridge(const SimRosBridge&) = delete;
  SimRosBridge& operator=(const SimRosBridge&) = delete;

  // Waits (wall time) for the node to subscribe to the clouds; false after the timeout.
  bool wait_for_node(double timeout_s);
  void publish_mount(const sensor::Pose& base_to_sensor);  // /tf_static, once
  void publish_pose(double t_s, const sensor::Pose& map_to_base);
  void publish_cloud(double t_s, const sensor::PointCloud& cloud);
  // /clock at control tick `tick` of `period_ns` each: exact nanoseconds, so that a timer of the
  // same period in the node fires at every tick (kSimEpochS + t as a double is off by up to a
  // tenth of a microsecond).
  void publish_clock(std::int64_t tick, std::int64_t period_ns);
  // Until the node's ~mapped says the cloud at t_s is mapped; false after the timeout.
  bool wait_mapped(double t_s, double timeout_s);
  // The sim time of the last cloud ~mapped reported (-1e300 before the first).
  double last_mapped_s() const;
  // The first cmd_vel that arrives after the last call (a new one per clock tick); nothing
  // after the timeout.
  std::optional<SimCommand> wait_command(double timeout_s);
  // The last cmd_vel received (zero before the first).
  SimCommand last_command() const;
  // The node's last ~state ("" before the first).
  std::string node_state();
  bool ok() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace burrow::ros
