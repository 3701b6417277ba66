#include "burrow/sim/localization.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace burrow::sim {
namespace {

using robot::LocalizationDrift;

using std::numbers::pi;

sensor::Pose pose_at(double x, double y, double z, double yaw, double pitch = 0.0,
                     double roll = 0.0) {
  sensor::Pose p = sensor::Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return p;
}

double yaw_of(const sensor::Pose& p) {
  return std::atan2(p.linear()(1, 0), p.linear()(0, 0));
}

// A winding path with hills: pose k of n.
sensor::Pose wander(int k) {
  const double t = 0.05 * k;
  return pose_at(3.0 * std::sin(0.3 * t) + t, 2.0 * std::cos(0.2 * t), 0.3 * std::sin(t), 0.7 * t,
                 0.1 * std::sin(2.0 * t), 0.05 * std::cos(3.0 * t));
}

LocalizationDrift big_drift() {
  LocalizationDrift d;
  d.position_per_m = 0.05;
  d.yaw_per_rad = 0.02;
  d.yaw_per_m = 0.01;
  d.height_per_m = 0.02;
  return d;
}

TEST(DriftingLocalization, PerfectIsTheTruth) {
  DriftingLocalization loc(big_drift(), 3, /*perfect=*/true);
  for (int k = 0; k < 500; ++k) {
    const sensor::Pose truth = wander(k);
    const sensor::Pose est = loc.update(truth);
    ASSERT_TRUE(est.isApprox(truth, 0.0)) << k;
  }
  EXPECT_EQ(loc.position_error(), Eigen::Vector3d::Zero());
  EXPECT_EQ(loc.yaw_error(), 0.0);
  EXPECT_GT(loc.distance_travelled(), 10.0);
}

TEST(DriftingLocalization, StartsAtTheTruthAndDriftsOnlyWhenMoving) {
  DriftingLocalization loc(big_drift(), 11);
  const sensor::Pose start = pose_at(1.0, 2.0, 0.5, 0.3);
  EXPECT_TRUE(loc.update(start).isApprox(start, 0.0));
  for (int k = 0; k < 50; ++k) EXPECT_TRUE(loc.update(start).isApprox(start, 0.0));
  const sensor::Pose moved = pose_at(2.0, 2.0, 0.5, 0.3);
  const sensor::Pose est = loc.update(moved);
  EXPECT_FALSE(est.isApprox(moved, 1e-9));
  // Standing still again: the error stays what it is.
  for (int k = 0; k < 50; ++k) EXPECT_TRUE(loc.update(moved).isApprox(est, 1e-15));
  EXPECT_DOUBLE_EQ(loc.distance_travelled(), 1.0);
  EXPECT_DOUBLE_EQ(loc.angle_turned(), 0.0);
}

TEST(DriftingLocalization, EstimateIsARigidTransformAndErrorsAreAsReported) {
  DriftingLocalization loc(big_drift(), 5);
  for (int k = 0; k < 2000; ++k) {
    const sensor::Pose truth = wander(k);
    const sensor::Pose est = loc.update(truth);
    ASSERT_TRUE(sensor::is_valid_pose(est, 1e-9)) << *sensor::pose_error(est, 1e-9);
    ASSERT_TRUE((est.translation() - truth.translation()).isApprox(loc.position_error(), 1e-9));
    ASSERT_NEAR(std::remainder(yaw_of(est) - yaw_of(truth) - loc.yaw_error(), 2 * pi), 0.0, 1e-9);
    // Only the heading is off (a turn about the vertical): the body's tilt is the truth's.
    ASSERT_NEAR(est.linear()(2, 2), truth.linear()(2, 2), 1e-12);
    ASSERT_NEAR(est.linear()(2, 0), truth.linear()(2, 0), 1e-12);
  }
}

TEST(DriftingLocalization, SameSeedSameDriftOtherSeedOtherDrift) {
  DriftingLocalization a(big_drift(), 42), b(big_drift(), 42), c(big_drift(), 43);
  for (int k = 0; k < 300; ++k) {
    const sensor::Pose truth = wander(k);
    const sensor::Pose pa = a.update(truth);
    ASSERT_TRUE(pa.isApprox(b.update(truth), 0.0)) << k;
    c.update(truth);
  }
  EXPECT_NE(a.position_error(), c.position_error());
  EXPECT_NE(a.yaw_error(), c.yaw_error());
}

// Sample variance of the errors over many seeds after driving straight: a random walk's
// variance is the coefficient squared times the distance, whatever the step size.
TEST(DriftingLocalization, PositionDriftGrowsLikeTheSquareRootOfDistance) {
  const LocalizationDrift drift = big_drift();
  constexpr int kSeeds = 2000;
  const std::vector<double> checkpoints = {1.0, 4.0, 16.0};
  std::vector<double> sum_xx(checkpoints.size()), sum_yy(checkpoints.size()),
      sum_zz(checkpoints.size()), sum_yaw(checkpoints.size()), sum_x(checkpoints.size());
  for (int seed = 0; seed < kSeeds; ++seed) {
    DriftingLocalization loc(drift, static_cast<std::uint64_t>(seed) * 7919 + 1);
    loc.update(pose_at(0.0, 0.0, 0.0, 0.0));
    double x = 0.0;
    // Uneven steps (0.1 m and 0.15 m alternately) along x.
    std::size_t next = 0;
    for (int k = 0; next < checkpoints.size() && k < 1000; ++k) {
      x += (k % 2 == 0) ? 0.1 : 0.15;
      loc.update(pose_at(x, 0.0, 0.0, 0.0));
      if (std::abs(x - checkpoints[next]) < 1e-9) {
        const Eigen::Vector3d e = loc.position_error();
        sum_x[next] += e.x();
        sum_xx[next] += e.x() * e.x();
        sum_yy[next] += e.y() * e.y();
        sum_zz[next] += e.z() * e.z();
        sum_yaw[next] += loc.yaw_error() * loc.yaw_error();
        ++next;
      }
    }
    ASSERT_EQ(next, checkpoints.size());
  }
  // The sample variance of N normals has relative standard deviation sqrt(2 / N) = 3.2 %;
  // 4 of those is 13 %.
  const double tol = 4.0 * std::sqrt(2.0 / kSeeds);
  for (std::size_t c = 0; c < checkpoints.size(); ++c) {
    const double d = checkpoints[c];
    SCOPED_TRACE(d);
    const double var_xy = drift.position_per_m * drift.position_per_m * d;
    EXPECT_NEAR(sum_xx[c] / kSeeds / var_xy, 1.0, tol);
    EXPECT_NEAR(sum_yy[c] / kSeeds / var_xy, 1.0, tol);
    EXPECT_NEAR(sum_zz[c] / kSeeds / (drift.height_per_m * drift.height_per_m * d), 1.0, tol);
    EXPECT_NEAR(sum_yaw[c] / kSeeds / (drift.yaw_per_m * drift.yaw_per_m * d), 1.0, tol);
    // Unbiased: the mean error is within 4 standard errors of 0.
    EXPECT_NEAR(sum_x[c] / kSeeds, 0.0, 4.0 * std::sqrt(var_xy / kSeeds));
  }
}

TEST(DriftingLocalization, HeadingDriftGrowsWithTheAngleTurned) {
  const LocalizationDrift drift = big_drift();
  constexpr int kSeeds = 2000;
  double sum_yaw2 = 0.0, sum_pos2 = 0.0;
  const double turned = 4.0 * pi;  // two turns on the spot, through +-pi
  for (int seed = 0; seed < kSeeds; ++seed) {
    DriftingLocalization loc(drift, static_cast<std::uint64_t>(seed) + 100000);
    for (int k = 0; k <= 80; ++k) loc.update(pose_at(1.0, 1.0, 0.0, turned * k / 80.0));
    EXPECT_NEAR(loc.angle_turned(), turned, 1e-9);
    sum_yaw2 += loc.yaw_error() * loc.yaw_error();
    sum_pos2 += loc.position_error().squaredNorm();
  }
  const double tol = 4.0 * std::sqrt(2.0 / kSeeds);
  EXPECT_NEAR(sum_yaw2 / kSeeds / (drift.yaw_per_rad * drift.yaw_per_rad * turned), 1.0, tol);
  EXPECT_EQ(sum_pos2, 0.0);  // turning on the spot moves no position
}

TEST(DriftingLocalization, RejectsNegativeDrift) {
  LocalizationDrift d;
  d.yaw_per_m = -0.1;
  EXPECT_THROW(DriftingLocalization(d, 1), std::invalid_argument);
  d = LocalizationDrift{};
  d.position_per_m = NAN;
  EXPECT_THROW(DriftingLocalization(d, 1), std::invalid_argument);
  EXPECT_NO_THROW(DriftingLocalization(LocalizationDrift{}, 1));
}

}  // namespace
}  // namespace burrow::sim

