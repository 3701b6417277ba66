#include "burrow/sim/robot_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>

namespace burrow::sim {
namespace {

using robot::hexapod_profile;
using robot::RobotProfile;

constexpr double kResolution = 0.075;
using std::numbers::pi;

// A terrain given by two functions of the cell: its floor height (nothing = rock) and whether
// the robot's centre may stand there.
class FunctionTerrain : public TerrainOracle {
 public:
  FunctionTerrain(std::function<std::optional<float>(map::CellIndex)> height,
                  std::function<bool(map::CellIndex)> traversable)
      : height_(std::move(height)), traversable_(std::move(traversable)) {}
  map::MapGeometry geometry() const override { return map::MapGeometry(kResolution); }
  std::optional<float> floor_height(map::CellIndex c) const override { return height_(c); }
  bool is_traversable(map::CellIndex c) const override { return traversable_(c); }

 private:
  std::function<std::optional<float>(map::CellIndex)> height_;
  std::function<bool(map::CellIndex)> traversable_;
};

FunctionTerrain flat_floor() {
  return FunctionTerrain([](map::CellIndex) { return std::optional<float>(0.0f); },
                         [](map::CellIndex) { return true; });
}

// A profile with round numbers for closed forms.
RobotProfile test_profile() {
  RobotProfile p = hexapod_profile();
  p.max_speed_mps = 0.5;
  p.max_angular_radps = 1.0;
  p.max_accel_mps2 = 0.25;
  p.max_angular_accel_radps2 = 2.0;
  return p;
}

TEST(RobotMotion, StartsAtRestOnTheFloor) {
  const FunctionTerrain terrain([](map::CellIndex) { return std::optional<float>(1.25f); },
                                [](map::CellIndex) { return true; });
  const RobotMotion m(test_profile(), terrain, 1.0, 2.0, 0.5);
  EXPECT_DOUBLE_EQ(m.state().x, 1.0);
  EXPECT_DOUBLE_EQ(m.state().y, 2.0);
  EXPECT_DOUBLE_EQ(m.state().z, 1.25);
  EXPECT_DOUBLE_EQ(m.state().yaw, 0.5);
  EXPECT_EQ(m.state().v, 0.0);
  EXPECT_EQ(m.state().w, 0.0);
  EXPECT_EQ(m.state().pitch, 0.0);
  EXPECT_EQ(m.state().roll, 0.0);
}

TEST(RobotMotion, RejectsAStartWithoutFloorAndBadLimits) {
  const FunctionTerrain rock([](map::CellIndex) { return std::optional<float>(); },
                             [](map::CellIndex) { return false; });
  EXPECT_THROW(RobotMotion(test_profile(), rock, 0.0, 0.0, 0.0), std::invalid_argument);
  const FunctionTerrain floor = flat_floor();
  RobotProfile p = test_profile();
  p.max_accel_mps2 = 0.0;
  EXPECT_THROW(RobotMotion(p, floor, 0.0, 0.0, 0.0), std::invalid_argument);
  p = test_profile();
  p.max_speed_mps = NAN;
  EXPECT_THROW(RobotMotion(p, floor, 0.0, 0.0, 0.0), std::invalid_argument);
}

TEST(RobotMotion, AccelerationAndSpeedLimitsHold) {
  const FunctionTerrain terrain = flat_floor();
  const RobotProfile p = test_profile();
  RobotMotion m(p, terrain, 0.0, 0.0, 0.0);
  double prev_v = 0.0, prev_w = 0.0;
  const double dt = 0.1;
  for (int k = 0; k < 60; ++k) {
    // Commands far beyond the limits, reversing half way.
    const double sign = k < 30 ? 1.0 : -1.0;
    m.step(sign * 10.0, -sign * 10.0, dt);
    const double v = m.state().v;
    const double w = m.state().w;
    EXPECT_LE(std::abs(v), p.max_speed_mps + 1e-12);
    EXPECT_LE(std::abs(w), p.max_angular_radps + 1e-12);
    EXPECT_LE(std::abs(v - prev_v), p.max_accel_mps2 * dt + 1e-12);
    EXPECT_LE(std::abs(w - prev_w), p.max_angular_accel_radps2 * dt + 1e-12);
    prev_v = v;
    prev_w = w;
  }
  // 3 s of reversing at 0.25 m/s^2 from +0.5 m/s: at -0.25 m/s.
  EXPECT_NEAR(m.state().v, -0.25, 1e-9);
  EXPECT_NEAR(m.state().w, 1.0, 1e-9);
}

TEST(RobotMotion, StraightLineMatchesTheTrapezoid) {
  const FunctionTerrain terrain = flat_floor();
  const RobotProfile p = test_profile();
  const double yaw = 0.7;
  for (const double dt : {0.013, 0.1, 1.0, 7.0}) {
    SCOPED_TRACE(dt);
    RobotMotion m(p, terrain, 0.3, -0.2, yaw);
    const int steps = static_cast<int>(std::lround(7.0 / dt));
    for (int k = 0; k < steps; ++k) m.step(p.max_speed_mps, 0.0, dt);
    const double t = steps * dt;
    // Accelerate for v/a = 2 s (covering v^2 / 2a = 0.5 m), then cruise.
    const double ramp_s = p.max_speed_mps / p.max_accel_mps2;
    const double expected = p.max_speed_mps * t - 0.5 * p.max_speed_mps * ramp_s;
    EXPECT_NEAR(m.state().x, 0.3 + expected * std::cos(yaw), 1e-9);
    EXPECT_NEAR(m.state().y, -0.2 + expected * std::sin(yaw), 1e-9);
    EXPECT_NEAR(m.state().yaw, yaw, 1e-12);
    EXPECT_NEAR(m.distance_travelled(), expected, 1e-9);
    EXPECT_NEAR(m.state().v, p.max_speed_mps, 1e-12);
  }
}

TEST(RobotMotion, ConstantVelocitiesDriveACircle) {
  const FunctionTerrain terrain = flat_floor();
  RobotProfile p = test_profile();
  // Instant accelerations: the velocities are the commands from the first sub-step on.
  p.max_accel_mps2 = 1e9;
  p.max_angular_accel_radps2 = 1e9;
  const double v = 0.4, w = 0.5, radius = v / w;
  for (const double dt : {0.01, 0.3, 2.0}) {
    SCOPED_TRACE(dt);
    RobotMotion m(p, terrain, 0.0, 0.0, 0.0);
    double t = 0.0;
    for (int k = 0; k < static_cast<int>(std::lround(10.0 / dt)); ++k) {
      m.step(v, w, dt);
      t += dt;
      const double a = w * t;
      ASSERT_NEAR(m.state().x, radius * std::sin(a), 1e-6);
      ASSERT_NEAR(m.state().y, radius * (1.0 - std::cos(a)), 1e-6);
      ASSERT_NEAR(std::remainder(m.state().yaw - a, 2.0 * pi), 0.0, 1e-6);
    }
    EXPECT_NEAR(m.distance_travelled(), v * t, 1e-5);
  }
}

TEST(RobotMotion, TurnsOnTheSpot) {
  const FunctionTerrain terrain = flat_floor();
  const RobotProfile p = test_profile();
  RobotMotion m(p, terrain, 0.0, 0.0, 0.0);
  // The yaw rate ramps to 1 rad/s in 0.5 s (0.25 rad), then 1 rad/s: after 2 s, 1.75 rad.
  for (int k = 0; k < 20; ++k) m.step(0.0, 5.0, 0.1);
  EXPECT_NEAR(m.state().yaw, 1.75, 1e-9);
  EXPECT_EQ(m.state().x, 0.0);
  EXPECT_EQ(m.state().y, 0.0);
  // Continues through +-pi: the heading stays wrapped.
  for (int k = 0; k < 20; ++k) m.step(0.0, 5.0, 0.1);
  EXPECT_NEAR(m.state().yaw, std::remainder(3.75, 2.0 * pi), 1e-9);
  EXPECT_GT(m.state().yaw, -pi);
  EXPECT_LE(m.state().yaw, pi);
}

// Against an independent fine integration of the unicycle with linear velocity ramps.
TEST(RobotMotion, AcceleratingTurnMatchesFineIntegration) {
  const FunctionTerrain terrain = flat_floor();
  const RobotProfile p = test_profile();
  RobotMotion m(p, terrain, 0.0, 0.0, 0.0);
  for (int k = 0; k < 30; ++k) m.step(0.3, 0.8, 0.1);
  double x = 0.0, y = 0.0, yaw = 0.0;
  const double h = 1e-5;
  for (int k = 0; k < 300000; ++k) {
    const double t = (k + 0.5) * h;
    const double v = std::min(0.3, p.max_accel_mps2 * t);
    const double w = std::min(0.8, p.max_angular_accel_radps2 * t);
    x += v * std::cos(yaw + 0.5 * w * h) * h;
    y += v * std::sin(yaw + 0.5 * w * h) * h;
    yaw += w * h;
  }
  EXPECT_NEAR(m.state().x, x, 1e-4);
  EXPECT_NEAR(m.state().y, y, 1e-4);
  EXPECT_NEAR(m.state().yaw, yaw, 1e-9);
}

TEST(RobotMotion, StopsAtAWallAtAnySpeedAndStep) {
  // A wall one cell thick at i = 20 (x in [1.5, 1.575)): rock there, floor on both sides.
  const FunctionTerrain terrain(
      [](map::CellIndex c) { return c.i == 20 ? std::optional<float>() : 0.0f; },
      [](map::CellIndex c) { return c.i != 20; });
  RobotProfile p = test_profile();
  p.max_speed_mps = 50.0;
  p.max_accel_mps2 = 1e6;
  for (const double dt : {0.01, 0.2, 3.0, 100.0}) {
    SCOPED_TRACE(dt);
    RobotMotion m(p, terrain, 0.5, 0.3, 0.0);
    StepResult last;
    for (int k = 0; k < 5; ++k) last = m.step(50.0, 0.0, dt);
    EXPECT_TRUE(last.blocked);
    EXPECT_EQ(m.state().v, 0.0);
    EXPECT_LT(m.state().x, 1.5);
    EXPECT_GT(m.state().x, 1.5 - 1e-4);  // right against it
    EXPECT_GT(m.blocked_time_s(), 0.0);
  }
}

TEST(RobotMotion, SlidesAlongAWallItGrazesAndStopsAtOneItHits) {
  // Rock for j >= 10 (y >= 0.75), floor below. Driving at the wall 0.3 rad off its line the body
  // slides along it (x goes on, y stays below it, nothing is blocked); 1.0 rad off (x part
  // cos 1.0 = 0.54 of the move) it stops against it.
  const FunctionTerrain terrain(
      [](map::CellIndex c) { return c.j >= 10 ? std::optional<float>() : 0.0f; },
      [](map::CellIndex c) { return c.j < 10; });
  const RobotProfile p = test_profile();
  for (const double heading : {0.3, 1.0}) {
    SCOPED_TRACE(heading);
    RobotMotion m(p, terrain, 0.3, 0.6, heading);
    bool blocked = false;
    for (int k = 0; k < 100; ++k) blocked = m.step(0.5, 0.0, 0.1).blocked || blocked;
    EXPECT_LT(m.state().y, 0.75);
    EXPECT_GT(m.state().y, 0.75 - 0.5 * kResolution);
    if (heading < 0.5) {
      EXPECT_FALSE(blocked);
      // 10 s at up to 0.5 m/s, x the cos(0.3) part before the wall and all of it along the wall.
      EXPECT_GT(m.state().x, 0.3 + 0.5 * 9.0 * std::cos(0.3));
      EXPECT_GT(m.distance_travelled(), 4.0);
    } else {
      EXPECT_TRUE(blocked);
      EXPECT_LT(m.state().x, 0.3 + 0.15 / std::tan(1.0) + kResolution);
      EXPECT_EQ(m.state().v, 0.0);
    }
  }
}

TEST(RobotMotion, DrivesOutOfAOneCellPocketAtAShallowAngle) {
  // The cell (10, 10) has untraversable cells left of it and above it (and above-left); the robot
  // stands in its upper-right corner heading 0.3 rad, into the cell above: it slides right, out.
  const FunctionTerrain terrain(
      [](map::CellIndex) { return std::optional<float>(0.0f); },
      [](map::CellIndex c) { return !(c.i <= 10 && c.j >= 11) && !(c.i <= 9 && c.j >= 10); });
  const RobotProfile p = test_profile();
  RobotMotion m(p, terrain, 10.95 * kResolution, 10.99 * kResolution, 0.3);
  bool blocked = false;
  for (int k = 0; k < 20; ++k) blocked = m.step(0.2, 0.0, 0.1).blocked || blocked;
  EXPECT_FALSE(blocked);
  EXPECT_GT(m.state().x, 12.0 * kResolution);
}

TEST(RobotMotion, NeverSlipsThroughADiagonalWall) {
  // Cells with i == j are walls: a staircase of cells that touch only at their corners.
  const FunctionTerrain terrain(
      [](map::CellIndex c) { return c.i == c.j ? std::optional<float>() : 0.0f; },
      [](map::CellIndex c) { return c.i != c.j; });
  RobotProfile p = test_profile();
  p.max_speed_mps = 20.0;
  p.max_accel_mps2 = 1e6;
  p.max_angular_radps = 3.0;
  p.max_angular_accel_radps2 = 1e6;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(0.0, 3.0), angle(-pi, pi), speed(0.0, 20.0),
      turn(-3.0, 3.0), step(0.001, 2.0);
  int blocked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    double x = pos(rng), y = pos(rng);
    const map::CellIndex c = map::MapGeometry(kResolution).index_of(x, y);
    if (c.i == c.j) continue;
    const bool above = c.j > c.i;
    RobotMotion m(p, terrain, x, y, angle(rng));
    for (int k = 0; k < 20; ++k) {
      blocked += m.step(speed(rng), turn(rng), step(rng)).blocked ? 1 : 0;
      const map::CellIndex now = map::MapGeometry(kResolution).index_of(m.state().x, m.state().y);
      ASSERT_NE(now.i, now.j) << "inside the wall at trial " << trial;
      ASSERT_EQ(now.j > now.i, above) << "crossed the wall at trial " << trial;
    }
  }
  EXPECT_GT(blocked, 100);  // the wall was really run into
}

TEST(RobotMotion, DiagonalThroughACornerIsBlockedOnlyWhenBothSidesAre) {
  // Heading exactly through the corner shared by cells (10, 10), (11, 10), (10, 11), (11, 11):
  // from (10, 10) to (11, 11) with one of the two side cells a wall it passes; with both, not.
  for (const bool both : {false, true}) {
    SCOPED_TRACE(both);
    const FunctionTerrain terrain(
        [both](map::CellIndex c) {
          const bool wall = (c.i == 11 && c.j == 10) || (both && c.i == 10 && c.j == 11);
          return wall ? std::optional<float>() : 0.0f;
        },
        [](map::CellIndex) { return true; });
    RobotProfile p = test_profile();
    p.max_accel_mps2 = 1e6;
    RobotMotion m(p, terrain, 10.5 * kResolution, 10.5 * kResolution, pi / 4);
    for (int k = 0; k < 30; ++k) m.step(0.1, 0.0, 0.1);
    const map::CellIndex now = map::MapGeometry(kResolution).index_of(m.state().x, m.state().y);
    if (both) {
      EXPECT_EQ(now, (map::CellIndex{10, 10}));
    } else {
      EXPECT_GT(now.i, 11);
      EXPECT_GT(now.j, 11);
    }
  }
}

TEST(RobotMotion, ClimbsStepsUpToMaxStepOnly) {
  const RobotProfile p = test_profile();  // max_step 0.12
  for (const float rise : {0.05f, 0.11f, 0.13f, 0.5f, -0.5f}) {
    SCOPED_TRACE(rise);
    const FunctionTerrain terrain(
        [rise](map::CellIndex c) { return std::optional<float>(c.i >= 20 ? rise : 0.0f); },
        [](map::CellIndex) { return true; });
    RobotMotion m(p, terrain, 0.5, 0.3, 0.0);
    for (int k = 0; k < 100; ++k) m.step(0.5, 0.0, 0.1);
    if (std::abs(rise) <= p.max_step_m) {
      EXPECT_GT(m.state().x, 2.0);
      EXPECT_FLOAT_EQ(static_cast<float>(m.state().z), rise);
    } else {
      EXPECT_LT(m.state().x, 1.5);
      EXPECT_EQ(m.state().z, 0.0);
    }
  }
}

TEST(RobotMotion, RefusesUntraversableCellsButMayLeaveThem) {
  // Floor everywhere; i >= 20 is untraversable (grown obstacle margin), and so is the start.
  const FunctionTerrain terrain([](map::CellIndex) { return std::optional<float>(0.0f); },
                                [](map::CellIndex c) { return c.i < 20 && c.i != 5; });
  const RobotProfile p = test_profile();
  RobotMotion m(p, terrain, 5.5 * kResolution, 0.3, 0.0);  // on the untraversable cell i = 5
  for (int k = 0; k < 100; ++k) m.step(0.5, 0.0, 0.1);
  EXPECT_LT(m.state().x, 1.5);
  EXPECT_GT(m.state().x, 1.4);
  // Back across i = 5, which is now refused from the traversable side.
  for (int k = 0; k < 40; ++k) m.step(0.0, 1.0, 0.1);
  for (int k = 0; k < 200; ++k) m.step(0.5, 0.0, 0.1);
  EXPECT_GE(m.state().x, 6.0 * kResolution);
}

TEST(RobotMotion, FollowsTheTerrain) {
  // A plane rising 0.05 m per metre along x: cell heights at the cell centres.
  const double slope = 0.05;
  const FunctionTerrain terrain(
      [slope](map::CellIndex c) {
        return std::optional<float>(static_cast<float>(slope * (c.i + 0.5) * kResolution));
      },
      [](map::CellIndex) { return true; });
  const RobotProfile p = test_profile();
  {
    RobotMotion m(p, terrain, 0.0, 0.0, 0.0);
    for (int k = 0; k < 50; ++k) {
      m.step(0.5, 0.0, 0.1);
      // Bilinear between cell centres is exact on a plane.
      ASSERT_NEAR(m.state().z, slope * m.state().x, 1e-6);
      ASSERT_NEAR(m.state().pitch, -std::atan(slope), 1e-6);  // nose up
      ASSERT_NEAR(m.state().roll, 0.0, 1e-6);
    }
    EXPECT_GT(m.state().x, 1.5);
  }
  {
    // Driving along +y, the slope rises to the right: left side down, negative roll.
    RobotMotion m(p, terrain, 1.0, 0.0, pi / 2);
    for (int k = 0; k < 20; ++k) m.step(0.5, 0.0, 0.1);
    EXPECT_NEAR(m.state().z, slope * 1.0, 1e-6);
    EXPECT_NEAR(m.state().pitch, 0.0, 1e-6);
    EXPECT_NEAR(m.state().roll, -std::atan(slope), 1e-6);
    // The body frame's up axis is the plane's normal.
    const Eigen::Vector3d up = m.body_pose().linear() * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(up.dot(Eigen::Vector3d(-slope, 0.0, 1.0).normalized()), 1.0, 1e-9);
  }
}

TEST(RobotMotion, CountsBlockedAndStalledTime) {
  const FunctionTerrain terrain(
      [](map::CellIndex c) { return c.i == 20 ? std::optional<float>() : 0.0f; },
      [](map::CellIndex) { return true; });
  const RobotProfile p = test_profile();
  RobotMotion m(p, terrain, 1.2, 0.3, 0.0);
  for (int k = 0; k < 100; ++k) m.step(0.5, 0.0, 0.1);  // 10 s into the wall
  EXPECT_GT(m.blocked_time_s(), 8.0);
  EXPECT_LE(m.blocked_time_s(), 10.0);
  EXPECT_GT(m.stalled_time_s(), 8.0);
  EXPECT_NEAR(m.total_blocked_time_s(), m.blocked_time_s(), 1e-12);
  // Turn around (not commanded forward: the stall clock stops, blocked clears) and drive off.
  const double stalled = m.stalled_time_s();
  for (int k = 0; k < 40; ++k) m.step(0.0, 1.0, 0.1);
  EXPECT_EQ(m.blocked_time_s(), 0.0);
  EXPECT_EQ(m.stalled_time_s(), stalled);
  for (int k = 0; k < 20; ++k) m.step(0.5, 0.0, 0.1);
  EXPECT_EQ(m.blocked_time_s(), 0.0);
  EXPECT_LT(m.stalled_time_s(), 1.0);
  EXPECT_GT(m.total_blocked_time_s(), 8.0);
}

TEST(RobotMotion, SensorPoseFromTheMount) {
  RobotProfile p = test_profile();
  p.sensor_forward_m = 0.2;
  p.sensor_height_m = 0.3;
  p.sensor_pitch_deg = 30.0;
  RobotState s;
  s.x = 1.0;
  s.y = 2.0;
  s.z = 0.5;
  s.yaw = pi / 2;
  const sensor::Pose pose = sensor_pose(s, p);
  EXPECT_TRUE(sensor::is_valid_pose(pose));
  EXPECT_TRUE(pose.translation().isApprox(Eigen::Vector3d(1.0, 2.2, 0.8), 1e-12));
  // Optical axis: heading +y, 30 degrees down.
  const Eigen::Vector3d axis = pose.linear() * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(axis.isApprox(Eigen::Vector3d(0.0, std::cos(pi / 6), -std::sin(pi / 6)), 1e-12));
  // The sensor's left is the body's left (-x when heading +y).
  const Eigen::Vector3d left = pose.linear() * Eigen::Vector3d::UnitY();
  EXPECT_TRUE(left.isApprox(Eigen::Vector3d(-1.0, 0.0, 0.0), 1e-12));
}

TEST(RobotMotion, IgnoresNonPositiveAndNonFiniteInput) {
  const FunctionTerrain terrain = flat_floor();
  RobotMotion m(test_profile(), terrain, 0.0, 0.0, 0.0);
  EXPECT_FALSE(m.step(0.5, 0.5, 0.0).blocked);
  EXPECT_FALSE(m.step(0.5, 0.5, -1.0).blocked);
  EXPECT_FALSE(m.step(0.5, 0.5, NAN).blocked);
  EXPECT_EQ(m.state().v, 0.0);
  m.step(NAN, INFINITY, 0.1);  // NaN speed is treated as 0; +inf yaw rate as the maximum
  EXPECT_EQ(m.state().v, 0.0);
  EXPECT_TRUE(std::isfinite(m.state().yaw));
  EXPECT_GT(m.state().w, 0.0);
}

}  // namespace
}  // namespace burrow::sim
