// burrow_node: the ROS 1 node (docs/ros.md). Reads its parameters, builds the mapping they name
// and spins. C++17, as everything that includes ROS headers (see src/ros/bridge/).
#include <ros/ros.h>

#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include "burrow/ros/mapping_backend.h"
#include "ros_node.h"

namespace {

// SIGTERM (a supervisor's stop, `kill`) ends the node as SIGINT and `rosnode kill` do: spin
// returns and the shutdown save runs. requestShutdown only sets a flag.
void on_sigterm(int) {
  ros::requestShutdown();
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "burrow_node");
  std::signal(SIGTERM, on_sigterm);
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const burrow::ros::NodeParams params = burrow::ros::read_node_params(private_nh);
    std::string resumed;
    const auto backend = burrow::ros::make_mapping_backend(params, &resumed);
    if (params.resume) {
      if (resumed.empty()) {
        ROS_INFO("burrow_node: nothing saved at %s to resume: a new map",
                 (params.resume_path.empty() ? params.save_path : params.resume_path).c_str());
      } else {
        ROS_INFO("burrow_node: %s", resumed.c_str());
      }
    }
    burrow::ros::RosMappingNode node(nh, private_nh, params, *backend);
    ROS_INFO("burrow_node: %s mode, storage %s, robot %s, resolution %.3f m, clouds on %s",
             params.mode.c_str(), params.storage.c_str(), params.robot.c_str(), params.resolution,
             params.cloud_topic.c_str());
    node.run();
    // After spin, ROS's logging is shut down.
    if (params.autosave_period_s > 0.0) {
      std::fprintf(stderr, "burrow_node: %s\n", node.save_now("shutdown").c_str());
    }
    std::fprintf(stderr, "burrow_node: %s\n", burrow::ros::describe(node.counters()).c_str());
  } catch (const std::exception& e) {
    ROS_FATAL("burrow_node: %s", e.what());
    return 2;
  }
  return 0;
}