namespace burrow::sim {
namespace {

TEST(DriftingLocalization, RestoredStateContinuesTheSameDriftBitForBit) {
  DriftingLocalization a(big_drift(), 42);
  for (int k = 0; k < 150; ++k) a.update(wander(k));
  const std::string saved = a.save_state();
  DriftingLocalization b(big_drift(), 7);  // another seed: everything must come from the state
  b.restore_state(saved);
  EXPECT_EQ(b.save_state(), saved);
  for (int k = 150; k < 300; ++k) {
    const sensor::Pose ea = a.update(wander(k));
    const sensor::Pose eb = b.update(wander(k));
    ASSERT_TRUE(ea.matrix() == eb.matrix()) << k;
  }
  EXPECT_EQ(a.distance_travelled(), b.distance_travelled());
  EXPECT_THROW(b.restore_state("drift1 1 nonsense"), std::invalid_argument);
  EXPECT_THROW(b.restore_state(""), std::invalid_argument);
  EXPECT_EQ(b.estimate().matrix(), a.estimate().matrix());  // a failed restore changes nothing
}

}  // namespace
}  // namespace burrow::sim

namespace burrow::sim {
namespace {

LocalizationDrift scale_only(double sd) {
  LocalizationDrift d;
  d.position_per_m = 0.0;
  d.yaw_per_rad = 0.0;
  d.yaw_per_m = 0.0;
  d.height_per_m = 0.0;
  d.yaw_scale_sd = sd;
  return d;
}

// Turns on the spot from `from` to `to` (radians, unwrapped) in steps of at most 0.1 rad.
void turn(DriftingLocalization& loc, double from, double to) {
  const int n = static_cast<int>(std::ceil(std::abs(to - from) / 0.1));
  for (int k = 1; k <= n; ++k) loc.update(pose_at(1.0, 1.0, 0.0, from + (to - from) * k / n));
}

TEST(DriftingLocalization, ScaleErrorFollowsTheNetTurnAndCancelsWhenTurningBack) {
  DriftingLocalization loc(scale_only(0.01), 17);
  const double s = loc.yaw_scale_error();
  ASSERT_NE(s, 0.0);
  loc.update(pose_at(1.0, 1.0, 0.0, 0.0));
  turn(loc, 0.0, 3.0 * pi);  // one and a half turns left
  EXPECT_NEAR(loc.net_turn(), 3.0 * pi, 1e-9);
  EXPECT_NEAR(loc.yaw_error(), s * 3.0 * pi, 1e-12);
  // To and fro: 20 swings of 1 rad each way add |turn| but no net turn, hence no error.
  for (int k = 0; k < 20; ++k) {
    turn(loc, 3.0 * pi, 3.0 * pi + 1.0);
    turn(loc, 3.0 * pi + 1.0, 3.0 * pi);
  }
  EXPECT_NEAR(loc.angle_turned(), 3.0 * pi + 40.0, 1e-9);
  EXPECT_NEAR(loc.yaw_error(), s * 3.0 * pi, 1e-12);
  turn(loc, 3.0 * pi, 0.0);  // all the way back
  EXPECT_NEAR(loc.yaw_error(), 0.0, 1e-12);
}

TEST(DriftingLocalization, ScaleErrorHasTheConfiguredSpreadOverSeeds) {
  constexpr int kSeeds = 4000;
  const double sd = 0.002;
  double sum = 0.0, sum2 = 0.0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const double s = DriftingLocalization(scale_only(sd), seed * 31 + 5).yaw_scale_error();
    sum += s;
    sum2 += s * s;
  }
  EXPECT_NEAR(sum2 / kSeeds / (sd * sd), 1.0, 4.0 * std::sqrt(2.0 / kSeeds));
  EXPECT_NEAR(sum / kSeeds, 0.0, 4.0 * sd / std::sqrt(kSeeds));
  EXPECT_EQ(DriftingLocalization(scale_only(0.0), 3).yaw_scale_error(), 0.0);
}

TEST(DriftingLocalization, ScaleErrorLeavesTheRandomWalksAsTheSeedHasThem) {
  // A drift with a scale error draws the same random-walk increments as one without: driving
  // straight (no turn) gives the same track bit for bit.
  LocalizationDrift with = big_drift();
  with.yaw_scale_sd = 0.01;
  DriftingLocalization a(big_drift(), 99), b(with, 99);
  for (int k = 0; k < 200; ++k) {
    const sensor::Pose truth = pose_at(0.1 * k, 0.0, 0.0, 0.0);
    ASSERT_TRUE(a.update(truth).matrix() == b.update(truth).matrix()) << k;
  }
}

TEST(DriftingLocalization, RestoresTheScaleErrorAndTheNetTurn) {
  LocalizationDrift d = big_drift();
  d.yaw_scale_sd = 0.01;
  DriftingLocalization a(d, 42);
  for (int k = 0; k < 150; ++k) a.update(wander(k));
  DriftingLocalization b(d, 7);
  b.restore_state(a.save_state());
  EXPECT_EQ(b.yaw_scale_error(), a.yaw_scale_error());
  EXPECT_EQ(b.net_turn(), a.net_turn());
  for (int k = 150; k < 300; ++k)
    ASSERT_TRUE(a.update(wander(k)).matrix() == b.update(wander(k)).matrix());
}

}  // namespace
}  // namespace burrow::sim

