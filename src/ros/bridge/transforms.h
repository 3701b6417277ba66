#pragma once

// Poses and times between burrow and ROS messages.

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>

#include <string>

#include "burrow/ros/bridge/bag_recorder.h"  // kSimEpochS
#include "burrow/sensor/point_cloud.h"

namespace burrow::ros {

inline ::ros::Time ros_time_of_sim(double t_s) {
  return ::ros::Time(kSimEpochS + t_s);
}

inline geometry_msgs::Transform to_transform_msg(const sensor::Pose& p) {
  geometry_msgs::Transform t;
  t.translation.x = p.translation().x();
  t.translation.y = p.translation().y();
  t.translation.z = p.translation().z();
  const Eigen::Quaterniond q(p.rotation());
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
  t.rotation.w = q.w();
  return t;
}

inline geometry_msgs::Pose to_pose_msg(const sensor::Pose& p) {
  const geometry_msgs::Transform t = to_transform_msg(p);
  geometry_msgs::Pose out;
  out.position.x = t.translation.x;
  out.position.y = t.translation.y;
  out.position.z = t.translation.z;
  out.orientation = t.rotation;
  return out;
}

inline geometry_msgs::TransformStamped stamped(const sensor::Pose& pose, const std::string& parent,
                                               const std::string& child, const ::ros::Time& t) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = t;
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform = to_transform_msg(pose);
  return m;
}

// The quaternion is normalised (messages carry rounding; a zero quaternion gives NaN entries,
// which sensor::pose_error then reports).
inline sensor::Pose from_transform_msg(const geometry_msgs::Transform& t) {
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z).normalized();
  sensor::Pose p = sensor::Pose::Identity();
  p.linear() = q.toRotationMatrix();
  p.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return p;
}

}  // namespace burrow::ros
