#include "ros_node.h"

#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/TimeReference.h>
#include <std_msgs/String.h>
#include <tf2/exceptions.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include "burrow/ros/bridge/params.h"
#include "burrow/ros/bridge/point_cloud2.h"
#include "burrow/ros/bridge/transforms.h"

namespace burrow::ros {
namespace {

PlanarPose planar(const sensor::Pose& p) {
  const Eigen::Vector3d x = p.rotation().col(0);
  return {p.translation().x(), p.translation().y(), std::atan2(x.y(), x.x())};
}

nav_msgs::OccupancyGrid grid_message(const GridLayer& layer, const std_msgs::Header& h) {
  nav_msgs::OccupancyGrid g;
  g.header = h;
  g.info.map_load_time = h.stamp;
  g.info.resolution = static_cast<float>(layer.resolution);
  g.info.width = layer.width;
  g.info.height = layer.height;
  g.info.origin.position.x = layer.origin_x;
  g.info.origin.position.y = layer.origin_y;
  g.info.origin.orientation.w = 1.0;
  g.data = layer.data;
  return g;
}

sensor_msgs::PointField field(const std::string& name, std::uint32_t offset, std::uint8_t type) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

// The tiles' cells as one unorganised PointCloud2 (docs/ros.md, "The elevation topics"): x, y,
// z (height), variance float32, tile_i, tile_j int32; point_step 24, the host's byte order.
sensor_msgs::PointCloud2 tiles_message(const std::vector<ElevationTile>& tiles,
                                       const std_msgs::Header& h) {
  sensor_msgs::PointCloud2 m;
  m.header = h;
  using sensor_msgs::PointField;
  m.fields = {field("x", 0, PointField::FLOAT32),     field("y", 4, PointField::FLOAT32),
              field("z", 8, PointField::FLOAT32),     field("variance", 12, PointField::FLOAT32),
              field("tile_i", 16, PointField::INT32), field("tile_j", 20, PointField::INT32)};
  m.point_step = 24;
  m.is_bigendian = false;
  m.is_dense = true;
  std::size_t n = 0;
  for (const ElevationTile& t : tiles) n += t.cells.size();
  m.height = 1;
  m.width = static_cast<std::uint32_t>(n);
  m.row_step = m.point_step * m.width;
  m.data.resize(m.row_step);
  std::uint8_t* out = m.data.data();
  for (const ElevationTile& t : tiles) {
    for (const ElevationCell& c : t.cells) {
      const float f[4] = {c.x, c.y, c.height, c.variance};
      const std::int32_t id[2] = {t.ti, t.tj};
      std::memcpy(out, f, sizeof f);
      std::memcpy(out + 16, id, sizeof id);
      out += 24;
    }
  }
  return m;
}

geometry_msgs::Point point(const Eigen::Vector2d& p, double z) {
  geometry_msgs::Point q;
  q.x = p.x();
  q.y = p.y();
  q.z = z;
  return q;
}

visualization_msgs::Marker points_marker(const std_msgs::Header& h, const std::string& ns, int type,
                                         double size, float r, float g, float b,
                                         const std::vector<Eigen::Vector2d>& points, double z) {
  visualization_msgs::Marker m;
  m.header = h;
  m.ns = ns;
  m.id = 0;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = size;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = 1.0f;
  for (const auto& p : points) m.points.push_back(point(p, z));
  return m;
}

}  // namespace

NodeParams read_node_params(const ::ros::NodeHandle& nh) {
  NodeParams p;
  read_param(nh, "cloud_topic", p.cloud_topic);
  read_param(nh, "map_frame", p.map_frame);
  read_param(nh, "base_frame", p.base_frame);
  read_param(nh, "tf_timeout", p.tf_timeout_s);
  read_param(nh, "queue_size", p.queue_size);
  read_param(nh, "overflow", p.overflow);
  read_param(nh, "keep_every", p.keep_every);
  read_param(nh, "diagnostic_period", p.diagnostic_period_s);
  read_param(nh, "mode", p.mode);
  read_param(nh, "resolution", p.resolution);
  read_param(nh, "storage", p.storage);
  read_param(nh, "robot", p.robot);
  read_param(nh, "gmax", p.gmax);
  read_param(nh, "robot_radius", p.robot_radius);
  read_param(nh, "window", p.window);
  read_param(nh, "local_only", p.local_only);
  p.strategy = default_strategy(p.local_only);
  read_param(nh, "strategy", p.strategy);
  read_param(nh, "fusion_conflict_sigmas", p.fusion_conflict_sigmas);
  read_param(nh, "control_rate", p.control_rate_hz);
  read_param(nh, "elevation_every", p.elevation_every);
  read_param(nh, "save_path", p.save_path);
  read_param(nh, "autosave_period", p.autosave_period_s);
  read_param(nh, "resume", p.resume);
  read_param(nh, "resume_path", p.resume_path);
  read_param(nh, "skip_saved_clouds", p.skip_saved_clouds);
  validate(p);
  return p;
}

std::string describe(const NodeCounters& c) {
  return "received " + std::to_string(c.received) + " integrated " + std::to_string(c.integrated) +
         " dropped_without_tf " + std::to_string(c.dropped_without_tf) + " rejected " +
         std::to_string(c.rejected) + " nonfinite_points " + std::to_string(c.nonfinite_points) +
         " skipped_as_saved " + std::to_string(c.skipped_as_saved) + " dropped_queue_full " +
         std::to_string(c.dropped_queue_full) + " dropped_keep_every " +
         std::to_string(c.dropped_keep_every);
}

RosMappingNode::RosMappingNode(::ros::NodeHandle& nh, ::ros::NodeHandle& private_nh,
                               NodeParams params, MappingBackend& backend)
    : params_(std::move(params)),
      backend_(backend),
      private_nh_(private_nh),
      tf_buffer_(::ros::Duration(30.0)),
      tf_listener_(tf_buffer_),  // its own spinner thread: tf arrives while a cloud waits
      clouds_(static_cast<std::size_t>(params_.queue_size),
              parse_overflow_policy(params_.overflow).value(),  // validate() checked it
              params_.keep_every),
      diagnostics_(nh, private_nh),
      save_path_(params_.save_path) {
  if (params_.resume && params_.skip_saved_clouds)
    skip_through_stamp_ = backend_.last_cloud_stamp();
  traversability_pub_ = private_nh.advertise<nav_msgs::OccupancyGrid>("traversability", 1, true);
  cost_pub_ = private_nh.advertise<nav_msgs::OccupancyGrid>("cost", 1, true);
  elevation_pub_ = private_nh.advertise<sensor_msgs::PointCloud2>("elevation", 1, true);
  // Not latched: a late subscriber asks for ~elevation_snapshot, then follows the tiles.
  tiles_pub_ = private_nh.advertise<sensor_msgs::PointCloud2>("elevation_tiles", 100, false);
  map_pub_ = private_nh.advertise<sensor_msgs::PointCloud2>("elevation_map", 1, true);
  markers_pub_ = private_nh.advertise<visualization_msgs::MarkerArray>("exploration", 1, true);
  path_pub_ = private_nh.advertise<nav_msgs::Path>("path", 1, true);
  mapped_pub_ = private_nh.advertise<sensor_msgs::TimeReference>("mapped", 10, false);
  state_pub_ = private_nh.advertise<std_msgs::String>("state", 1, true);
  publish_state(params_.mode == "exploration" ? "exploring" : "mapping");
  diagnostics_.setHardwareID("burrow_node");
  diagnostics_.add("mapping", this, &RosMappingNode::on_diagnostics);
  {
    ::ros::NodeHandle receive_nh(nh);
    receive_nh.setCallbackQueue(&receive_queue_);
    // roscpp's own queue stays short: the callback only hands the cloud to clouds_.
    cloud_sub_ = receive_nh.subscribe(params_.cloud_topic, 1000, &RosMappingNode::on_cloud, this);
    receive_spinner_.emplace(1, &receive_queue_);
    receive_spinner_->start();
  }
  snapshot_srv_ =
      private_nh.advertiseService("elevation_snapshot", &RosMappingNode::on_snapshot, this);
  save_srv_ = private_nh.advertiseService("save_map", &RosMappingNode::on_save, this);
  if (params_.autosave_period_s > 0.0) {
    autosave_timer_ = nh.createWallTimer(::ros::WallDuration(params_.autosave_period_s),
                                         &RosMappingNode::on_autosave, this);
  }
  if (params_.mode == "exploration") {
    cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
    control_timer_ = nh.createTimer(::ros::Duration(1.0 / params_.control_rate_hz),
                                    &RosMappingNode::on_control, this);
  }
}

void RosMappingNode::on_cloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
  clouds_.push(Arrived{msg, ::ros::WallTime::now()});
}

