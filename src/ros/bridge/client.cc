#include "ros/bridge/client.h"

#include <ros/ros.h>
#include <std_srvs/Trigger.h>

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

std::optional<TriggerResult> call_trigger(const std::string& name, double timeout_s) {
  // Started explicitly: a node started by its first NodeHandle shuts down with its last one,
  // which ros::service::call destroys after each call.
  if (!::ros::isStarted()) ::ros::start();
  if (!::ros::service::waitForService(name, ::ros::Duration(timeout_s))) return std::nullopt;
  std_srvs::Trigger srv;
  if (!::ros::service::call(name, srv)) return std::nullopt;
  return TriggerResult{srv.response.success != 0, srv.response.message};
}

void shutdown_client() {
  if (::ros::isStarted()) ::ros::shutdown();
}

}  // namespace burrow::ros
