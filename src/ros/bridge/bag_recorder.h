#pragma once

// Writes a mission's sensor stream as a rosbag, as a robot's recorder would: every scan's cloud
// as sensor_msgs/PointCloud2 in the sensor frame, the estimated pose on /tf (map -> base_link),
// the sensor mount once on /tf_static (base_link -> sensor, latched), and nav_msgs/Odometry.
// Bag time is sim time + kSimEpochS (transforms.h), and every message of a scan carries the
// scan's time, so a reader looks the sensor pose up at exactly the cloud's stamp.
//
// ROS 1's message headers do not compile as C++20 (they use std::allocator<void>::rebind), so
// everything that includes them is built as C++17 in src/ros/bridge/, behind headers like this
// one that include no ROS header.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "burrow/sensor/point_cloud.h"

namespace burrow::ros {

// Simulated time t is written as the ros::Time kSimEpochS + t: a valid, non-zero time (tf reads
// time 0 as "the latest"), far from the 32-bit limit, and exactly representable for the
// simulator's scan times at nanosecond resolution.
inline constexpr double kSimEpochS = 1.0e9;

struct BagTopics {
  std::string cloud = "/points";
  std::string odometry = "/odom";
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  std::string sensor_frame = "sensor";
};

// One scan as recorded (mission::ScanRecord's fields a robot would publish).
struct RecordedScan {
  double t = 0.0;                                        // sim time, s
  const sensor::PointCloud* cloud = nullptr;             // sensor frame
  sensor::Pose body_pose = sensor::Pose::Identity();     // map <- base, as estimated
  sensor::Pose sensor_mount = sensor::Pose::Identity();  // base <- sensor
};

class BagRecorder {
 public:
  // Creates (truncates) the bag. Throws std::runtime_error naming the file when it cannot.
  explicit BagRecorder(const std::filesystem::path& path, BagTopics topics = {});
  ~BagRecorder();
  BagRecorder(const BagRecorder&) = delete;
  BagRecorder& operator=(const BagRecorder&) = delete;

  // Throws std::runtime_error naming the file on a write failure.
  void write(const RecordedScan& scan);
  // Closes the bag (also done by the destructor); throws std::runtime_error on failure.
  void close();

  std::int64_t scans() const { return scans_; }

 private:
  struct Bag;
  std::filesystem::path path_;
  BagTopics topics_;
  std::unique_ptr<Bag> bag_;
  std::int64_t scans_ = 0;
};

}  // namespace burrow::ros