void RosMappingNode::publish_state(const std::string& state) {
  if (state == state_) return;
  state_ = state;
  std_msgs::String m;
  m.data = state;
  state_pub_.publish(m);
}

NodeCounters RosMappingNode::counters() const {
  NodeCounters c = counters_;
  const QueueCounts q = clouds_.counts();
  c.received = q.pushed;
  c.dropped_queue_full = q.dropped_oldest;
  c.dropped_keep_every = q.dropped_keep_every;
  return c;
}

void RosMappingNode::run() {
  while (::ros::ok()) {
    if (const auto cloud = clouds_.pop(std::chrono::milliseconds(5))) map_cloud(*cloud);
    ::ros::spinOnce();  // services, timers
    diagnostics_.update();
  }
  receive_spinner_->stop();
  while (const auto cloud = clouds_.pop(std::chrono::milliseconds(0))) map_cloud(*cloud);
}

void RosMappingNode::on_diagnostics(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const NodeCounters c = counters();
  const QueueCounts q = clouds_.counts();
  std::vector<double> sorted(latencies_ms_);
  std::sort(sorted.begin(), sorted.end());
  double mean = 0.0;
  for (const double v : sorted) mean += v;
  if (!sorted.empty()) mean /= static_cast<double>(sorted.size());
  const double p95 = sorted.empty() ? 0.0 : sorted[(sorted.size() * 95 + 99) / 100 - 1];
  const std::int64_t dropped = c.dropped_queue_full + c.dropped_keep_every + c.dropped_without_tf;
  if (last_autosave_failed_) {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "the last autosave failed");
  } else if (dropped > 0 || c.rejected > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "clouds dropped or rejected");
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "mapping");
  }
  status.add("received", c.received);
  status.add("integrated", c.integrated);
  status.add("dropped_queue_full", c.dropped_queue_full);
  status.add("dropped_keep_every", c.dropped_keep_every);
  status.add("dropped_without_tf", c.dropped_without_tf);
  status.add("rejected", c.rejected);
  status.add("skipped_as_saved", c.skipped_as_saved);
  status.add("nonfinite_points", c.nonfinite_points);
  status.add("queue_depth", q.depth);
  status.add("queue_max_depth", q.max_depth);
  status.add("queue_capacity", q.capacity);
  status.add("overflow", params_.overflow);
  status.addf("latency_mean_ms", "%.2f", mean);
  status.addf("latency_p95_ms", "%.2f", p95);
  status.add("latency_clouds", sorted.size());
  status.add("last_autosave", last_autosave_);
  status.addf(
      "last_autosave_age_s", "%.1f",
      last_autosave_at_.isZero() ? -1.0 : (::ros::WallTime::now() - last_autosave_at_).toSec());
  status.add("known_cells", backend_.known_cells());
  status.add("memory_bytes", backend_.memory_bytes());
}

