// The mission's drift options: the seed the localization draws from and the factor on its
// coefficients.

#include <gtest/gtest.h>

#include <cmath>

#include "burrow/mission/mission.h"
#include "burrow/mission/simulation.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/sim/localization.h"

namespace burrow::mission {
namespace {

sensor::Pose pose_at(double x, double y, double yaw) {
  sensor::Pose p = sensor::Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, 0.1 * std::sin(x));
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

TEST(DriftOptions, ScaleMultipliesEveryDriftCoefficientAndNothingElse) {
  for (const char* robot : {"wheeled", "hexapod"}) {
    MissionConfig c;
    c.robot = robot;
    const robot::RobotProfile plain = mission_profile(c);
    c.drift_scale = 2.5;
    const robot::RobotProfile scaled = mission_profile(c);
    const robot::LocalizationDrift& a = plain.drift;
    const robot::LocalizationDrift& b = scaled.drift;
    EXPECT_GT(a.position_per_m, 0.0) << robot;
    EXPECT_DOUBLE_EQ(b.position_per_m, 2.5 * a.position_per_m) << robot;
    EXPECT_DOUBLE_EQ(b.yaw_per_rad, 2.5 * a.yaw_per_rad) << robot;
    EXPECT_DOUBLE_EQ(b.yaw_per_m, 2.5 * a.yaw_per_m) << robot;
    EXPECT_DOUBLE_EQ(b.height_per_m, 2.5 * a.height_per_m) << robot;
    EXPECT_DOUBLE_EQ(b.yaw_scale_sd, 2.5 * a.yaw_scale_sd) << robot;
    // The registration's geometry and what the mapping assumes are not the tracker's error.
    EXPECT_EQ(b.revisit_radius_m, a.revisit_radius_m) << robot;
    EXPECT_EQ(b.anchor_spacing_m, a.anchor_spacing_m) << robot;
    EXPECT_EQ(b.realign_m, a.realign_m) << robot;
    EXPECT_EQ(scaled.mapping_heading_sigma_rad, plain.mapping_heading_sigma_rad) << robot;
  }
}

TEST(DriftOptions, TheDriftSeedDefaultsToTheMissionsSeed) {
  MissionConfig c;
  c.seed = 7;
  const std::uint64_t own = localization_seed(c);
  c.drift_seed = 7;
  EXPECT_EQ(localization_seed(c), own);
  c.drift_seed = 8;
  EXPECT_NE(localization_seed(c), own);
  // The world's seed no longer moves the drift: seed 9 with drift seed 8 drifts as seed 8 does.
  c.seed = 9;
  MissionConfig eight;
  eight.seed = 8;
  EXPECT_EQ(localization_seed(c), localization_seed(eight));
}

// Every error of the drift model is a coefficient times the same draws (the registration mixes
// errors linearly), so on the same track the errors of a scaled drift are the scaled errors.
TEST(DriftOptions, OnTheSameTrackTheErrorScalesWithTheDrift) {
  MissionConfig c;
  c.robot = "wheeled";
  sim::DriftingLocalization once(mission_profile(c).drift, localization_seed(c));
  c.drift_scale = 3.0;
  sim::DriftingLocalization thrice(mission_profile(c).drift, localization_seed(c));
  // Out along a winding line and back over it: new ground, then registration against it.
  int registered = 0;
  double largest = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    const double s = k <= 2000 ? 0.05 * k : 0.05 * (4000 - k);
    const sensor::Pose p = pose_at(s, 2.0 * std::sin(0.1 * s), 0.2 * std::cos(0.1 * s));
    once.update(p);
    thrice.update(p);
    if (once.registered()) ++registered;
    ASSERT_EQ(thrice.registered(), once.registered()) << k;
    for (int i = 0; i < 3; ++i) {
      ASSERT_NEAR(thrice.position_error()[i], 3.0 * once.position_error()[i], 1e-9) << k;
    }
    ASSERT_NEAR(thrice.yaw_error(), 3.0 * once.yaw_error(), 1e-9) << k;
    largest = std::max(largest, once.position_error().head<2>().norm());
  }
  EXPECT_GT(registered, 1000);  // the way back was registered
  EXPECT_GT(largest, 0.01);     // and it did drift
}

TEST(DriftOptions, ANegativeOrNonFiniteScaleIsRefused) {
  MissionConfig c;
  for (const double bad : {-0.1, std::nan(""), HUGE_VAL}) {
    c.drift_scale = bad;
    EXPECT_THROW(validate(c), std::invalid_argument) << bad;
  }
  c.drift_scale = 0.0;
  EXPECT_NO_THROW(validate(c));
}

}  // namespace
}  // namespace burrow::mission
