#include "burrow/sensor/point_cloud.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace burrow::sensor {
namespace {

Pose rotated_pose() {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).matrix();
  pose.translation() = Eigen::Vector3d(3.0, -4.0, 0.5);
  return pose;
}

TEST(PoseError, AcceptsRigidTransforms) {
  EXPECT_EQ(pose_error(Pose::Identity()), std::nullopt);
  EXPECT_EQ(pose_error(rotated_pose()), std::nullopt);
  EXPECT_TRUE(is_valid_pose(rotated_pose()));
}

TEST(PoseError, AcceptsRotationFromFloatQuaternion) {
  // A rotation that went through float keeps about 1e-7 of orthonormality error.
  const Eigen::Quaternionf qf(
      Eigen::AngleAxisf(1.1f, Eigen::Vector3f(0.3f, 0.4f, 0.5f).normalized()));
  Pose pose = Pose::Identity();
  pose.linear() = qf.toRotationMatrix().cast<double>();
  EXPECT_EQ(pose_error(pose), std::nullopt);
}

TEST(PoseError, RejectsNonFiniteEntries) {
  Pose pose = rotated_pose();
  pose.translation().y() = std::numeric_limits<double>::quiet_NaN();
  auto reason = pose_error(pose);
  ASSERT_TRUE(reason.has_value());
  EXPECT_NE(reason->find("(1, 3)"), std::string::npos) << *reason;
  EXPECT_NE(reason->find("not finite"), std::string::npos) << *reason;

  pose = rotated_pose();
  pose.linear()(2, 0) = std::numeric_limits<double>::infinity();
  reason = pose_error(pose);
  ASSERT_TRUE(reason.has_value());
  EXPECT_NE(reason->find("(2, 0)"), std::string::npos) << *reason;
  EXPECT_FALSE(is_valid_pose(pose));
}

TEST(PoseError, RejectsScaledAndShearedRotations) {
  Pose pose = rotated_pose();
  pose.linear() *= 1.01;  // R^T R = 1.0201 I
  auto reason = pose_error(pose);
  ASSERT_TRUE(reason.has_value());
  EXPECT_NE(reason->find("not orthonormal"), std::string::npos) << *reason;

  pose = rotated_pose();
  pose.linear()(0, 1) += 1e-3;
  EXPECT_TRUE(pose_error(pose).has_value());

  // Within tolerance: accepted; the same error with a tighter tolerance: rejected.
  pose = rotated_pose();
  pose.linear()(0, 1) += 1e-7;
  EXPECT_EQ(pose_error(pose), std::nullopt);
  EXPECT_TRUE(pose_error(pose, 1e-9).has_value());
}

TEST(PoseError, RejectsReflection) {
  Pose pose = rotated_pose();
  pose.linear().col(2) *= -1.0;  // still orthonormal, determinant -1
  const auto reason = pose_error(pose);
  ASSERT_TRUE(reason.has_value());
  EXPECT_NE(reason->find("reflection"), std::string::npos) << *reason;
}

TEST(PoseError, RejectsBrokenBottomRow) {
  Pose pose = rotated_pose();
  pose.matrix()(3, 0) = 0.5;
  const auto reason = pose_error(pose);
  ASSERT_TRUE(reason.has_value());
  EXPECT_NE(reason->find("bottom row"), std::string::npos) << *reason;
}

TEST(PointCloud, HoldsPointsAndTimestamp) {
  PointCloud cloud;
  EXPECT_TRUE(cloud.empty());
  cloud.points = {{1.0f, 2.0f, 3.0f}, {4.0f, 5.0f, 6.0f}};
  cloud.timestamp_s = 12.5;
  EXPECT_EQ(cloud.size(), 2u);
  EXPECT_FALSE(cloud.empty());
  EXPECT_EQ(cloud.points[1].y(), 5.0f);
}

}  // namespace
}  // namespace burrow::sensor