void RosMappingNode::map_cloud(const Arrived& arrived) {
  const sensor_msgs::PointCloud2ConstPtr& msg = arrived.msg;
  if (skip_through_stamp_) {
    if (msg->header.stamp.toSec() <= *skip_through_stamp_) {
      ++counters_.skipped_as_saved;
      ROS_INFO_THROTTLE(5.0,
                        "burrow: cloud at %.3f skipped, the resumed save holds every cloud up to "
                        "%.3f (%lld skipped so far; ~skip_saved_clouds)",
                        msg->header.stamp.toSec(), *skip_through_stamp_,
                        static_cast<long long>(counters_.skipped_as_saved));
      return;
    }
    skip_through_stamp_.reset();  // past the save: every cloud from here on
  }
  sensor::StampedCloud cloud;
  try {
    // Waited for in wall time: under simulated time (/clock) the clock may stand still until
    // this cloud is mapped (burrow_sim_node's lockstep), and a wait in ROS time never ends.
    const ::ros::WallTime give_up =
        ::ros::WallTime::now() + ::ros::WallDuration(params_.tf_timeout_s);
    while (!tf_buffer_.canTransform(params_.map_frame, msg->header.frame_id, msg->header.stamp) &&
           ::ros::WallTime::now() < give_up && ::ros::ok()) {
      ::ros::WallDuration(0.001).sleep();
    }
    const auto tf =
        tf_buffer_.lookupTransform(params_.map_frame, msg->header.frame_id, msg->header.stamp);
    cloud.sensor_pose = from_transform_msg(tf.transform);
  } catch (const tf2::TransformException& e) {
    ++counters_.dropped_without_tf;
    ROS_WARN_THROTTLE(5.0, "burrow: cloud at %.3f dropped, no transform %s -> %s: %s (%lld so far)",
                      msg->header.stamp.toSec(), params_.map_frame.c_str(),
                      msg->header.frame_id.c_str(), e.what(),
                      static_cast<long long>(counters_.dropped_without_tf));
    return;
  }
  try {
    CloudConversion c = from_point_cloud2(*msg);
    // Skipped by the conversion (unorganised clouds) or by the measurement builder (organised).
    counters_.nonfinite_points += static_cast<std::int64_t>(c.nonfinite_skipped + c.nonfinite_kept);
    cloud.points = std::move(c.cloud);
    cloud.stamp_s = msg->header.stamp.toSec();
    backend_.integrate(cloud);
  } catch (const std::invalid_argument& e) {
    ++counters_.rejected;
    ROS_ERROR_THROTTLE(5.0, "burrow: cloud rejected: %s", e.what());
    return;
  }
  ++counters_.integrated;
  if (params_.mode == "exploration") {
    backend_.decide(robot_pose(msg->header.stamp), cloud.stamp_s);
    if (backend_.finished()) publish_state("finished: no_reachable_goal");
  }
  publish(msg->header.stamp, static_cast<float>(cloud.sensor_pose.translation().z()));
  // The stamp of the cloud just mapped: what paces a replay (rosbag play --rate-control-topic,
  // which reads the stamp of a message whose first field is a Header).
  sensor_msgs::TimeReference mapped;
  mapped.header.stamp = msg->header.stamp;
  mapped.header.frame_id = params_.map_frame;
  mapped.time_ref = msg->header.stamp;
  mapped.source = "burrow_node";
  mapped_pub_.publish(mapped);
  const double ms = (::ros::WallTime::now() - arrived.at).toSec() * 1e3;
  constexpr std::size_t kLatencies = 512;
  if (latencies_ms_.size() < kLatencies) {
    latencies_ms_.push_back(ms);
  } else {
    latencies_ms_[latency_next_] = ms;
    latency_next_ = (latency_next_ + 1) % kLatencies;
  }
}

