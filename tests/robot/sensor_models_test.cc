#include "burrow/robot/sensor_models.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "burrow/map/cell.h"

namespace burrow::robot {
namespace {

TEST(NoiseModel, MatchesTheSensorSpec) {
  RgbdCameraSpec camera;
  camera.sigma0_m = 0.002;
  camera.k_per_m = 0.003;
  camera.min_range_m = 0.3;
  camera.max_range_m = 8.0;
  const sensor::NoiseModel rgbd = noise_model(camera);
  ASSERT_EQ(rgbd.kind(), sensor::NoiseModel::Kind::kRgbd);
  EXPECT_DOUBLE_EQ(rgbd.sigma(2.0), 0.002 + 0.003 * 4.0);
  EXPECT_DOUBLE_EQ(rgbd.min_range_m(), 0.3);
  EXPECT_DOUBLE_EQ(rgbd.max_range_m(), 8.0);
  LidarSpec lidar;
  lidar.sigma_m = 0.02;
  const sensor::NoiseModel l = noise_model(lidar);
  ASSERT_EQ(l.kind(), sensor::NoiseModel::Kind::kLidar);
  EXPECT_DOUBLE_EQ(l.sigma(1.0), 0.02);
  EXPECT_DOUBLE_EQ(l.sigma(30.0), 0.02);
  EXPECT_DOUBLE_EQ(l.min_range_m(), lidar.min_range_m);
  EXPECT_DOUBLE_EQ(l.max_range_m(), lidar.max_range_m);
}

TEST(MappingNoiseModel, AddsTheHeadingTermToTheLidarsPerMetreTerm) {
  RobotProfile p = wheeled_profile();
  LidarSpec lidar;
  lidar.sigma_m = 0.02;
  p.sensor = lidar;
  p.mapping_heading_sigma_rad = 0.0;
  EXPECT_DOUBLE_EQ(mapping_noise_model(p).sigma(30.0), 0.02);  // the sensor's alone
  p.mapping_heading_sigma_rad = 0.03;
  const sensor::NoiseModel m = mapping_noise_model(p);
  ASSERT_EQ(m.kind(), sensor::NoiseModel::Kind::kLidar);
  for (const double r : {0.5, 4.0, 30.0}) {
    EXPECT_NEAR(m.variance(r), 0.02 * 0.02 + (0.03 * r) * (0.03 * r), 1e-12) << r;
  }
  EXPECT_DOUBLE_EQ(m.min_range_m(), lidar.min_range_m);
  EXPECT_DOUBLE_EQ(m.max_range_m(), lidar.max_range_m);
}

TEST(MappingNoiseModel, RefusesAHeadingTermItCannotApply) {
  RobotProfile camera = hexapod_profile();
  EXPECT_DOUBLE_EQ(mapping_noise_model(camera).sigma(5.0), noise_model(camera.sensor).sigma(5.0));
  camera.mapping_heading_sigma_rad = 0.01;
  EXPECT_THROW(mapping_noise_model(camera), std::invalid_argument);
  RobotProfile lidar = wheeled_profile();
  for (const double bad : {-0.01, std::nan(""), std::numeric_limits<double>::infinity()}) {
    lidar.mapping_heading_sigma_rad = bad;
    EXPECT_THROW(mapping_noise_model(lidar), std::invalid_argument) << bad;
  }
}

// Why the wheeled robot's map carries the heading term: a passage first seen from 30 m with the
// walls drawn into it (the heading a little off) must open once the robot looks from 3 m. By
// equations (1)-(2), 100 far scans of a 1 m high smear, then 30 near ones (3 s) of the floor.
TEST(MappingNoiseModel, NearScansOfAPassageOutweighManyFarOnes) {
  const auto fused = [](const sensor::NoiseModel& noise) {
    const map::HeightMeasurement far{1.0f, static_cast<float>(noise.variance(30.0))};
    const map::HeightMeasurement near{0.0f, static_cast<float>(noise.variance(3.0))};
    map::Cell c = map::first_measurement(far);
    for (int k = 1; k < 100; ++k) c = map::fuse(c, far);
    for (int k = 0; k < 30; ++k) c = map::fuse(c, near);
    return c.height;
  };
  const RobotProfile p = wheeled_profile();
  EXPECT_LT(fused(mapping_noise_model(p)), 0.05f);  // within g_max of the floor: open
  EXPECT_GT(fused(noise_model(p.sensor)), 0.7f);    // the sensor's noise alone keeps the smear
}

TEST(FreeSpaceTest, OnlyForTheLidarOneColumnPerAzimuthStep) {
  LidarSpec lidar;
  lidar.azimuth_steps = 900;
  const auto test = free_space_test(lidar);
  ASSERT_TRUE(test.has_value());
  EXPECT_EQ(test->azimuth_columns, 900);
  EXPECT_FALSE(free_space_test(RgbdCameraSpec{}).has_value());
}

}  // namespace
}  // namespace burrow::robot
