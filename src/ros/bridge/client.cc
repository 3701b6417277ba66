#include "burrow/ros/bridge/client.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>

#include <mutex>

namespace burrow::ros {

void init_client(const std::string& name) {
  int argc = 0;
  ::ros::init(argc, nullptr, name,
              ::ros::init_options::AnonymousName | ::ros::init_options::NoSigintHandler |
                  ::ros::init_options::NoRosout);
}

bool master_is_up() {
  return ::ros::master::check();
}

void set_param(const std::string& name, bool value) {
  ::ros::param::set(name, value);
}

std::optional<TriggerResult> call_trigger(const std::string& name, double timeout_s) {
  // Started explicitly: a node started by its first NodeHandle shuts down with its last one,
  // which ros::service::call destroys after each call.
  if (!::ros::isStarted()) ::ros::start();
  if (!::ros::service::waitForService(name, ::ros::Duration(timeout_s))) return std::nullopt;
  std_srvs::Trigger srv;
  if (!::ros::service::call(name, srv)) return std::nullopt;
  return TriggerResult{srv.response.success != 0, srv.response.message};
}

struct CloudRecorder::State {
  ::ros::CallbackQueue queue;
  std::optional<::ros::NodeHandle> nh;
  ::ros::Subscriber sub;
  std::optional<::ros::AsyncSpinner> spinner;
  mutable std::mutex mutex;
  std::vector<ReceivedCloud> received;
};

CloudRecorder::CloudRecorder(const std::string& topic) : state_(std::make_unique<State>()) {
  if (!::ros::isStarted()) ::ros::start();
  State& s = *state_;
  s.nh.emplace();
  s.nh->setCallbackQueue(&s.queue);
  s.sub = s.nh->subscribe<sensor_msgs::PointCloud2>(
      topic, 1000, [&s](const sensor_msgs::PointCloud2ConstPtr& m) {
        ReceivedCloud c;
        c.width = m->width;
        c.height = m->height;
        c.point_step = m->point_step;
        for (const auto& f : m->fields) c.fields.push_back(f.name);
        c.data = m->data;
        const std::lock_guard<std::mutex> lock(s.mutex);
        s.received.push_back(std::move(c));
      });
  s.spinner.emplace(1, &s.queue);
  s.spinner->start();
}

CloudRecorder::~CloudRecorder() {
  state_->spinner->stop();
  state_->sub.shutdown();
}

std::vector<ReceivedCloud> CloudRecorder::received() const {
  const std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->received;
}

bool CloudRecorder::connected() const {
  return state_->sub.getNumPublishers() > 0;
}

std::optional<std::vector<std::pair<std::string, std::string>>> wait_for_diagnostics(
    const std::string& name, double timeout_s) {
  if (!::ros::isStarted()) ::ros::start();
  ::ros::CallbackQueue queue;
  ::ros::NodeHandle nh;
  nh.setCallbackQueue(&queue);
  std::optional<std::vector<std::pair<std::string, std::string>>> found;
  const ::ros::Subscriber sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10, [&](const diagnostic_msgs::DiagnosticArrayConstPtr& a) {
        for (const auto& status : a->status) {
          if (found || status.name.find(name) == std::string::npos) continue;
          found.emplace();
          for (const auto& kv : status.values) found->emplace_back(kv.key, kv.value);
        }
      });
  const ::ros::WallTime end = ::ros::WallTime::now() + ::ros::WallDuration(timeout_s);
  while (!found && ::ros::WallTime::now() < end) queue.callAvailable(::ros::WallDuration(0.05));
  return found;
}

void shutdown_client() {
  if (::ros::isStarted()) ::ros::shutdown();
}

}  // namespace burrow::ros
