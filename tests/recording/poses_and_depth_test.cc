// Poses files, pinhole intrinsics, pose matrices and depth-image conversion against closed
// forms, and the real 3DMatch frames against their README.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "burrow/io/npy.h"
#include "burrow/io/png_image.h"
#include "burrow/recording/depth_images.h"
#include "burrow/recording/file_sources.h"
#include "burrow/recording/poses_file.h"
#include "bytes.h"

namespace burrow::recording {
namespace {

using testing::bytes_of;
using testing::error_of;
using ::testing::HasSubstr;

TEST(PosesFile, Values) {
  const auto poses = parse_poses(bytes_of("# file x y z qx qy qz qw\n\n"
                                          "a.pcd 1 2 3 0 0 0 1\n"
                                          "  b.ply -1 0 0.5 0 0 0.7071067811865476 "
                                          "0.7071067811865476\r\n"
                                          "c.xyz 0 0 0 0 0 2 0\n"),
                                 "p.txt");
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[0].file, "a.pcd");
  EXPECT_EQ(poses[0].line, 3u);
  EXPECT_TRUE(poses[0].pose.isApprox(Eigen::Isometry3d(Eigen::Translation3d(1, 2, 3))));
  // 90 degrees about z: the sensor's x axis is the map's y axis.
  EXPECT_EQ(poses[1].file, "b.ply");
  EXPECT_LT((poses[1].pose * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(-1, 1, 0.5)).norm(), 1e-12);
  // (0 0 2 0) is half a turn about z once normalised.
  EXPECT_LT(
      (poses[2].pose.rotation() - Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix()).norm(),
      1e-12);
}

TEST(PosesFile, RefusesBadLinesWithTheirNumber) {
  EXPECT_THAT(error_of([] { parse_poses(bytes_of("a 1 2 3 0 0 0 1\nb 1 2 3 0 0 0\n"), "p"); }),
              HasSubstr("p: line 2: 7 words, expected 8"));
  EXPECT_THAT(error_of([] { parse_poses(bytes_of("\na 1 2 3 0 0 0 1 extra\n"), "p"); }),
              HasSubstr("line 2: 9 words"));
  EXPECT_THAT(error_of([] { parse_poses(bytes_of("a 1 nan 3 0 0 0 1\n"), "p"); }),
              HasSubstr("line 1: 'nan' is not a finite number"));
  EXPECT_THAT(error_of([] { parse_poses(bytes_of("a 1 2 3 0 0 0 inf\n"), "p"); }),
              HasSubstr("'inf' is not a finite number"));
  EXPECT_THAT(error_of([] { parse_poses(bytes_of("a 1 2 3 0 0 0 0\n"), "p"); }),
              HasSubstr("line 1: the quaternion (0 0 0 0) is zero"));
  EXPECT_THAT(error_of([] { parse_poses(bytes_of("a 1 2 3 0 0 1e-9 0\n"), "p"); }),
              HasSubstr("is zero"));
  EXPECT_TRUE(parse_poses(bytes_of("# nothing\n"), "p").empty());
}

TEST(Intrinsics, PinholeMatrix) {
  const auto k = parse_intrinsics(bytes_of("500 0.5 320\n 0 510 240\n0 0 1\n"), "k.txt");
  EXPECT_EQ(k.fx, 500.0);
  EXPECT_EQ(k.fy, 510.0);
  EXPECT_EQ(k.cx, 320.0);
  EXPECT_EQ(k.cy, 240.0);
  EXPECT_EQ(k.skew, 0.5);
  EXPECT_THAT(error_of([] { parse_intrinsics(bytes_of("500 0 320 0 510 240 0 0"), "k"); }),
              HasSubstr("k: 8 numbers, expected 9"));
  EXPECT_THAT(error_of([] { parse_intrinsics(bytes_of("500 0 320 0 510 240 0 0 1 1"), "k"); }),
              HasSubstr("more than 9 numbers"));
  EXPECT_THAT(error_of([] { parse_intrinsics(bytes_of("500 0 320 0 510 240 0 1 1"), "k"); }),
              HasSubstr("not a pinhole matrix"));
  EXPECT_THAT(error_of([] { parse_intrinsics(bytes_of("0 0 320 0 510 240 0 0 1"), "k"); }),
              HasSubstr("focal lengths must be > 0"));
  EXPECT_THAT(error_of([] { parse_intrinsics(bytes_of("500 0 320 0 fy 240 0 0 1"), "k"); }),
              HasSubstr("k: line 1: 'fy' is not a finite number"));
}

TEST(PoseMatrix, RigidOnly) {
  const auto p = parse_pose_matrix(bytes_of("0 -1 0 1\n1 0 0 2\n0 0 1 3\n0 0 0 1\n"), "p.txt");
  EXPECT_LT((p * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 3, 3)).norm(), 1e-12);
  EXPECT_THAT(error_of([] { parse_pose_matrix(bytes_of("2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"), "p"); }),
              HasSubstr("p: not a rigid camera-to-world pose"));
  EXPECT_THAT(
      error_of([] { parse_pose_matrix(bytes_of("-1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"), "p"); }),
      HasSubstr("not a rigid"));  // a reflection
  EXPECT_THAT(error_of([] { parse_pose_matrix(bytes_of("1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1"), "p"); }),
              HasSubstr("not a rigid"));  // bottom row
  EXPECT_THAT(error_of([] { parse_pose_matrix(bytes_of("1 0 0 0 0 1 0 0 0 0 1 0"), "p"); }),
              HasSubstr("12 numbers, expected 16"));
}

