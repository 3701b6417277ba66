#include "burrow/sim/sim_sensors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "burrow/robot/robot_profile.h"
#include "burrow/robot/sensor_models.h"
#include "burrow/sensor/cloud_to_measurements.h"
#include "burrow/sim/builtin_worlds.h"
#include "burrow/sim/robot_motion.h"
#include "burrow/sim/world.h"

namespace burrow::sim {
namespace {

using robot::LidarSpec;
using robot::RgbdCameraSpec;
using robot::SensorSpec;

using std::numbers::pi;
constexpr double kDeg = pi / 180.0;

// The plane x = d, 200 m x 200 m, as two triangles.
World wall_at(double d) {
  TriangleMesh mesh;
  const auto x = static_cast<float>(d);
  mesh.vertices = {
      {x, -100.0f, -100.0f}, {x, 100.0f, -100.0f}, {x, 100.0f, 100.0f}, {x, -100.0f, 100.0f}};
  mesh.triangles = {{0, 2, 1}, {0, 3, 2}};
  StartPose start;
  start.z = 0.0;
  return World("wall", std::move(mesh), start);
}

// The inside of the cube [-h, h]^3 (12 triangles).
World box(double h) {
  TriangleMesh mesh;
  const auto f = static_cast<float>(h);
  for (int k = 0; k < 8; ++k) {
    mesh.vertices.emplace_back((k & 1) ? f : -f, (k & 2) ? f : -f, (k & 4) ? f : -f);
  }
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& q : quads) {
    mesh.triangles.emplace_back(q[0], q[1], q[2]);
    mesh.triangles.emplace_back(q[0], q[2], q[3]);
  }
  StartPose start;
  start.z = -h;
  return World("box", std::move(mesh), start);
}

double azimuth(const Eigen::Vector3f& p) {
  return std::atan2(p.y(), p.x());
}
double elevation_in_image(const Eigen::Vector3f& p) {
  return std::atan2(p.z(), p.x());
}
double elevation(const Eigen::Vector3f& p) {
  return std::atan2(p.z(), std::hypot(p.x(), p.y()));
}

// Mean and standard deviation.
struct Moments {
  double mean = 0.0;
  double stddev = 0.0;
};
Moments moments(const std::vector<double>& v) {
  double s = 0.0, ss = 0.0;
  for (double x : v) s += x;
  const double mean = s / static_cast<double>(v.size());
  for (double x : v) ss += (x - mean) * (x - mean);
  return {mean, std::sqrt(ss / static_cast<double>(v.size() - 1))};
}

TEST(Scanner, CameraRaysFillTheFieldOfView) {
  const RgbdCameraSpec spec;
  const Scanner scanner(spec);
  ASSERT_EQ(scanner.ray_count(), static_cast<std::size_t>(spec.columns * spec.rows));
  EXPECT_GE(scanner.ray_count(), 60000u);
  EXPECT_DOUBLE_EQ(scanner.rate_hz(), 5.0);
  const double half_h = 0.5 * spec.horizontal_fov_deg * kDeg;
  const double half_v = 0.5 * spec.vertical_fov_deg * kDeg;
  double max_az = 0.0, max_el = 0.0;
  for (const auto& d : scanner.directions()) {
    ASSERT_NEAR(d.norm(), 1.0, 1e-6);
    ASSERT_GT(d.x(), 0.0f);
    ASSERT_LE(std::abs(azimuth(d)), half_h);
    ASSERT_LE(std::abs(elevation_in_image(d)), half_v);
    max_az = std::max(max_az, std::abs(azimuth(d)));
    max_el = std::max(max_el, std::abs(elevation_in_image(d)));
  }
  // The outermost pixel centres are within a pixel of the edges.
  EXPECT_GT(max_az, half_h - spec.horizontal_fov_deg * kDeg / spec.columns);
  EXPECT_GT(max_el, half_v - spec.vertical_fov_deg * kDeg / spec.rows);
  // Row 0 is the top, column 0 the left (+y, +z in the sensor frame).
  EXPECT_GT(scanner.directions().front().y(), 0.0f);
  EXPECT_GT(scanner.directions().front().z(), 0.0f);
  EXPECT_LT(scanner.directions().back().y(), 0.0f);
  EXPECT_LT(scanner.directions().back().z(), 0.0f);
}

TEST(Scanner, CameraCloudOfAWallHasTheStructuredLightNoise) {
  const double d = 5.0;
  const World world = wall_at(d);
  const RgbdCameraSpec spec;
  const Scanner scanner(spec);
  const sensor::PointCloud cloud = scanner.scan(world, sensor::Pose::Identity(), 17);
  // Every ray meets the wall within 5 / cos(corner angle) = 7.4 m, far inside the range.
  ASSERT_EQ(cloud.size(), scanner.ray_count());
  const sensor::NoiseModel noise = robot::noise_model(spec);
  std::vector<double> z_scores;
  for (const auto& p : cloud.points) {
    const double r = p.cast<double>().norm();
    ASSERT_GE(r, spec.min_range_m);
    ASSERT_LE(r, spec.max_range_m);
    ASSERT_LE(std::abs(azimuth(p)), 0.5 * spec.horizontal_fov_deg * kDeg);
    ASSERT_LE(std::abs(elevation_in_image(p)), 0.5 * spec.vertical_fov_deg * kDeg);
    // The true range along the point's ray.
    const double truth = d * r / p.x();
    z_scores.push_back((r - truth) / noise.sigma(truth));
  }
  const Moments m = moments(z_scores);
  const double n = static_cast<double>(z_scores.size());
  EXPECT_NEAR(m.mean, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(m.stddev, 1.0, 4.0 / std::sqrt(2.0 * n));
}

// At a known distance the range error's standard deviation is sigma0 + k r^2.
TEST(Scanner, CameraRangeNoiseAtKnownDistances) {
  RgbdCameraSpec spec;
  spec.horizontal_fov_deg = 1.0;  // all rays within half a degree of the axis: r = d
  spec.vertical_fov_deg = 1.0;
  spec.columns = 100;
  spec.rows = 100;
  const Scanner scanner(spec);
  for (const double d : {0.5, 2.0, 6.0}) {
    SCOPED_TRACE(d);
    const World world = wall_at(d);
    std::vector<double> errors;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      for (const auto& p : scanner.scan(world, sensor::Pose::Identity(), seed).points) {
        const double r = p.cast<double>().norm();
        errors.push_back(r - d * r / p.x());
      }
    }
    ASSERT_EQ(errors.size(), 3 * scanner.ray_count());
    const double sigma = spec.sigma0_m + spec.k_per_m * d * d;
    const Moments m = moments(errors);
    const double n = static_cast<double>(errors.size());
    EXPECT_NEAR(m.mean, 0.0, 4.0 * sigma / std::sqrt(n));
    EXPECT_NEAR(m.stddev / sigma, 1.0, 4.0 / std::sqrt(2.0 * n));
  }
}

TEST(Scanner, CameraKeepsOnlyRangesWithinItsLimits) {
  const RgbdCameraSpec spec;
  const Scanner scanner(spec);
  EXPECT_TRUE(scanner.scan(wall_at(0.1), sensor::Pose::Identity(), 1).empty());   // too close
  EXPECT_TRUE(scanner.scan(wall_at(12.0), sensor::Pose::Identity(), 1).empty());  // too far
  // Facing away from the wall: nothing to see.
  sensor::Pose back = sensor::Pose::Identity();
  back.linear() = Eigen::AngleAxisd(pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(scanner.scan(wall_at(3.0), back, 1).empty());
  // At 9 m the centre of the image is in range, the edges (9 / cos > 10 m) are not.
  const sensor::PointCloud cloud = scanner.scan(wall_at(9.0), sensor::Pose::Identity(), 1);
  EXPECT_GT(cloud.size(), 1000u);
  EXPECT_LT(cloud.size(), scanner.ray_count() / 2);
  for (const auto& p : cloud.points) {
    const double r = p.cast<double>().norm();
    ASSERT_GE(r, spec.min_range_m);
    ASSERT_LE(r, spec.max_range_m);
  }
}

TEST(Scanner, CloudIsInTheSensorFrameOfThePose) {
  const double d = 5.0;
  const World world = wall_at(d);
  const RgbdCameraSpec spec;
  sensor::Pose pose = sensor::Pose::Identity();
  pose.translation() = Eigen::Vector3d(1.0, 2.0, 0.5);
  pose.linear() = (Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  const sensor::PointCloud cloud = scan(world, spec, pose, 5);
  ASSERT_GT(cloud.size(), 10000u);
  const sensor::NoiseModel noise = robot::noise_model(spec);
  for (const auto& p : cloud.points) {
    const Eigen::Vector3d q = pose * p.cast<double>();
    // On the wall, up to the noise along the ray (6 sigma).
    ASSERT_LT(std::abs(q.x() - d), 6.0 * noise.sigma(p.cast<double>().norm()));
  }
}

TEST(Scanner, LidarDeliversBeamsWithoutReturnAtTwiceItsRange) {
  // Inside a box 40 m to every face, no beam returns within the 30 m range: each comes as a
  // point 1000 km out along its beam (the builder's rays free up to the maximum range), or not
  // at all when report_no_returns is off.
  LidarSpec spec;
  const World world = box(40.0);
  const sensor::PointCloud cloud = Scanner(spec).scan(world, sensor::Pose::Identity(), 3);
  ASSERT_EQ(cloud.size(), static_cast<std::size_t>(spec.beams * spec.azimuth_steps));
  for (const auto& p : cloud.points) {
    ASSERT_NEAR(p.cast<double>().norm(), kNoReturnRangeM, 1e-6 * kNoReturnRangeM);
    ASSERT_LE(std::abs(elevation(p)), 0.5 * spec.vertical_fov_deg * kDeg + 1e-6);
  }
  spec.report_no_returns = false;
  EXPECT_TRUE(Scanner(spec).scan(world, sensor::Pose::Identity(), 3).empty());
}

TEST(Scanner, LidarRingsAndFullCircle) {
  const LidarSpec spec;
  const Scanner scanner(spec);
  ASSERT_EQ(scanner.ray_count(), static_cast<std::size_t>(spec.beams * spec.azimuth_steps));
  EXPECT_DOUBLE_EQ(scanner.rate_hz(), 10.0);
  const World world = box(10.0);
  const sensor::PointCloud cloud = scanner.scan(world, sensor::Pose::Identity(), 3);
  // Everything within 10 * sqrt(3) = 17.3 m < 30 m hits a wall.
  ASSERT_EQ(cloud.size(), scanner.ray_count());
  // Each point lies on one of the beams, spread evenly over +-15 degrees, 1024 points each.
  std::vector<int> per_beam(static_cast<std::size_t>(spec.beams), 0);
  const double spacing = spec.vertical_fov_deg * kDeg / (spec.beams - 1);
  std::vector<double> azimuths;
  std::vector<double> z_scores;
  for (const auto& p : cloud.points) {
    const double b = (elevation(p) + 0.5 * spec.vertical_fov_deg * kDeg) / spacing;
    const long beam = std::lround(b);
    ASSERT_NEAR(b, static_cast<double>(beam), 1e-4);
    ASSERT_GE(beam, 0);
    ASSERT_LT(beam, spec.beams);
    ++per_beam[static_cast<std::size_t>(beam)];
    azimuths.push_back(azimuth(p));
    // True range to the box along the ray: the nearest face.
    const Eigen::Vector3d u = p.cast<double>().normalized();
    const double truth = 10.0 / u.cwiseAbs().maxCoeff();
    z_scores.push_back((p.cast<double>().norm() - truth) / spec.sigma_m);
  }
  for (int count : per_beam) EXPECT_EQ(count, spec.azimuth_steps);
  // 360 degrees: no gap between neighbouring azimuths wider than one step.
  std::sort(azimuths.begin(), azimuths.end());
  double widest = azimuths.front() + 2.0 * pi - azimuths.back();
  for (std::size_t k = 1; k < azimuths.size(); ++k) {
    widest = std::max(widest, azimuths[k] - azimuths[k - 1]);
  }
  EXPECT_LT(widest, 2.0 * pi / spec.azimuth_steps * 1.01);
  // Constant noise.
  const Moments m = moments(z_scores);
  const double n = static_cast<double>(z_scores.size());
  EXPECT_NEAR(m.mean, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(m.stddev, 1.0, 4.0 / std::sqrt(2.0 * n));
}

TEST(Scanner, LidarScanIsOrganisedAndItsFiringsAreItsAzimuthColumns) {
  // A lidar scan that keeps every beam says so (sensor::ScanLayout, firing-major), and test (d)
  // then takes its firings for columns; without the layout (a recorded scan, say) it takes the
  // azimuth columns (sensor::FreeSpaceBelowTest). The simulated firings lie at the centres of the
  // azimuth steps, so every ray's azimuth column is its firing and both give the same verdicts:
  // the wheeled robot's 16 x 1024 lidar and a 64 x 2048 one at the start of `network`.
  const World world = make_builtin_world("network", 1);
  robot::RobotProfile profile = robot::robot_profile("wheeled");
  RobotState s;
  s.x = world.start().x;
  s.y = world.start().y;
  s.yaw = world.start().yaw;
  s.z = world.start().z.value_or(0.0);
  LidarSpec dense = std::get<LidarSpec>(profile.sensor);
  dense.beams = 64;
  dense.vertical_fov_deg = 45.0;
  dense.azimuth_steps = 2048;
  for (const LidarSpec& spec : {std::get<LidarSpec>(profile.sensor), dense}) {
    SCOPED_TRACE(testing::Message() << spec.beams << " x " << spec.azimuth_steps);
    profile.sensor = spec;
    const sensor::Pose pose = sensor_pose(s, profile);
    const sensor::PointCloud cloud = Scanner(spec).scan(world, pose, 11);
    const auto beams = static_cast<std::uint32_t>(spec.beams);
    ASSERT_EQ(cloud.size(), std::size_t{beams} * static_cast<std::size_t>(spec.azimuth_steps));
    EXPECT_EQ(cloud.layout, (sensor::ScanLayout{beams, sensor::ScanLayout::Order::kFiringMajor}));
    const double per_rad = spec.azimuth_steps / (2.0 * pi);
    for (std::size_t k = 0; k < cloud.size(); ++k) {
      const auto x = static_cast<double>(cloud.points[k].x());
      const auto y = static_cast<double>(cloud.points[k].y());
      if (!(std::hypot(x, y) > 0.0)) continue;
      const auto c = static_cast<long long>(std::floor(std::atan2(y, x) * per_rad + 0.5));
      ASSERT_EQ((c % spec.azimuth_steps + spec.azimuth_steps) % spec.azimuth_steps,
                static_cast<long long>(k / beams))
          << "point " << k;
    }
    sensor::SurfaceFilterConfig filter;
    filter.free_space_below = robot::free_space_test(spec);
    sensor::HeightMeasurementBuilder builder(map::MapGeometry(0.075), robot::noise_model(spec),
                                             filter);
    const sensor::MeasurementBatch organised = builder.build(cloud, pose);
    const sensor::MeasurementBatch& by_azimuth =
        builder.build(sensor::PointSpan(cloud.points), pose);
    EXPECT_GT(organised.stats.over_free_space, cloud.size() / 10);
    EXPECT_EQ(organised.stats, by_azimuth.stats);
    ASSERT_EQ(organised.measurements.size(), by_azimuth.measurements.size());
    for (std::size_t k = 0; k < organised.measurements.size(); ++k) {
      const map::CellMeasurement& a = organised.measurements[k];
      const map::CellMeasurement& b = by_azimuth.measurements[k];
      ASSERT_TRUE(a.index == b.index && a.measurement.height == b.measurement.height &&
                  a.measurement.variance == b.measurement.variance)
          << "measurement " << k;
    }
  }
  // A scan that lost beams is not organised.
  LidarSpec spec;
  spec.report_no_returns = false;
  EXPECT_FALSE(Scanner(spec).scan(box(40.0), sensor::Pose::Identity(), 3).layout.organised());
  const RgbdCameraSpec camera;
  EXPECT_FALSE(Scanner(camera).scan(box(5.0), sensor::Pose::Identity(), 3).layout.organised());
}

TEST(Scanner, SameSeedSameCloudOtherSeedOtherNoise) {
  // Surfaces well inside the ranges, so that the noise never moves a point across a limit.
  const World wall = wall_at(4.0);
  const World room = box(8.0);
  for (const SensorSpec& spec : {SensorSpec{RgbdCameraSpec{}}, SensorSpec{LidarSpec{}}}) {
    SCOPED_TRACE(spec.index());
    const World& world = spec.index() == 0 ? wall : room;
    const Scanner scanner(spec);
    const sensor::PointCloud a = scanner.scan(world, sensor::Pose::Identity(), 99);
    const sensor::PointCloud b = scanner.scan(world, sensor::Pose::Identity(), 99);
    const sensor::PointCloud c = scan(world, spec, sensor::Pose::Identity(), 99);
    const sensor::PointCloud other = scanner.scan(world, sensor::Pose::Identity(), 100);
    ASSERT_GT(a.size(), 1000u);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.points, c.points);
    ASSERT_EQ(other.size(), a.size());
    std::size_t same = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      // Same ray, different range.
      ASSERT_NEAR(a.points[k].normalized().dot(other.points[k].normalized()), 1.0, 1e-6);
      same += a.points[k] == other.points[k] ? 1 : 0;
    }
    EXPECT_LT(same, a.size() / 100);
  }
}

TEST(Scanner, SamplesEveryRobotProfilesSensor) {
  for (const robot::RobotProfile& p : {robot::hexapod_profile(), robot::wheeled_profile()}) {
    SCOPED_TRACE(p.name);
    const Scanner scanner(p.sensor);
    EXPECT_GT(scanner.ray_count(), 0u);
  }
}

TEST(Scanner, RejectsSpecsItCannotSample) {
  RgbdCameraSpec camera;
  camera.columns = 0;
  EXPECT_THROW(Scanner{camera}, std::invalid_argument);
  camera = RgbdCameraSpec{};
  camera.horizontal_fov_deg = 180.0;
  EXPECT_THROW(Scanner{camera}, std::invalid_argument);
  camera = RgbdCameraSpec{};
  camera.min_range_m = 20.0;
  EXPECT_THROW(Scanner{camera}, std::invalid_argument);
  LidarSpec lidar;
  lidar.beams = 0;
  EXPECT_THROW(Scanner{lidar}, std::invalid_argument);
  lidar = LidarSpec{};
  lidar.sigma_m = -1.0;
  EXPECT_THROW(Scanner{lidar}, std::invalid_argument);
  lidar = LidarSpec{};
  lidar.beams = 1;  // a single ring, on the horizon
  const Scanner one(lidar);
  for (const auto& d : one.directions()) EXPECT_EQ(d.z(), 0.0f);
}

}  // namespace
}  // namespace burrow::sim
