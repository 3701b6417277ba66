// burrow explore's recorder -> the bag CloudSource: the same clouds (finite points, bit for bit)
// with the same sensor poses (map <- base <- sensor, composed by tf2 from the bag), and the map
// built from the bag equals the map built from the original clouds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "burrow/explore/explorer.h"
#include "burrow/explore/replay.h"
#include "burrow/map/checksum.h"
#include "burrow/map/tiled_tree.h"
#include "burrow/ros/bridge/bag_cloud_source.h"
#include "burrow/ros/bridge/bag_recorder.h"
#include "burrow/ros/offline_map.h"
#include "temp_dir.h"

namespace burrow::ros {
namespace {

struct Frame {
  double t;
  sensor::PointCloud cloud;
  sensor::Pose body;
};

sensor::Pose pose(double x, double y, double z, double yaw, double pitch) {
  sensor::Pose p = sensor::Pose::Identity();
  p.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

// A robot driving along x over a tilted floor, seen from a sensor pitched down.
std::vector<Frame> frames(int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::vector<Frame> out;
  for (int k = 0; k < n; ++k) {
    Frame f;
    f.t = 0.1 * k;
    f.body = pose(0.2 * k, 0.05 * k, 0.0, 0.03 * k, 0.0);
    for (int p = 0; p < 400; ++p) {
      const float x = 1.0f + std::abs(u(rng)), y = u(rng);
      f.cloud.points.emplace_back(x, y, -0.5f + 0.02f * x);
    }
    f.cloud.points.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f);
    out.push_back(std::move(f));
  }
  return out;
}

const sensor::Pose kMount = pose(0.1, 0.0, 0.5, 0.0, 0.35);

TEST(BagRoundTrip, CloudsAndPosesComeBackAndMapTheSame) {
  TempDir dir;
  const auto bag = dir.path() / "run.bag";
  const auto input = frames(30);
  {
    BagRecorder rec(bag);
    for (const auto& f : input) rec.write({f.t, &f.cloud, f.body, kMount});
    rec.close();
    EXPECT_EQ(rec.scans(), 30);
  }
  BagCloudSource source(bag);
  sensor::StampedCloud c;
  std::size_t k = 0;
  std::vector<sensor::StampedCloud> read;
  while (source.next(c)) {
    ASSERT_LT(k, input.size());
    EXPECT_DOUBLE_EQ(c.stamp_s, kSimEpochS + input[k].t);
    ASSERT_EQ(c.points.points.size(), input[k].cloud.points.size() - 1);  // the NaN skipped
    for (std::size_t p = 0; p + 1 < input[k].cloud.points.size(); ++p) {
      ASSERT_EQ(c.points.points[p], input[k].cloud.points[p]);
    }
    const sensor::Pose expected = input[k].body * kMount;
    EXPECT_LT((c.sensor_pose.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-12) << k;
    read.push_back(c);
    ++k;
  }
  EXPECT_EQ(k, input.size());
  EXPECT_EQ(source.dropped_without_tf(), 0);
  EXPECT_EQ(source.nonfinite_points_skipped(), 30);

  // The offline build from the bag against a replay of the clouds read (independent of the
  // CloudSource plumbing): same checksum.
  NodeParams params;
  params.storage = "quadtree";
  BagCloudSource again(bag);
  const OfflineMapResult offline = build_offline_map(params, again, dir.path() / "m.burrow");
  EXPECT_EQ(offline.clouds, 30);
  EXPECT_GT(offline.known_cells, 1000u);
  explore::Explorer reference(explorer_config(params));
  for (const auto& r : read) explore::integrate_recorded(reference, r);
  EXPECT_EQ(offline.checksum, map::content_checksum(reference.map()));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "m.burrow"));
}

// An organised lidar scan, firing-major as the simulated lidar delivers it: `beams` beams from
// 15 degrees down to 15 degrees up in each of `firings` firings round the sensor, ending on a
// floor 0.6 m below or a wall 4 m away, or without a return (1000 km out, as the simulator
// delivers one).
sensor::PointCloud organised_scan(std::uint32_t beams, std::uint32_t firings, int k) {
  sensor::PointCloud cloud;
  cloud.layout = {beams, sensor::ScanLayout::Order::kFiringMajor};
  for (std::uint32_t f = 0; f < firings; ++f) {
    const double az = 2.0 * M_PI * (f + 0.01 * k) / firings;
    for (std::uint32_t b = 0; b < beams; ++b) {
      const double e = (-15.0 + 30.0 * b / (beams - 1)) * M_PI / 180.0;
      const Eigen::Vector3d dir(std::cos(e) * std::cos(az), std::cos(e) * std::sin(az),
                                std::sin(e));
      double r = 4.0 / std::max(1e-9, std::cos(e));
      if (dir.z() < 0.0) r = std::min(r, 0.6 / -dir.z());
      if (dir.z() > 0.0 && f % 7 == 0) r = 1e6;  // no return
      cloud.points.push_back((r * dir).cast<float>());
    }
  }
  return cloud;
}

// A bag of organised scans reads back as organised ring-major scans (a ring a row, as a driver
// publishes them): every point in its place, and the map the same as the one built from the
// firing-major scans recorded.
TEST(BagRoundTrip, OrganisedScansComeBackRingMajorAndMapTheSame) {
  TempDir dir;
  const auto bag = dir.path() / "organised.bag";
  constexpr std::uint32_t kBeams = 16, kFirings = 256;
  std::vector<Frame> input;
  for (int k = 0; k < 10; ++k) {
    input.push_back(
        {0.1 * k, organised_scan(kBeams, kFirings, k), pose(0.3 * k, 0.0, 0.0, 0.0, 0.0)});
  }
  {
    BagRecorder rec(bag);
    for (const auto& f : input) rec.write({f.t, &f.cloud, f.body, pose(0.0, 0.0, 0.6, 0.0, 0.0)});
    rec.close();
  }
  BagCloudSource source(bag);
  sensor::StampedCloud c;
  std::size_t k = 0;
  while (source.next(c)) {
    ASSERT_LT(k, input.size());
    EXPECT_EQ(c.points.layout, (sensor::ScanLayout{kBeams, sensor::ScanLayout::Order::kRingMajor}));
    ASSERT_EQ(c.points.points.size(), input[k].cloud.points.size());
    for (std::uint32_t f = 0; f < kFirings; ++f) {
      for (std::uint32_t b = 0; b < kBeams; ++b) {
        ASSERT_EQ(c.points.points[b * kFirings + f], input[k].cloud.points[f * kBeams + b]);
      }
    }
    ++k;
  }
  EXPECT_EQ(k, input.size());
  NodeParams params;  // the wheeled robot: its lidar's free-space test takes the firings
  BagCloudSource again(bag);
  const OfflineMapResult offline = build_offline_map(params, again, dir.path() / "o.burrow");
  EXPECT_GT(offline.known_cells, 1000u);
  explore::Explorer reference(explorer_config(params));
  for (const auto& f : input) {
    explore::integrate_recorded(
        reference, {kSimEpochS + f.t, f.cloud, f.body * pose(0.0, 0.0, 0.6, 0.0, 0.0)});
  }
  EXPECT_EQ(offline.checksum, map::content_checksum(reference.map()));
}

}  // namespace
}  // namespace burrow::ros