TEST(DepthToCloud, ClosedForm) {
  io::Gray16Image depth{3, 2, 16, {1000, 0, 2500, 500, 20000, 65535}};
  const PinholeIntrinsics k{100.0, 200.0, 1.0, 0.5, 0.0};
  DepthConversion c;  // millimetres, 10 m
  const auto cloud = depth_to_cloud(depth, k, c);
  // (u, v, depth): (0, 0, 1), (2, 0, 2.5), (0, 1, 0.5); 0 is no return, 20 m and 65.5 m too far.
  ASSERT_EQ(cloud.size(), 3u);
  auto expect = [](const Eigen::Vector3f& p, double u, double v, double z,
                   const PinholeIntrinsics& kk) {
    EXPECT_NEAR(p.z(), z, 1e-6);
    EXPECT_NEAR(p.x(), (u - kk.cx) * z / kk.fx, 1e-6);
    EXPECT_NEAR(p.y(), (v - kk.cy) * z / kk.fy, 1e-6);
  };
  expect(cloud.points[0], 0, 0, 1.0, k);
  expect(cloud.points[1], 2, 0, 2.5, k);
  expect(cloud.points[2], 0, 1, 0.5, k);
  c.max_depth_m = 100.0;
  c.units_per_metre = 5000.0;  // TUM-style scale
  c.stride = 2;                // pixels (0, 0) and (2, 0)
  const auto strided = depth_to_cloud(depth, k, c);
  ASSERT_EQ(strided.size(), 2u);
  expect(strided.points[0], 0, 0, 0.2, k);
  expect(strided.points[1], 2, 0, 0.5, k);
  c.stride = 0;
  EXPECT_THROW(depth_to_cloud(depth, k, c), std::invalid_argument);
}

