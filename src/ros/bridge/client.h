#pragma once

// A roscpp client in the calling process, for tools and tests that talk to a running burrow_node
// (the C++20 side cannot include ROS headers, see bag_recorder.h). ROS allows one node per
// process: init_client() once, before anything else here.

#include <optional>
#include <string>

namespace burrow::ros {

// ros::init with an anonymous name, no SIGINT handler; the master is ROS_MASTER_URI's.
void init_client(const std::string& name);

// Whether the master answers now.
bool master_is_up();

struct TriggerResult {
  bool success = false;
  std::string message;
};

// Calls the std_srvs/Trigger service `name`, waiting up to `timeout_s` for it to exist; nothing
// when it does not appear or the call fails.
std::optional<TriggerResult> call_trigger(const std::string& name, double timeout_s);

void shutdown_client();

}  // namespace burrow::ros
