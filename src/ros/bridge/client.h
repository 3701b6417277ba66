#pragma once

// A roscpp client in the calling process, for tools and tests that talk to a running burrow_node
// (the C++20 side cannot include ROS headers, see bag_recorder.h). ROS allows one node per
// process: init_client() once, before anything else here.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace burrow::ros {

// ros::init with an anonymous name, no SIGINT handler; the master is ROS_MASTER_URI's.
void init_client(const std::string& name);

// Whether the master answers now.
bool master_is_up();

// Sets a boolean on the parameter server (e.g. /use_sim_time before the nodes start).
void set_param(const std::string& name, bool value);

struct TriggerResult {
  bool success = false;
  std::string message;
};

// Calls the std_srvs/Trigger service `name`, waiting up to `timeout_s` for it to exist; nothing
// when it does not appear or the call fails.
std::optional<TriggerResult> call_trigger(const std::string& name, double timeout_s);

// The PointCloud2 messages published on a topic, recorded from construction on by a
// subscriber with its own spinner thread: layout and bytes, no ROS type in the interface.
struct ReceivedCloud {
  std::uint32_t width = 0, height = 0, point_step = 0;
  std::vector<std::string> fields;  // names, in message order
  std::vector<std::uint8_t> data;
};
class CloudRecorder {
 public:
  explicit CloudRecorder(const std::string& topic);
  ~CloudRecorder();
  CloudRecorder(const CloudRecorder&) = delete;
  CloudRecorder& operator=(const CloudRecorder&) = delete;
  // What arrived so far, oldest first.
  std::vector<ReceivedCloud> received() const;
  // Whether a publisher is connected.
  bool connected() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The key-value pairs of the first status on /diagnostics whose name contains `name`, waiting
// up to `timeout_s` for one; nothing when none arrives.
std::optional<std::vector<std::pair<std::string, std::string>>> wait_for_diagnostics(
    const std::string& name, double timeout_s);

void shutdown_client();

}  // namespace burrow::ros
