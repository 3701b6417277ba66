#include "burrow/robot/robot_profile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "burrow/robot/sensor_models.h"

namespace burrow::robot {
namespace {

void expect_sane(const RobotProfile& p) {
  SCOPED_TRACE(p.name);
  EXPECT_GT(p.radius_m, 0.0);
  EXPECT_GT(p.g_max_m, 0.0);
  // Every move between cells the traversability passes must be one the body can make, or a robot
  // on a traversable path would get stuck on its own ground truth.
  EXPECT_GE(p.max_step_m, p.g_max_m);
  EXPECT_GT(p.clearance_m, p.sensor_height_m);
  EXPECT_GT(p.max_speed_mps, 0.0);
  EXPECT_GT(p.max_angular_radps, 0.0);
  EXPECT_GT(p.max_accel_mps2, 0.0);
  EXPECT_GT(p.max_angular_accel_radps2, 0.0);
  EXPECT_GT(p.sensor_height_m, 0.0);
  EXPECT_GE(p.sensor_pitch_deg, 0.0);
  EXPECT_LT(p.sensor_pitch_deg, 45.0);
  EXPECT_GT(p.drift.position_per_m, 0.0);
  EXPECT_GT(p.drift.yaw_per_rad, 0.0);
  EXPECT_GT(p.drift.yaw_per_m, 0.0);
  EXPECT_GT(p.drift.height_per_m, 0.0);
  EXPECT_FALSE(noise_model(p.sensor).validation_error().has_value());
}

TEST(RobotProfile, HexapodIsTheSmallSlowWalkerWithTheDepthCamera) {
  const RobotProfile p = hexapod_profile();
  EXPECT_EQ(p.name, "hexapod");
  expect_sane(p);
  EXPECT_NEAR(p.radius_m, 0.3, 0.05);
  EXPECT_GE(p.g_max_m, 0.08);
  EXPECT_LE(p.g_max_m, 0.12);
  EXPECT_GE(p.max_speed_mps, 0.1);
  EXPECT_LE(p.max_speed_mps, 0.2);
  const auto* camera = std::get_if<RgbdCameraSpec>(&p.sensor);
  ASSERT_NE(camera, nullptr);
  EXPECT_GE(camera->columns * camera->rows, 60000);
  EXPECT_DOUBLE_EQ(camera->rate_hz, 5.0);
  EXPECT_DOUBLE_EQ(camera->horizontal_fov_deg, 87.0);
  EXPECT_DOUBLE_EQ(camera->vertical_fov_deg, 58.0);
  // The lowest camera ray reaches the floor close in front of the robot (so it maps where it is
  // about to walk), and the top of the image is at or above the horizon.
  const double lowest_deg = p.sensor_pitch_deg + 0.5 * camera->vertical_fov_deg;
  const double floor_ahead =
      p.sensor_forward_m + p.sensor_height_m / std::tan(lowest_deg * std::numbers::pi / 180.0);
  EXPECT_LT(floor_ahead, 2.0 * p.radius_m);
  EXPECT_GE(0.5 * camera->vertical_fov_deg, p.sensor_pitch_deg);
  // About 1 % of the distance (T265) at a few tens of metres: between 0.5 % and 2 % at 25 m.
  const double drift_25m = p.drift.position_per_m * std::sqrt(25.0);
  EXPECT_GE(drift_25m, 0.005 * 25.0);
  EXPECT_LE(drift_25m, 0.02 * 25.0);
}

TEST(RobotProfile, WheeledIsTheHuskyWithTheLidar) {
  const RobotProfile p = wheeled_profile();
  EXPECT_EQ(p.name, "wheeled");
  expect_sane(p);
  EXPECT_NEAR(p.radius_m, 0.5, 0.1);
  EXPECT_NEAR(p.g_max_m, 0.08, 0.02);
  EXPECT_NEAR(p.max_speed_mps, 1.0, 0.2);
  const auto* lidar = std::get_if<LidarSpec>(&p.sensor);
  ASSERT_NE(lidar, nullptr);
  EXPECT_EQ(lidar->beams, 16);
  EXPECT_DOUBLE_EQ(lidar->rate_hz, 10.0);
  EXPECT_GE(lidar->max_range_m, 25.0);
  // ICP + odometry: 0.2 - 0.5 % of the distance at 100 m.
  const double drift_100m = p.drift.position_per_m * std::sqrt(100.0);
  EXPECT_GE(drift_100m, 0.001 * 100.0);
  EXPECT_LE(drift_100m, 0.005 * 100.0);
  // ICP against the map it has built: registered back on its own track, within a few metres
  // of it (less than the lidar's range), realigned over a couple of metres.
  EXPECT_GT(p.drift.revisit_radius_m, 0.0);
  EXPECT_LT(p.drift.revisit_radius_m, lidar->max_range_m);
  EXPECT_GT(p.drift.realign_m, 0.0);
  EXPECT_LE(p.drift.anchor_spacing_m, p.drift.revisit_radius_m);
  // The hexapod's visual-inertial tracker keeps drifting (no registration).
  EXPECT_EQ(hexapod_profile().drift.revisit_radius_m, 0.0);
}

TEST(RobotProfile, TheTwoRobotsDiffer) {
  const RobotProfile h = hexapod_profile();
  const RobotProfile w = wheeled_profile();
  EXPECT_LT(h.radius_m, w.radius_m);
  EXPECT_LT(h.max_speed_mps, w.max_speed_mps);
  EXPECT_GT(h.g_max_m, w.g_max_m);  // legs step over more than wheels roll over
  EXPECT_GT(h.drift.position_per_m, w.drift.position_per_m);
  EXPECT_GT(h.drift.yaw_per_rad, w.drift.yaw_per_rad);
  EXPECT_NE(h.sensor.index(), w.sensor.index());
}

TEST(RobotProfile, ByName) {
  EXPECT_EQ(robot_profile("hexapod").name, "hexapod");
  EXPECT_EQ(robot_profile("wheeled").name, "wheeled");
  EXPECT_EQ(robot_profile("wheeled").radius_m, wheeled_profile().radius_m);
  try {
    robot_profile("tracked");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("tracked"), std::string::npos) << message;
    EXPECT_NE(message.find("hexapod"), std::string::npos) << message;
    EXPECT_NE(message.find("wheeled"), std::string::npos) << message;
  }
  EXPECT_THROW(robot_profile(""), std::invalid_argument);
  EXPECT_THROW(robot_profile("Hexapod"), std::invalid_argument);
}

}  // namespace
}  // namespace burrow::robot

namespace burrow::robot {
namespace {

// Both trackers register against what they have just seen (ICP against the map, features in the
// cameras): turning to and fro on the spot, 150 rad in all with no net turn (a few minutes of a
// mission's goal changes), leaves the heading within a degree and a half (one standard
// deviation), where a gyro integrated alone would drift with every radian.
TEST(RobotProfile, TurningToAndFroKeepsTheHeadingWithinADegreeAndAHalf) {
  for (const RobotProfile& p : {hexapod_profile(), wheeled_profile()}) {
    SCOPED_TRACE(p.name);
    const double sd = p.drift.yaw_per_rad * std::sqrt(150.0);
    EXPECT_LT(sd, 1.5 * 3.14159265358979 / 180.0);
    // A net full turn costs under a degree through the scale error (one standard deviation).
    EXPECT_LT(p.drift.yaw_scale_sd * 2.0 * 3.14159265358979, 3.14159265358979 / 180.0);
  }
}

}  // namespace
}  // namespace burrow::robot
