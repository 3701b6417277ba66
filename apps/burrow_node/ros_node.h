#pragma once

// The ROS side of burrow_node (C++17, see bag_recorder.h): parameters from the parameter server,
// clouds in with the sensor pose from tf2 (map -> cloud frame, waited for up to ~tf_timeout; a
// cloud without it is dropped and counted, never fused with another pose), the mapping behind a
// MappingBackend; out: the layers, markers, path, the window's elevation and the changed
// elevation tiles, cmd_vel in exploration mode; the ~save_map and ~elevation_snapshot services,
// the autosave every ~autosave_period and the shutdown save. Topics, frames and parameters:
// docs/ros.md.

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "burrow/ros/cloud_queue.h"
#include "burrow/ros/mapping_backend.h"
#include "burrow/ros/node_params.h"

namespace burrow::ros {

// Reads every parameter present under `private_nh` (names as in NodeParams, see docs/ros.md),
// keeping the defaults for the others. Throws std::invalid_argument naming the parameter.
NodeParams read_node_params(const ::ros::NodeHandle& private_nh);

struct NodeCounters {
  std::int64_t received = 0;            // every cloud that arrived
  std::int64_t dropped_queue_full = 0;  // ~overflow drop_oldest (and keep_every when full)
  std::int64_t dropped_keep_every = 0;  // ~overflow keep_every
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
  // The counts so far (received and the queue's drops from the queue).
  NodeCounters counters() const;
  // Maps queued clouds and serves the node's callbacks until ROS shuts down, then maps what is
  // still queued (so that the shutdown save holds every cloud that arrived).
  void run();
  // Saves now to the save path (the last ~save_map's, else ~save_path); returns what the
  // node's log says. For the shutdown save, after spin (ROS's logging is down by then).
  std::string save_now(const std::string& why);

 private:
  struct Arrived {
    sensor_msgs::PointCloud2ConstPtr msg;
    ::ros::WallTime at;
  };
  void on_cloud(const sensor_msgs::PointCloud2ConstPtr& msg);  // the receiving thread
  void map_cloud(const Arrived& cloud);                        // the mapping thread
  void on_diagnostics(diagnostic_updater::DiagnosticStatusWrapper& status);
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
  // The cloud subscription's own queue and thread: clouds are received (and counted, and
  // dropped by the policy) while one is being mapped.
  ::ros::CallbackQueue receive_queue_;
  std::optional<::ros::AsyncSpinner> receive_spinner_;
  CloudQueue<Arrived> clouds_;
  ::ros::Subscriber cloud_sub_;
  ::ros::Publisher mapped_pub_;
  ::ros::Publisher state_pub_;  // latched: mapping, exploring, finished: <reason>
  std::string state_;
  void publish_state(const std::string& state);
  diagnostic_updater::Updater diagnostics_;
  // Latency from arrival to mapped, ms, of the last clouds (a ring).
  std::vector<double> latencies_ms_;
  std::size_t latency_next_ = 0;
  std::string last_autosave_ = "none yet";
  bool last_autosave_failed_ = false;
  ::ros::WallTime last_autosave_at_;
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
