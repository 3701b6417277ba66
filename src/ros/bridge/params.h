#pragma once

// Private parameters from the parameter server, for the nodes (C++17: includes ROS headers).

#include <ros/node_handle.h>

#include <optional>
#include <stdexcept>
#include <string>

namespace burrow::ros {

// `value` from ~name when the parameter is set; std::invalid_argument naming it when it has
// the wrong type.
template <class T>
void read_param(const ::ros::NodeHandle& nh, const std::string& name, T& value) {
  if (nh.hasParam(name) && !nh.getParam(name, value)) {
    throw std::invalid_argument("parameter ~" + name + " has the wrong type");
  }
}
inline void read_param(const ::ros::NodeHandle& nh, const std::string& name,
                       std::optional<double>& value) {
  double v = 0.0;
  read_param(nh, name, v);
  if (nh.hasParam(name)) value = v;
}

}  // namespace burrow::ros
