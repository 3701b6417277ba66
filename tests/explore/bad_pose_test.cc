// The explorer consults its pose guard before integrating: a cloud from a rejected pose leaves
// the map exactly as it was (content checksum), whatever storage holds it.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "burrow/explore/explorer.h"
#include "burrow/map/checksum.h"
#include "burrow/map/tiled_tree.h"
#include "burrow/sensor/pose_guard.h"
#include "mission.h"

namespace burrow::explore {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A flat floor 0.3 m below the sensor, 1-3 m around it: enough to write a few hundred cells.
sensor::PointCloud floor_cloud() {
  sensor::PointCloud cloud;
  for (double x = -3.0; x <= 3.0; x += 0.05) {
    for (double y = -3.0; y <= 3.0; y += 0.05) {
      if (std::hypot(x, y) > 1.0) {
        cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), -0.3f);
      }
    }
  }
  return cloud;
}

sensor::Pose sensor_at(double x, double y) {
  sensor::Pose p = sensor::Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, 0.3);
  return p;
}

TEST(ExplorerPoseGuard, RejectedPosesLeaveTheMapUnchanged) {
  ExplorerConfig config = testing::test_config();
  config.pose_guard.max_speed_mps = 1.0;
  config.pose_guard.jump_slack_m = 0.5;
  config.pose_guard.max_distance_m = 1000.0;
  Explorer ex(config);
  const sensor::PointCloud cloud = floor_cloud();
  ASSERT_TRUE(ex.integrate(cloud, sensor_at(0.0, 0.0), {0.0, 0.0, 0.0}, 0.0).accepted());
  ASSERT_GT(ex.map().known_cells(), 500u);
  const std::uint64_t good = map::content_checksum(ex.map());
  const std::size_t known = ex.map().known_cells();

  struct Case {
    const char* name;
    sensor::Pose pose;
    control::Pose2 robot;
    double t;
    sensor::PoseVerdict want;
  };
  sensor::Pose nan_pose = sensor_at(0.5, 0.0);
  nan_pose.translation().z() = kNan;
  sensor::Pose scaled = sensor_at(0.5, 0.0);
  scaled.linear() *= 2.0;
  sensor::Pose skewed = sensor_at(0.5, 0.0);
  skewed.linear()(0, 2) = 0.3;
  const Case cases[] = {
      {"non-finite", nan_pose, {0.5, 0.0, 0.0}, 1.0, sensor::PoseVerdict::kInvalidPose},
      {"scaled rotation", scaled, {0.5, 0.0, 0.0}, 1.0, sensor::PoseVerdict::kInvalidPose},
      {"sheared rotation", skewed, {0.5, 0.0, 0.0}, 1.0, sensor::PoseVerdict::kInvalidPose},
      {"robot pose NaN",
       sensor_at(0.5, 0.0),
       {kNan, 0.0, 0.0},
       1.0,
       sensor::PoseVerdict::kInvalidPose},
      {"time NaN", sensor_at(0.5, 0.0), {0.5, 0.0, 0.0}, kNan, sensor::PoseVerdict::kInvalidTime},
      {"jump of 40 m", sensor_at(40.0, 0.0), {40.0, 0.0, 0.0}, 1.0, sensor::PoseVerdict::kJump},
      {"back in time",
       sensor_at(0.0, 0.0),
       {0.0, 0.0, 0.0},
       -1.0,
       sensor::PoseVerdict::kTimeWentBack},
      {"2 km out", sensor_at(2000.0, 0.0), {2000.0, 0.0, 0.0}, 1.0, sensor::PoseVerdict::kTooFar},
  };
  for (const Case& c : cases) {
    const sensor::PoseCheck r = ex.integrate(cloud, c.pose, c.robot, c.t);
    EXPECT_EQ(r.verdict, c.want) << c.name << ": " << r.reason;
    EXPECT_FALSE(r.reason.empty()) << c.name;
    EXPECT_EQ(map::content_checksum(ex.map()), good) << c.name;
    EXPECT_EQ(ex.map().known_cells(), known) << c.name;
    // Nothing was measured (the mission's observed area reads this after every integrate).
    EXPECT_TRUE(ex.last_measurements().empty()) << c.name;
  }
  EXPECT_EQ(ex.pose_guard().stats().rejected(), 8);
  // The stream recovers: a plausible pose after the outliers is integrated and adds cells.
  ASSERT_TRUE(ex.integrate(cloud, sensor_at(1.0, 0.0), {1.0, 0.0, 0.0}, 1.0).accepted());
  EXPECT_GT(ex.map().known_cells(), known);
  EXPECT_FALSE(ex.last_measurements().empty());
  // A robot pose that is not finite is refused before the guard: nothing measured either.
  EXPECT_FALSE(ex.integrate(cloud, sensor_at(1.0, 0.0), {kNan, 0.0, 0.0}, 1.1).accepted());
  EXPECT_TRUE(ex.last_measurements().empty());
}

TEST(ExplorerPoseGuard, EmptyAndAllNonFiniteCloudsChangeNothing) {
  Explorer ex(testing::test_config());
  const sensor::PointCloud cloud = floor_cloud();
  ASSERT_TRUE(ex.integrate(cloud, sensor_at(0.0, 0.0), {0.0, 0.0, 0.0}, 0.0).accepted());
  const std::uint64_t good = map::content_checksum(ex.map());
  sensor::PointCloud empty;
  EXPECT_TRUE(ex.integrate(empty, sensor_at(0.1, 0.0), {0.1, 0.0, 0.0}, 0.1).accepted());
  EXPECT_EQ(ex.last_measurement_stats().points_in, 0u);
  sensor::PointCloud nans;
  nans.points.assign(1000, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_TRUE(ex.integrate(nans, sensor_at(0.2, 0.0), {0.2, 0.0, 0.0}, 0.2).accepted());
  EXPECT_EQ(ex.last_measurement_stats().non_finite, 1000u);
  EXPECT_EQ(map::content_checksum(ex.map()), good);
}

}  // namespace
}  // namespace burrow::explore
