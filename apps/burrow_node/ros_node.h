#pragma once

// The ROS side of burrow_node (C++17, see bag_recorder.h): parameters from the parameter server,
// clouds in with the sensor pose from tf2 (map -> cloud frame, waited for up to ~tf_timeout; a
// cloud without it is dropped and counted, never fused with another pose), the mapping behind a
// MappingBackend; out: the layers, markers, path, the window's elevation and the changed
// elevation tiles, cmd_vel in exploration mode; the ~save_map and ~elevation_snapshot services,
// the autosave every ~autosave_period and the shutdown save. Topics, frames and parameters:
// docs/ros.md.

#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cstdint>
#include <optional>
#include <string>

#include "ros/mapping_backend.h"
#include "ros/node_params.h"

namespace burrow::ros {

// Reads every parameter present under `private_nh` (names as in NodeParams, see docs/ros.md),
// keeping the defaults for the others. Throws std::invalid_argument naming the parameter.
NodeParams read_node_params(const ::ros::NodeHandle& private_nh);

struct NodeCounters {
  std::int64_t received = 0;
  std::int64_t integrated = 0;
  std::int64_t dropped_without_tf = 0;
  std::int64_t rejected = 0;  // malformed PointCloud2, or a pose the map cannot take
  std::int64_t nonfinite_points = 0;
  std::int64_t skipped_as_saved = 0;  // after a resume: stamped at or before the save's last
};

// "received 12 integrated 10 dropped_without_tf 1 rejected 1 nonfinite_points 0".
std::string describe(const NodeCounters& c);

class RosMappingNode {
 public:
  RosMappingNode(::ros::NodeHandle& nh, ::ros::NodeHandle& private_nh, NodeParams params,
                 MappingBackend& backend);
  const NodeCounters& counters() const { return counters_; }
  // Saves now to the save path (the last ~save_map's, else ~save_path); returns what the
  // node's log says. For the shutdown save, after spin (ROS's logging is down by then).
  std::string save_now(const std::string& why);

 private:
  void on_cloud(const sensor_msgs::PointCloud2ConstPtr& msg);
  std::optional<PlanarPose> robot_pose(const ::ros::Time& stamp) const;
  void publish(const ::ros::Time& stamp, float z);
  void on_control(const ::ros::TimerEvent&);
  bool on_save(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  void on_autosave(const ::ros::WallTimerEvent&);
  bool on_snapshot(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);

  NodeParams params_;
  MappingBackend& backend_;
  ::ros::NodeHandle private_nh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ::ros::Subscriber cloud_sub_;
  ::ros::Publisher traversability_pub_, cost_pub_, elevation_pub_, tiles_pub_, map_pub_,
      markers_pub_, path_pub_, cmd_pub_;
  ::ros::ServiceServer save_srv_, snapshot_srv_;
  ::ros::Timer control_timer_;
  ::ros::WallTimer autosave_timer_;  // wall time: a crash costs wall time, whatever /clock says
  std::string save_path_;
  std::optional<double> skip_through_stamp_;  // see NodeParams::skip_saved_clouds
  NodeCounters counters_;
};

}  // namespace burrow::ros