TEST(UpAxis, RotationsAreProperAndPutTheAxisUp) {
  const std::vector<std::pair<std::string, Eigen::Vector3d>> cases{
      {"+x", {1, 0, 0}},  {"x", {1, 0, 0}},  {"-x", {-1, 0, 0}}, {"+y", {0, 1, 0}},
      {"-y", {0, -1, 0}}, {"+z", {0, 0, 1}}, {"-z", {0, 0, -1}}};
  for (const auto& [name, axis] : cases) {
    const auto r = up_axis_rotation(name);
    ASSERT_TRUE(r.has_value()) << name;
    EXPECT_TRUE(sensor::is_valid_pose(*r)) << name;
    EXPECT_LT((*r * axis - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12) << name;
  }
  for (const char* bad : {"", "+", "up", "+w", "xx", "--z"}) {
    EXPECT_FALSE(up_axis_rotation(bad).has_value()) << bad;
  }
}

// A 3DMatch-style folder made by hand: the source's clouds and poses against closed forms.
TEST(DepthFolderSource, SyntheticFrames) {
  testing::ScratchDir dir;
  testing::write_file(dir / "camera-intrinsics.txt", std::string("2 0 1\n0 2 1\n0 0 1\n"));
  for (int f = 0; f < 2; ++f) {
    const std::string stem = "frame-00000" + std::to_string(f);
    io::write_png_gray16(
        dir / (stem + ".depth.png"),
        io::Gray16Image{2, 2, 16, {static_cast<std::uint16_t>(1000 + f), 0, 0, 3000}});
    testing::write_file(dir / (stem + ".pose.txt"),
                        "1 0 0 " + std::to_string(f) + "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  }
  DepthFolderSource source(dir.path());
  EXPECT_EQ(source.frames(), 2u);
  sensor::StampedCloud frame;
  for (int f = 0; f < 2; ++f) {
    ASSERT_TRUE(source.next(frame));
    EXPECT_EQ(frame.stamp_s, f);
    EXPECT_NEAR(frame.sensor_pose.translation().x(), f, 1e-12);
    ASSERT_EQ(frame.points.size(), 2u);
    const double z0 = (1000 + f) / 1000.0;
    EXPECT_NEAR(frame.points.points[0].x(), (0 - 1) * z0 / 2, 1e-6);
    EXPECT_NEAR(frame.points.points[0].z(), z0, 1e-6);
    EXPECT_NEAR(frame.points.points[1].x(), (1 - 1) * 3.0 / 2, 1e-6);
    EXPECT_NEAR(frame.points.points[1].y(), 0.0, 1e-6);
    EXPECT_NEAR(frame.points.points[1].z(), 3.0, 1e-6);
  }
  EXPECT_FALSE(source.next(frame));

  std::filesystem::remove(dir / "frame-000001.pose.txt");
  EXPECT_THAT(error_of([&] { DepthFolderSource s(dir.path()); }), HasSubstr("no pose file"));
  std::filesystem::remove(dir / "camera-intrinsics.txt");
  EXPECT_THAT(error_of([&] { DepthFolderSource s(dir.path()); }),
              HasSubstr("no camera-intrinsics.txt"));
}

TEST(DepthFolderSource, EightBitImageIsRefused) {
  testing::ScratchDir dir;
  testing::write_file(dir / "camera-intrinsics.txt", std::string("2 0 1 0 2 1 0 0 1"));
  io::write_png(dir / "frame-000000.depth.png", io::RgbImage(2, 2));
  testing::write_file(dir / "frame-000000.pose.txt",
                      std::string("1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"));
  DepthFolderSource source(dir.path());
  sensor::StampedCloud frame;
  EXPECT_THAT(error_of([&] { source.next(frame); }), HasSubstr("frame-000000.depth.png"));
}

TEST(CloudFolderSource, FramesInPosesOrderAndBadFramesSkippable) {
  testing::ScratchDir dir;
  testing::write_file(dir / "b.xyz", std::string("1 2 3\n"));
  testing::write_file(dir / "a.xyz", std::string("4 5 6\n7 8 9\n"));
  testing::write_file(dir / "bad.xyz", std::string("1 2\n"));
  testing::write_file(dir / "poses.txt", std::string("b.xyz 0 0 1 0 0 0 1\nbad.xyz 0 0 0 0 0 0 1\n"
                                                     "a.xyz 5 0 0 0 0 0 1\n"));
  CloudFolderSource source(dir.path(), dir / "poses.txt");
  EXPECT_EQ(source.frames(), 3u);
  sensor::StampedCloud frame;
  ASSERT_TRUE(source.next(frame));
  EXPECT_EQ(frame.points.size(), 1u);
  EXPECT_EQ(frame.sensor_pose.translation().z(), 1.0);
  EXPECT_THAT(error_of([&] { source.next(frame); }), HasSubstr("bad.xyz: line 1"));
  ASSERT_TRUE(source.next(frame));  // goes on after the bad frame
  EXPECT_EQ(frame.points.size(), 2u);
  EXPECT_EQ(frame.stamp_s, 2.0);
  EXPECT_EQ(frame.sensor_pose.translation().x(), 5.0);
  EXPECT_FALSE(source.next(frame));

  testing::write_file(dir / "poses2.txt",
                      std::string("a.xyz 0 0 0 0 0 0 1\nmissing.xyz 0 0 0 0 0 0 1\n"));
  EXPECT_THAT(error_of([&] { CloudFolderSource s(dir.path(), dir / "poses2.txt"); }),
              HasSubstr("poses2.txt: line 2: no cloud file"));
  testing::write_file(dir / "poses3.txt", std::string("a.las 0 0 0 0 0 0 1\n"));
  EXPECT_THAT(error_of([&] { CloudFolderSource s(dir.path(), dir / "poses3.txt"); }),
              HasSubstr("unknown cloud file extension"));
  testing::write_file(dir / "poses4.txt", std::string("# none\n"));
  EXPECT_THAT(error_of([&] { CloudFolderSource s(dir.path(), dir / "poses4.txt"); }),
              HasSubstr("no poses"));
}

// The five real frames of ../shared/data/rgbd-3dmatch, against what its README says:
// 640 x 480 16-bit depth in millimetres (0 = no return), fx = fy = 570.34, cx = 320, cy = 240,
// 4x4 camera-to-world poses.
TEST(DepthFolderSource, Real3DMatchFrames) {
  const std::filesystem::path dir = std::string(BURROW_SHARED_DIR) + "/data/rgbd-3dmatch";
  if (!std::filesystem::exists(dir / "camera-intrinsics.txt")) {
    GTEST_SKIP() << dir << " absent (shared data)";
  }
  DepthFolderSource source(dir);
  EXPECT_NEAR(source.intrinsics().fx, 570.34, 0.01);
  EXPECT_NEAR(source.intrinsics().fy, 570.34, 0.01);
  EXPECT_EQ(source.intrinsics().cx, 320.0);
  EXPECT_EQ(source.intrinsics().cy, 240.0);
  ASSERT_EQ(source.frames(), 5u);
  std::vector<std::filesystem::path> depth_files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().string().ends_with(".depth.png")) depth_files.push_back(e.path());
  }
  std::sort(depth_files.begin(), depth_files.end());
  sensor::StampedCloud frame;
  const auto& k = source.intrinsics();
  for (const auto& file : depth_files) {
    ASSERT_TRUE(source.next(frame));
    const io::Gray16Image depth = io::read_png_gray16(file);
    ASSERT_EQ(depth.width, 640);
    ASSERT_EQ(depth.height, 480);
    // Reference: every non-zero sample up to 10 m, in row order, back-projected by hand.
    std::size_t n = 0;
    double min_z = 1e9, max_z = 0;
    for (int v = 0; v < 480; ++v) {
      for (int u = 0; u < 640; ++u) {
        const auto s = depth.data[static_cast<std::size_t>(v * 640 + u)];
        if (s == 0 || s > 10000) continue;
        ASSERT_LT(n, frame.points.size()) << file;
        const Eigen::Vector3f& p = frame.points.points[n++];
        const double z = s / 1000.0;
        ASSERT_NEAR(p.z(), z, 1e-6);
        ASSERT_NEAR(p.x(), (u - 320.0) * z / k.fx, 1e-5);
        ASSERT_NEAR(p.y(), (v - 240.0) * z / k.fy, 1e-5);
        min_z = std::min(min_z, z);
        max_z = std::max(max_z, z);
      }
    }
    EXPECT_EQ(n, frame.points.size()) << file;
    // An indoor scene seen by a structured-light camera: most pixels have a return, all within
    // a few metres.
    EXPECT_GT(n, 640u * 480u / 2) << file;
    EXPECT_GT(min_z, 0.3) << file;
    EXPECT_LT(max_z, 8.0) << file;
    EXPECT_TRUE(sensor::is_valid_pose(frame.sensor_pose)) << file;
  }
  EXPECT_FALSE(source.next(frame));
}

}  // namespace
}  // namespace burrow::recording