namespace burrow::sim {
namespace {

LocalizationDrift registering_drift() {
  LocalizationDrift d = big_drift();
  d.revisit_radius_m = 4.0;
  d.anchor_spacing_m = 1.0;
  d.realign_m = 2.0;
  return d;
}

// Drives in a straight line from (x0, y0) to (x1, y1) in steps of 0.1 m; calls f after each.
template <class F>
void drive(DriftingLocalization& loc, double x0, double y0, double x1, double y1, F&& f) {
  const int n = static_cast<int>(std::ceil(std::hypot(x1 - x0, y1 - y0) / 0.1));
  for (int k = 1; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    loc.update(pose_at(x0 + s * (x1 - x0), y0 + s * (y1 - y0), 0.0, 0.0));
    f();
  }
}

TEST(DriftingLocalization, WithoutARevisitRadiusNothingIsRegistered) {
  DriftingLocalization loc(big_drift(), 5);
  loc.update(pose_at(0.0, 0.0, 0.0, 0.0));
  drive(loc, 0.0, 0.0, 30.0, 0.0, [&] { ASSERT_FALSE(loc.registered()); });
  drive(loc, 30.0, 0.0, 0.0, 0.0, [&] { ASSERT_FALSE(loc.registered()); });
  EXPECT_TRUE(loc.anchors().empty());
}

TEST(DriftingLocalization, BackOnItsOwnTrackTheErrorReturnsToTheOneItHadThere) {
  DriftingLocalization loc(registering_drift(), 21);
  loc.update(pose_at(0.0, 0.0, 0.0, 0.0));
  double max_out = 0.0;
  drive(loc, 0.0, 0.0, 60.0, 0.0, [&] {
    ASSERT_FALSE(loc.registered());  // new ground all the way
    max_out = std::max(max_out, loc.position_error().norm());
  });
  const Eigen::Vector3d at_end = loc.position_error();
  ASSERT_GT(at_end.head<2>().norm(), 0.05);  // it has drifted (0.05 m per sqrt(metre))
  // The start, then an anchor at the first step more than a metre from the last one (every
  // 1.1 m with these 0.1 m steps): 1 + 55.
  EXPECT_EQ(loc.anchors().size(), 56u);
  const std::size_t anchors = loc.anchors().size();
  // Back along the same line: registered once the anchors nearby are 8 m of travel old; the
  // error no longer random-walks, it follows the anchors' errors.
  // Registered, each step moves the error part of the way to an anchor's: it stays within the
  // largest error seen so far.
  int registered = 0;
  double max_seen = max_out;
  drive(loc, 60.0, 0.0, 0.0, 0.0, [&] {
    if (loc.registered()) {
      ++registered;
      ASSERT_LE(loc.position_error().norm(), max_seen + 1e-12);
    } else {
      max_seen = std::max(max_seen, loc.position_error().norm());
    }
  });
  EXPECT_GE(registered, 550);                // of the 600 steps back
  EXPECT_EQ(loc.anchors().size(), anchors);  // no new ground, no new anchor
  // Standing at the start (error zero when it left), a few small moves finish the realignment.
  for (int k = 0; k < 200; ++k) {
    loc.update(pose_at(0.1 * (k % 2), 0.0, 0.0, 0.0));
  }
  EXPECT_LT(loc.position_error().norm(), 1e-3);
  EXPECT_LT(std::abs(loc.yaw_error()), 1e-3);
  EXPECT_GT(at_end.norm(), 100.0 * loc.position_error().norm());
  // Away from the track again (new ground to the north): it drifts and lays anchors again.
  drive(loc, 0.0, 0.0, 0.0, 20.0, [] {});
  EXPECT_FALSE(loc.registered());
  EXPECT_GT(loc.anchors().size(), anchors + 10);
  EXPECT_GT(loc.position_error().norm(), 1e-2);
}

TEST(DriftingLocalization, RealignsOverTheConfiguredDistance) {
  // No random walk: every anchor of the way out has error zero. A pure scale error leaves the
  // heading off after a half turn at the end (new ground); coming back over the track, each
  // registered step of d metres removes the share d / realign_m of what is left.
  LocalizationDrift d = scale_only(0.01);
  d.revisit_radius_m = 4.0;
  d.realign_m = 2.0;
  DriftingLocalization loc(d, 8);
  loc.update(pose_at(0.0, 0.0, 0.0, 0.0));
  drive(loc, 0.0, 0.0, 20.0, 0.0, [] {});
  for (int k = 1; k <= 10; ++k) loc.update(pose_at(20.0, 0.0, 0.0, pi * k / 10));
  const double e0 = loc.yaw_error();
  ASSERT_FALSE(loc.registered());
  ASSERT_NEAR(e0, loc.yaw_scale_error() * pi, 1e-12);
  ASSERT_NE(e0, 0.0);
  int steps = 0;
  double expected = e0;
  for (int k = 1; k <= 150; ++k) {
    loc.update(pose_at(20.0 - 0.1 * k, 0.0, 0.0, pi));
    if (loc.registered()) {
      ++steps;
      expected *= 1.0 - 0.1 / 2.0;
    } else {
      ASSERT_EQ(steps, 0) << k;  // once on the old track, it stays registered along it
    }
    ASSERT_NEAR(loc.yaw_error(), expected, 1e-12 * std::abs(e0)) << k;
  }
  // Registered from 4 m back (where the anchors within 4 m are 8 m of travel old).
  EXPECT_GE(steps, 100);
  EXPECT_LT(std::abs(loc.yaw_error()), 0.01 * std::abs(e0));
}

TEST(DriftingLocalization, RestoresTheAnchorsBitForBit) {
  DriftingLocalization a(registering_drift(), 42);
  for (int k = 0; k < 600; ++k) a.update(wander(k));
  for (int k = 600; k >= 0; --k) a.update(wander(k));  // back: registered on the way
  ASSERT_FALSE(a.anchors().empty());
  const std::string saved = a.save_state();
  DriftingLocalization b(registering_drift(), 7);
  b.restore_state(saved);
  EXPECT_EQ(b.save_state(), saved);
  EXPECT_EQ(b.anchors().size(), a.anchors().size());
  EXPECT_EQ(b.registered(), a.registered());
  for (int k = 0; k < 900; ++k) {
    ASSERT_TRUE(a.update(wander(k)).matrix() == b.update(wander(k)).matrix()) << k;
    ASSERT_EQ(a.registered(), b.registered()) << k;
  }
  // A count larger than the text could hold, a non-finite anchor, trailing text: refused.
  const std::string head = saved.substr(0, saved.find(" 0 " + std::to_string(a.anchors().size())));
  DriftingLocalization c(registering_drift(), 7);
  const std::string before = c.save_state();
  for (const std::string& bad :
       {saved + " 5", head + " 0 999999999999", head + " 1 1 nan 0 0 0 0 0 0", head + " 2 0"}) {
    EXPECT_THROW(c.restore_state(bad), std::invalid_argument) << bad.substr(head.size());
    EXPECT_EQ(c.save_state(), before);
  }
}

TEST(DriftingLocalization, RejectsInvalidRegistrationSettings) {
  LocalizationDrift d = registering_drift();
  d.anchor_spacing_m = 0.0;
  EXPECT_THROW(DriftingLocalization(d, 1), std::invalid_argument);
  d = registering_drift();
  d.realign_m = NAN;
  EXPECT_THROW(DriftingLocalization(d, 1), std::invalid_argument);
  d = registering_drift();
  d.revisit_radius_m = -1.0;
  EXPECT_THROW(DriftingLocalization(d, 1), std::invalid_argument);
  d.revisit_radius_m = 0.0;
  d.anchor_spacing_m = 0.0;  // ignored while the registration is off
  EXPECT_NO_THROW(DriftingLocalization(d, 1));
}

}  // namespace
}  // namespace burrow::sim