std::optional<PlanarPose> RosMappingNode::robot_pose(const ::ros::Time& stamp) const {
  if (params_.base_frame.empty()) return std::nullopt;
  try {
    const auto tf = tf_buffer_.lookupTransform(params_.map_frame, params_.base_frame, stamp);
    return planar(from_transform_msg(tf.transform));
  } catch (const tf2::TransformException&) {
    return std::nullopt;
  }
}

void RosMappingNode::publish(const ::ros::Time& stamp, float z) {
  std_msgs::Header h;
  h.stamp = stamp;
  h.frame_id = params_.map_frame;
  const ExplorationView v = backend_.view();
  traversability_pub_.publish(grid_message(v.traversability, h));
  cost_pub_.publish(grid_message(v.cost, h));

  using visualization_msgs::Marker;
  visualization_msgs::MarkerArray a;
  Marker clear;
  clear.header = h;
  clear.action = Marker::DELETEALL;
  a.markers.push_back(clear);
  const double r = v.traversability.resolution;
  a.markers.push_back(
      points_marker(h, "frontiers", Marker::CUBE_LIST, r, 1.0f, 0.55f, 0.0f, v.frontier_cells, z));
  a.markers.push_back(points_marker(h, "clusters", Marker::SPHERE_LIST, 4 * r, 0.1f, 0.4f, 1.0f,
                                    v.cluster_representatives, z));
  a.markers.push_back(points_marker(h, "remembered", Marker::SPHERE_LIST, 6 * r, 0.8f, 0.2f, 0.8f,
                                    v.remembered_frontiers, z));
  a.markers.push_back(
      points_marker(h, "goals", Marker::SPHERE_LIST, 3 * r, 1.0f, 1.0f, 1.0f, v.goals, z));
  markers_pub_.publish(a);

  nav_msgs::Path path;
  path.header = h;
  for (const auto& p : v.path) {
    geometry_msgs::PoseStamped s;
    s.header = h;
    s.pose.position = point(p, z);
    s.pose.orientation.w = 1.0;
    path.poses.push_back(s);
  }
  path_pub_.publish(path);

  if (counters_.integrated % params_.elevation_every == 0) {
    sensor::PointCloud cells;
    for (const ElevationCell& c : backend_.window_cells())
      cells.points.emplace_back(c.x, c.y, c.height);
    elevation_pub_.publish(to_point_cloud2(cells, params_.map_frame, stamp));
    tiles_pub_.publish(tiles_message(backend_.take_changed_tiles(), h));
  }
}

