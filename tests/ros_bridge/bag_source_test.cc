// BagCloudSource over bags written here with rosbag directly: which clouds get a pose from the
// bag's tf, which are dropped and counted, and what a bad bag says.
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "../ros/temp_dir.h"
#include "burrow/ros/bridge/bag_cloud_source.h"
#include "burrow/ros/bridge/point_cloud2.h"

namespace burrow::ros {
namespace {

geometry_msgs::TransformStamped tf(const std::string& parent, const std::string& child, double t,
                                   double x) {
  geometry_msgs::TransformStamped m;
  m.header.frame_id = parent;
  m.header.stamp = ::ros::Time(t);
  m.child_frame_id = child;
  m.transform.translation.x = x;
  m.transform.rotation.w = 1.0;
  return m;
}

void write_tf(rosbag::Bag& bag, const std::string& topic,
              const geometry_msgs::TransformStamped& t) {
  tf2_msgs::TFMessage m;
  m.transforms.push_back(t);
  bag.write(topic, t.header.stamp, m);
}

void write_cloud(rosbag::Bag& bag, double t, const std::string& frame, float x) {
  sensor::PointCloud c;
  c.points = {{x, 0.0f, 0.0f}};
  bag.write("/points", ::ros::Time(t), to_point_cloud2(c, frame, ::ros::Time(t)));
}

TEST(BagCloudSource, PosesFromTfAtTheStampAndCloudsWithoutTfDropped) {
  TempDir dir;
  const auto path = dir.path() / "drop.bag";
  {
    rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
    write_tf(bag, "/tf_static", tf("base", "sensor", 100.0, 0.5));
    write_cloud(bag, 100.5, "sensor", 1.0f);  // before the first map -> base: dropped
    write_tf(bag, "/tf", tf("map", "base", 101.0, 10.0));
    write_cloud(bag, 101.0, "sensor", 2.0f);     // exact: x = 10 + 0.5
    write_cloud(bag, 101.5, "sensor", 3.0f);     // interpolated: 15 + 0.5
    write_cloud(bag, 101.5, "elsewhere", 4.0f);  // frame not in the tree: dropped
    write_tf(bag, "/tf", tf("map", "base", 102.0, 20.0));
    write_cloud(bag, 103.0, "sensor", 5.0f);  // after the last map -> base: dropped
  }
  BagCloudSource source(path, {"/points", "map"});
  EXPECT_EQ(source.clouds_in_bag(), 5);
  sensor::StampedCloud c;
  ASSERT_TRUE(source.next(c));
  EXPECT_EQ(c.points.points.at(0).x(), 2.0f);
  EXPECT_DOUBLE_EQ(c.stamp_s, 101.0);
  EXPECT_DOUBLE_EQ(c.sensor_pose.translation().x(), 10.5);
  ASSERT_TRUE(source.next(c));
  EXPECT_EQ(c.points.points.at(0).x(), 3.0f);
  EXPECT_NEAR(c.sensor_pose.translation().x(), 15.5, 1e-9);
  EXPECT_FALSE(source.next(c));
  EXPECT_EQ(source.clouds_read(), 5);
  EXPECT_EQ(source.dropped_without_tf(), 3);
}

TEST(BagCloudSource, SaysWhatIsWrongWithABag) {
  TempDir dir;
  EXPECT_THROW(BagCloudSource(dir.path() / "missing.bag"), std::runtime_error);
  const auto path = dir.path() / "strings.bag";
  {
    rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
    std_msgs::String s;
    s.data = "hello";
    bag.write("/points", ::ros::Time(1.0), s);
  }
  try {
    BagCloudSource source(path, {"/points", "map"});
    ADD_FAILURE() << "accepted a topic of strings";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not sensor_msgs/PointCloud2"), std::string::npos)
        << e.what();
  }
  try {
    BagCloudSource source(path, {"/cloud", "map"});
    ADD_FAILURE() << "accepted a missing topic";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no messages on topic '/cloud'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace burrow::ros
