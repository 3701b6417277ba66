#include "burrow/ros/bridge/sim_bridge.h"

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/TimeReference.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <mutex>
#include <stdexcept>

#include "burrow/ros/bridge/params.h"
#include "burrow/ros/bridge/point_cloud2.h"
#include "burrow/ros/bridge/transforms.h"

namespace burrow::ros {
namespace {

// The frames a recorded bag uses (BagTopics), so that a node set up for a bag works unchanged.
const BagTopics kFrames;

}  // namespace

SimNodeParams init_sim_node(int argc, char** argv) {
  ::ros::init(argc, argv, "burrow_sim_node");
  ::ros::NodeHandle nh("~");
  SimNodeParams p;
  read_param(nh, "world", p.world);
  read_param(nh, "robot", p.robot);
  int seed = static_cast<int>(p.seed);
  read_param(nh, "seed", seed);
  if (seed < 0) throw std::invalid_argument("parameter ~seed must be >= 0");
  p.seed = static_cast<std::uint64_t>(seed);
  read_param(nh, "max_sim_time", p.max_sim_time_s);
  read_param(nh, "perfect_localization", p.perfect_localization);
  read_param(nh, "out", p.out);
  read_param(nh, "node", p.node);
  read_param(nh, "wait_timeout", p.wait_timeout_s);
  return p;
}

struct SimRosBridge::State {
  ::ros::NodeHandle nh;
  ::ros::CallbackQueue queue;  // the node's answers, spun while waiting for them
  ::ros::Publisher clock, tf, tf_static, cloud;
  ::ros::Subscriber mapped, cmd, node_state;
  double mapped_t = -1.0e300;
  std::int64_t commands = 0, commands_taken = 0;
  SimCommand last_command;
  std::string state;
};

SimRosBridge::SimRosBridge(const SimNodeParams& params) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.clock = s.nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  s.tf = s.nh.advertise<tf2_msgs::TFMessage>("/tf", 100);
  s.tf_static = s.nh.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
  s.cloud = s.nh.advertise<sensor_msgs::PointCloud2>(kFrames.cloud, 10);
  ::ros::NodeHandle answers;
  answers.setCallbackQueue(&s.queue);
  s.mapped = answers.subscribe<sensor_msgs::TimeReference>(
      params.node + "/mapped", 100, [&s](const sensor_msgs::TimeReferenceConstPtr& m) {
        s.mapped_t = m->header.stamp.toSec() - kSimEpochS;
      });
  s.cmd = answers.subscribe<geometry_msgs::Twist>("/cmd_vel", 100,
                                                  [&s](const geometry_msgs::TwistConstPtr& m) {
                                                    s.last_command = {m->linear.x, m->angular.z};
                                                    ++s.commands;
                                                  });
  s.node_state = answers.subscribe<std_msgs::String>(
      params.node + "/state", 10, [&s](const std_msgs::StringConstPtr& m) { s.state = m->data; });
}

SimRosBridge::~SimRosBridge() = default;

bool SimRosBridge::wait_for_node(double timeout_s) {
  const ::ros::WallTime end = ::ros::WallTime::now() + ::ros::WallDuration(timeout_s);
  while (::ros::ok() && ::ros::WallTime::now() < end) {
    state_->queue.callAvailable(::ros::WallDuration(0.01));
    if (state_->cloud.getNumSubscribers() > 0 && state_->tf.getNumSubscribers() > 0 &&
        state_->mapped.getNumPublishers() > 0 && state_->cmd.getNumPublishers() > 0) {
      return true;
    }
  }
  return false;
}

void SimRosBridge::publish_mount(const sensor::Pose& base_to_sensor) {
  tf2_msgs::TFMessage m;
  m.transforms.push_back(
      stamped(base_to_sensor, kFrames.base_frame, kFrames.sensor_frame, ros_time_of_sim(0.0)));
  state_->tf_static.publish(m);
}

void SimRosBridge::publish_pose(double t_s, const sensor::Pose& map_to_base) {
  tf2_msgs::TFMessage m;
  m.transforms.push_back(
      stamped(map_to_base, kFrames.map_frame, kFrames.base_frame, ros_time_of_sim(t_s)));
  state_->tf.publish(m);
}

void SimRosBridge::publish_cloud(double t_s, const sensor::PointCloud& cloud) {
  state_->cloud.publish(to_point_cloud2(cloud, kFrames.sensor_frame, ros_time_of_sim(t_s)));
}

void SimRosBridge::publish_clock(std::int64_t tick, std::int64_t period_ns) {
  const std::int64_t ns = tick * period_ns;
  rosgraph_msgs::Clock c;
  c.clock = ::ros::Time(
      static_cast<std::uint32_t>(kSimEpochS) + static_cast<std::uint32_t>(ns / 1000000000),
      static_cast<std::uint32_t>(ns % 1000000000));
  state_->clock.publish(c);
}

double SimRosBridge::last_mapped_s() const {
  return state_->mapped_t;
}

SimCommand SimRosBridge::last_command() const {
  return state_->last_command;
}

bool SimRosBridge::wait_mapped(double t_s, double timeout_s) {
  const ::ros::WallTime end = ::ros::WallTime::now() + ::ros::WallDuration(timeout_s);
  // The stamps go through ros::Time (nanoseconds): the same time within a microsecond.
  while (state_->mapped_t < t_s - 1e-6) {
    if (!::ros::ok() || ::ros::WallTime::now() > end) return false;
    state_->queue.callAvailable(::ros::WallDuration(0.001));
  }
  return true;
}

std::optional<SimCommand> SimRosBridge::wait_command(double timeout_s) {
  const ::ros::WallTime end = ::ros::WallTime::now() + ::ros::WallDuration(timeout_s);
  while (state_->commands <= state_->commands_taken) {
    if (!::ros::ok() || ::ros::WallTime::now() > end) return std::nullopt;
    state_->queue.callAvailable(::ros::WallDuration(0.001));
  }
  state_->commands_taken = state_->commands;
  return state_->last_command;
}

std::string SimRosBridge::node_state() {
  state_->queue.callAvailable(::ros::WallDuration(0));
  return state_->state;
}

bool SimRosBridge::ok() const {
  return ::ros::ok();
}

}  // namespace burrow::ros