bool RosMappingNode::on_snapshot(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std_msgs::Header h;
  h.stamp = ::ros::Time::now();
  h.frame_id = params_.map_frame;
  const std::vector<ElevationTile> tiles = backend_.all_tiles();
  const sensor_msgs::PointCloud2 m = tiles_message(tiles, h);
  map_pub_.publish(m);
  res.success = true;
  res.message = "published " + std::to_string(tiles.size()) + " tiles, " + std::to_string(m.width) +
                " cells on " + map_pub_.getTopic();
  return true;
}

void RosMappingNode::on_control(const ::ros::TimerEvent&) {
  geometry_msgs::Twist twist;
  if (!backend_.finished()) {
    if (const auto pose = robot_pose(::ros::Time(0))) {
      const Velocity cmd = backend_.command(*pose);
      twist.linear.x = cmd.linear;
      twist.angular.z = cmd.angular;
    }
  }
  cmd_pub_.publish(twist);
}

bool RosMappingNode::on_save(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::string path = save_path_;
  private_nh_.getParam("save_path", path);
  if (!path.empty()) save_path_ = path;
  try {
    res.message =
        "saved " + backend_.save(save_path_) + " to " + save_path_ + "; " + describe(counters());
    res.success = true;
  } catch (const std::exception& e) {
    res.success = false;
    res.message = std::string("cannot save the map: ") + e.what() + "; " + describe(counters());
  }
  return true;
}

std::string RosMappingNode::save_now(const std::string& why) {
  try {
    return why + ": saved " + backend_.save(save_path_) + " to " + save_path_ + "; " +
           describe(counters());
  } catch (const std::exception& e) {
    return why + ": cannot save the map to " + save_path_ + ": " + e.what() + "; " +
           describe(counters());
  }
}

void RosMappingNode::on_autosave(const ::ros::WallTimerEvent&) {
  const ::ros::WallTime start = ::ros::WallTime::now();
  const std::string message = save_now("autosave");
  const double ms = (::ros::WallTime::now() - start).toSec() * 1e3;
  last_autosave_at_ = start;
  last_autosave_ = message;
  last_autosave_failed_ = message.rfind("autosave: saved", 0) != 0;
  if (!last_autosave_failed_) {
    ROS_INFO("burrow: %s (%.0f ms)", message.c_str(), ms);
  } else {
    ROS_ERROR("burrow: %s", message.c_str());
  }
}

}  // namespace burrow::ros
