#include "burrow/sensor/pose_guard.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace burrow::sensor {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfinity = std::numeric_limits<double>::infinity();

Pose at(double x, double y, double z = 0.3) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

TEST(PoseGuard, AcceptsSteadyMotionWithinTheSpeedLimit) {
  PoseGuardConfig c;
  c.max_speed_mps = 2.0;
  c.jump_slack_m = 0.5;
  PoseGuard g(c);
  // 1.5 m/s for 10 s at 10 Hz: 0.15 m a step, allowed 2 * 0.1 + 0.5 = 0.7 m.
  for (int k = 0; k < 100; ++k) EXPECT_TRUE(g.check(at(0.15 * k, 0.0), 0.1 * k).accepted()) << k;
  EXPECT_EQ(g.stats().accepted, 100);
  EXPECT_EQ(g.stats().rejected(), 0);
}

TEST(PoseGuard, RejectsNonFiniteAndNonRigidPosesWithAReason) {
  PoseGuard g;
  Pose nan = at(1.0, 2.0);
  nan.translation().y() = kNan;
  PoseCheck r = g.check(nan, 0.0);
  EXPECT_EQ(r.verdict, PoseVerdict::kInvalidPose);
  EXPECT_FALSE(r.reason.empty());

  Pose scaled = at(0.0, 0.0);
  scaled.linear() *= 1.01;  // not orthonormal
  EXPECT_EQ(g.check(scaled, 0.0).verdict, PoseVerdict::kInvalidPose);

  Pose sheared = at(0.0, 0.0);
  sheared.linear()(0, 1) = 0.05;
  EXPECT_EQ(g.check(sheared, 0.0).verdict, PoseVerdict::kInvalidPose);

  Pose reflected = at(0.0, 0.0);
  reflected.linear()(2, 2) = -1.0;  // orthonormal but a mirror
  EXPECT_EQ(g.check(reflected, 0.0).verdict, PoseVerdict::kInvalidPose);

  Pose inf_rot = at(0.0, 0.0);
  inf_rot.linear()(1, 1) = kInfinity;
  EXPECT_EQ(g.check(inf_rot, 0.0).verdict, PoseVerdict::kInvalidPose);

  EXPECT_EQ(g.check(at(0.0, 0.0), kNan).verdict, PoseVerdict::kInvalidTime);
  EXPECT_EQ(g.check(at(0.0, 0.0), kInfinity).verdict, PoseVerdict::kInvalidTime);
  EXPECT_EQ(g.stats().invalid_pose, 5);
  EXPECT_EQ(g.stats().invalid_time, 2);
  EXPECT_EQ(g.stats().accepted, 0);
}

TEST(PoseGuard, AJumpIsRejectedAndTheLastGoodPoseStaysTheReference) {
  PoseGuardConfig c;
  c.max_speed_mps = 2.0;
  c.jump_slack_m = 1.0;
  PoseGuard g(c);
  ASSERT_TRUE(g.check(at(0.0, 0.0), 0.0).accepted());
  // 30 m in 0.1 s: allowed 2 * 0.1 + 1 = 1.2 m.
  const PoseCheck jump = g.check(at(30.0, 0.0), 0.1);
  EXPECT_EQ(jump.verdict, PoseVerdict::kJump);
  EXPECT_NE(jump.reason.find("30"), std::string::npos) << jump.reason;
  // Back where it was: accepted against the last good pose, not the outlier.
  EXPECT_TRUE(g.check(at(0.1, 0.0), 0.2).accepted());
  // Exactly at the limit (2 * 1 + 1 = 3 m in 1 s) passes, just beyond fails.
  EXPECT_TRUE(g.check(at(3.1, 0.0), 1.2).accepted());
  EXPECT_EQ(g.check(at(6.2, 0.0), 2.2).verdict, PoseVerdict::kJump);
  EXPECT_EQ(g.stats().jump, 2);
}

TEST(PoseGuard, TimeGoingBackIsRejectedEqualTimeIsNot) {
  PoseGuard g;
  ASSERT_TRUE(g.check(at(0.0, 0.0), 10.0).accepted());
  const PoseCheck back = g.check(at(0.0, 0.0), 9.5);
  EXPECT_EQ(back.verdict, PoseVerdict::kTimeWentBack);
  EXPECT_NE(back.reason.find("0.5 s before"), std::string::npos) << back.reason;
  EXPECT_TRUE(g.check(at(0.5, 0.0), 10.0).accepted());  // a second sensor at the same instant
  EXPECT_EQ(g.stats().time_went_back, 1);
}

TEST(PoseGuard, PosesFarFromTheOriginAreRejected) {
  PoseGuardConfig c;
  c.max_distance_m = 5000.0;
  PoseGuard g(c);
  EXPECT_TRUE(g.check(at(3000.0, 4000.0, 0.0), 0.0).accepted());  // exactly 5 km
  g.reset();
  EXPECT_EQ(g.check(at(3000.0, 4000.0, 1.0), 0.0).verdict, PoseVerdict::kTooFar);
  EXPECT_EQ(g.check(at(1e300, 0.0), 0.0).verdict, PoseVerdict::kTooFar);
}

TEST(PoseGuard, ResetAndSetReference) {
  PoseGuard g;
  ASSERT_TRUE(g.check(at(0.0, 0.0), 0.0).accepted());
  EXPECT_EQ(g.check(at(100.0, 0.0), 1.0).verdict, PoseVerdict::kJump);
  g.reset();  // relocalised on purpose
  EXPECT_TRUE(g.check(at(100.0, 0.0), 1.0).accepted());
  g.set_reference(at(-50.0, 0.0), 5.0);
  EXPECT_EQ(g.check(at(100.0, 0.0), 5.1).verdict, PoseVerdict::kJump);
  EXPECT_EQ(g.check(at(-50.0, 0.0), 4.0).verdict, PoseVerdict::kTimeWentBack);
}

TEST(PoseGuard, RejectsBadConfig) {
  PoseGuardConfig c;
  c.max_speed_mps = -1.0;
  EXPECT_THROW(PoseGuard{c}, std::invalid_argument);
  c = {};
  c.jump_slack_m = kNan;
  EXPECT_THROW(PoseGuard{c}, std::invalid_argument);
  c = {};
  c.max_distance_m = 0.0;
  EXPECT_THROW(PoseGuard{c}, std::invalid_argument);
  c = {};
  c.rotation_tolerance = kInfinity;
  EXPECT_THROW(PoseGuard{c}, std::invalid_argument);
  c = {};
  c.max_speed_mps = kInfinity;  // switches the jump test off
  EXPECT_NO_THROW(PoseGuard{c});
}

}  // namespace
}  // namespace burrow::sensor
