#include "burrow/ros/bridge/bag_recorder.h"

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <boost/make_shared.hpp>
#include <stdexcept>

#include "burrow/ros/bridge/point_cloud2.h"
#include "burrow/ros/bridge/transforms.h"

namespace burrow::ros {

struct BagRecorder::Bag {
  rosbag::Bag bag;
};

BagRecorder::BagRecorder(const std::filesystem::path& path, BagTopics topics)
    : path_(path), topics_(std::move(topics)), bag_(std::make_unique<Bag>()) {
  try {
    bag_->bag.open(path.string(), rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot create bag " + path.string() + ": " + e.what());
  }
}

BagRecorder::~BagRecorder() = default;

void BagRecorder::write(const RecordedScan& scan) {
  if (scan.cloud == nullptr) throw std::invalid_argument("BagRecorder::write: scan has no cloud");
  const ::ros::Time t = ros_time_of_sim(scan.t);
  try {
    if (scans_ == 0) {
      // The mount never changes: once, latched, as robot_state_publisher does.
      tf2_msgs::TFMessage mount;
      mount.transforms.push_back(
          stamped(scan.sensor_mount, topics_.base_frame, topics_.sensor_frame, t));
      auto header = boost::make_shared<::ros::M_string>();
      // A connection header given to rosbag replaces the generated one: it must name the type.
      (*header)["type"] = ::ros::message_traits::datatype<tf2_msgs::TFMessage>();
      (*header)["md5sum"] = ::ros::message_traits::md5sum<tf2_msgs::TFMessage>();
      (*header)["message_definition"] = ::ros::message_traits::definition<tf2_msgs::TFMessage>();
      (*header)["latching"] = "1";
      (*header)["callerid"] = "/burrow_explore";
      bag_->bag.write("/tf_static", t, mount, header);
    }
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(stamped(scan.body_pose, topics_.map_frame, topics_.base_frame, t));
    bag_->bag.write("/tf", t, tf);

    nav_msgs::Odometry odom;
    odom.header.stamp = t;
    odom.header.frame_id = topics_.map_frame;
    odom.child_frame_id = topics_.base_frame;
    odom.pose.pose = to_pose_msg(scan.body_pose);
    bag_->bag.write(topics_.odometry, t, odom);

    bag_->bag.write(topics_.cloud, t, to_point_cloud2(*scan.cloud, topics_.sensor_frame, t));
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot write bag " + path_.string() + ": " + e.what());
  }
  ++scans_;
}

void BagRecorder::close() {
  try {
    bag_->bag.close();
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot close bag " + path_.string() + ": " + e.what());
  }
}

}  // namespace burrow::ros
