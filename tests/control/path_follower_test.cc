// The path follower against an ideal unicycle: every waypoint is passed within the tolerance, in
// order; commands stay within their limits; the robot does not orbit.

#include "burrow/control/path_follower.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "burrow/map/polyline.h"

namespace burrow::control {
namespace {

using map::Point2;

// Exact integration of a unicycle over dt at constant (v, omega).
Pose2 integrate(const Pose2& p, const Twist& t, double dt) {
  Pose2 q = p;
  const double dth = t.angular * dt;
  if (std::fabs(t.angular) < 1e-12) {
    q.x += t.linear * dt * std::cos(p.yaw);
    q.y += t.linear * dt * std::sin(p.yaw);
  } else {
    const double r = t.linear / t.angular;
    q.x += r * (std::sin(p.yaw + dth) - std::sin(p.yaw));
    q.y -= r * (std::cos(p.yaw + dth) - std::cos(p.yaw));
  }
  q.yaw = wrap_angle(p.yaw + dth);
  return q;
}

struct DriveResult {
  bool finished = false;
  int steps = 0;
  std::size_t waypoints_hit = 0;  // by the trajectory itself, in order
  double total_rotation = 0.0;    // sum of |yaw change|
  // Per waypoint: the yaw turned while approaching it, and the heading error (to it) at the
  // start of the approach.
  std::vector<double> approach_rotation;
  std::vector<double> approach_error;
  double max_linear = 0.0;
  double min_linear = 0.0;
  double max_angular = 0.0;
};

// Drives the unicycle with the follower's commands, one control period per step. The hits are
// counted from the trajectory (not from the follower's index): waypoint m counts once a sampled
// position comes within the tolerance of it, after waypoint m - 1 did.
DriveResult drive(PathFollower& f, const std::vector<Point2>& path, Pose2 pose, int max_steps) {
  f.set_path(path);
  DriveResult run;
  const double tol = f.config().waypoint_tolerance_m;
  double rotation = 0.0;
  auto error_to = [&](const Pose2& p, std::size_t m) {
    return std::fabs(wrap_angle(std::atan2(path[m].y - p.y, path[m].x - p.x) - p.yaw));
  };
  double error = path.empty() ? 0.0 : error_to(pose, 0);
  auto count_hits = [&](const Pose2& p) {
    while (run.waypoints_hit < path.size() &&
           std::hypot(p.x - path[run.waypoints_hit].x, p.y - path[run.waypoints_hit].y) < tol) {
      run.approach_rotation.push_back(rotation);
      run.approach_error.push_back(error);
      rotation = 0.0;
      ++run.waypoints_hit;
      if (run.waypoints_hit < path.size()) error = error_to(p, run.waypoints_hit);
    }
  };
  count_hits(pose);
  for (; run.steps < max_steps; ++run.steps) {
    const Twist t = f.command(pose);
    if (f.finished()) {
      EXPECT_EQ(t.linear, 0.0);
      EXPECT_EQ(t.angular, 0.0);
      run.finished = true;
      break;
    }
    run.max_linear = std::max(run.max_linear, t.linear);
    run.min_linear = std::min(run.min_linear, t.linear);
    run.max_angular = std::max(run.max_angular, std::fabs(t.angular));
    const double turned = std::fabs(t.angular) * f.config().control_period_s;
    run.total_rotation += turned;
    rotation += turned;
    pose = integrate(pose, t, f.config().control_period_s);
    count_hits(pose);
  }
  return run;
}

double path_length(const std::vector<Point2>& path, const Pose2& start) {
  double len = 0.0;
  Point2 prev{start.x, start.y};
  for (const Point2& p : path) {
    len += std::hypot(p.x - prev.x, p.y - prev.y);
    prev = p;
  }
  return len;
}

// Sum of the heading changes an ideal robot needs: from the start heading to the first segment,
// then at every bend.
double needed_rotation(const std::vector<Point2>& path, const Pose2& start) {
  double total = 0.0;
  double heading = start.yaw;
  Point2 prev{start.x, start.y};
  for (const Point2& p : path) {
    const double dir = std::atan2(p.y - prev.y, p.x - prev.x);
    total += std::fabs(wrap_angle(dir - heading));
    heading = dir;
    prev = p;
  }
  return total;
}

void expect_good_run(const DriveResult& run, const std::vector<Point2>& path, const Pose2& start,
                     const FollowerConfig& c) {
  EXPECT_TRUE(run.finished);
  EXPECT_EQ(run.waypoints_hit, path.size());
  EXPECT_LE(run.max_linear, c.max_speed_mps + 1e-12);
  EXPECT_GE(run.min_linear, 0.0);
  EXPECT_LE(run.max_angular, c.max_angular_radps + 1e-12);
  // No orbiting: approaching a waypoint, the robot turns at most about twice its initial heading
  // error to it (steering towards a point off the heading curves the approach); one loop around
  // the waypoint would add 2 pi.
  for (std::size_t m = 0; m < run.approach_rotation.size(); ++m) {
    EXPECT_LE(run.approach_rotation[m], 2.0 * run.approach_error[m] + 0.3)
        << "waypoint " << m << " of " << path.size();
  }
  const double needed = needed_rotation(path, start);
  EXPECT_LE(run.total_rotation, 2.0 * needed + 0.3 * static_cast<double>(path.size()));
}

TEST(PathFollower, EmptyPathIsFinishedAndStill) {
  PathFollower f;
  EXPECT_TRUE(f.finished());
  const Twist t = f.command({1.0, 2.0, 0.3});
  EXPECT_EQ(t.linear, 0.0);
  EXPECT_EQ(t.angular, 0.0);
}

TEST(PathFollower, MergesDuplicatesAndSkipsWaypointsAlreadyReached) {
  PathFollower f;
  f.set_path({{0.0, 0.0}, {0.0, 0.0}, {0.005, 0.0}, {1.0, 0.0}});
  EXPECT_EQ(f.path().size(), 3u);
  EXPECT_EQ(f.current_waypoint(), 0u);
  const Twist t = f.command({0.0, 0.0, 0.0});  // within 1 cm of the first two
  EXPECT_EQ(f.current_waypoint(), 2u);
  EXPECT_GT(t.linear, 0.0);
  EXPECT_NEAR(t.angular, 0.0, 1e-12);
}

TEST(PathFollower, RemainingDistanceIsToTheCurrentWaypointThenAlongThePath) {
  PathFollower f;
  EXPECT_EQ(f.remaining_m({0.0, 0.0, 0.0}), 0.0);
  f.set_path({{1.0, 0.0}, {1.0, 2.0}, {4.0, 6.0}});
  // 3-4-5 to the first waypoint, then 2 and 5 along the path.
  EXPECT_NEAR(f.remaining_m({-2.0, -4.0, 0.0}), 5.0 + 2.0 + 5.0, 1e-12);
  f.command({1.0, 0.0, 0.0});  // the first waypoint is reached
  EXPECT_EQ(f.current_waypoint(), 1u);
  EXPECT_NEAR(f.remaining_m({1.0, 0.0, 0.0}), 2.0 + 5.0, 1e-12);
}

TEST(PathFollower, StraightDensePathIsDrivenWithoutStoppingAtEveryWaypoint) {
  // A* paths come cell by cell: 40 waypoints 7.5 cm apart on a line.
  FollowerConfig c;
  PathFollower f(c);
  std::vector<Point2> path;
  for (int k = 1; k <= 40; ++k) path.push_back({0.075 * k, 0.0});
  const Pose2 start{0.0, 0.0, 0.0};
  const DriveResult run = drive(f, path, start, 100000);
  expect_good_run(run, path, start, c);
  // 3 m at 0.2 m/s is 15 s; stopping at every waypoint would take several times that.
  const double time = run.steps * c.control_period_s;
  EXPECT_LT(time, 3.0 / c.max_speed_mps + 2.0 * c.slow_down_distance_m / c.max_speed_mps + 1.0);
}

TEST(PathFollower, TurnsInPlaceForAWaypointBehind) {
  FollowerConfig c;
  PathFollower f(c);
  f.set_path({{-1.0, 0.0}});
  const Twist t = f.command({0.0, 0.0, 0.0});
  EXPECT_EQ(t.linear, 0.0);
  EXPECT_NEAR(std::fabs(t.angular), c.max_angular_radps, 1e-12);
  const Pose2 start{0.0, 0.0, 0.0};
  const std::vector<Point2> path{{-1.0, 0.0}};
  expect_good_run(drive(f, path, start, 100000), path, start, c);
}

TEST(PathFollower, SharpBendsAndReversals) {
  FollowerConfig c;
  PathFollower f(c);
  const std::vector<std::vector<Point2>> paths = {
      {{1, 0}, {1, 1}, {0, 1}, {0, 0}},                     // square, 90 degree corners
      {{1, 0}, {0.1, 0.3}, {1.1, 0.6}, {0.2, 0.9}},         // zig-zag, ~160 degree bends
      {{0.5, 0}, {0, 0}, {0.5, 0}},                         // reversals
      {{0.02, 0.0}, {0.02, 0.02}, {0.0, 0.02}, {0.0, 0.0}}  // a 2 cm square
  };
  const Pose2 start{0.0, 0.0, 0.0};
  for (const auto& path : paths) {
    const DriveResult run = drive(f, path, start, 100000);
    expect_good_run(run, path, start, c);
  }
}

TEST(PathFollower, FastRobotStillHitsEveryWaypointWithinTheTolerance) {
  FollowerConfig c;
  c.max_speed_mps = 1.5;
  c.max_angular_radps = 1.2;
  c.slow_down_distance_m = 0.8;
  c.control_period_s = 0.1;
  PathFollower f(c);
  std::vector<Point2> path;
  // A staircase, as an 8-connected grid path has them.
  Point2 p{0.0, 0.0};
  for (int k = 0; k < 30; ++k) {
    p.x += 0.075;
    if (k % 3 == 0) p.y += 0.075;
    path.push_back(p);
  }
  const Pose2 start{0.0, 0.0, 0.4};
  expect_good_run(drive(f, path, start, 100000), path, start, c);
}

// n segments from `from`, each of a random direction and a length drawn from `len`.
std::vector<Point2> random_polyline(std::mt19937_64& rng, Point2 from, int n,
                                    std::uniform_real_distribution<double>& len) {
  std::uniform_real_distribution<double> ang(-std::numbers::pi, std::numbers::pi);
  std::vector<Point2> path;
  Point2 p = from;
  for (int k = 0; k < n; ++k) {
    const double a = ang(rng);
    const double l = len(rng);
    p = {p.x + l * std::cos(a), p.y + l * std::sin(a)};
    path.push_back(p);
  }
  return path;
}

TEST(PathFollower, RandomPathsAndStartPoses) {
  std::mt19937_64 rng(20240607);
  std::uniform_real_distribution<double> len(0.02, 3.0), ang(-std::numbers::pi, std::numbers::pi);
  std::uniform_int_distribution<int> count(1, 12);
  for (int trial = 0; trial < 40; ++trial) {
    FollowerConfig c;
    if (trial % 2 == 1) {
      c.max_speed_mps = 1.0;
      c.max_angular_radps = 1.0;
      c.slow_down_distance_m = 0.5;
    }
    PathFollower f(c);
    const Pose2 start{0.3, -0.2, ang(rng)};
    const int n = count(rng);
    const std::vector<Point2> path = random_polyline(rng, {start.x, start.y}, n, len);
    const DriveResult run = drive(f, path, start, 200000);
    SCOPED_TRACE(trial);
    expect_good_run(run, path, start, c);
    // Time: the length at a fifth of the top speed plus the turns at half the top rate is very
    // generous; an orbiting or dithering follower exceeds it.
    const double bound = path_length(path, start) / (0.2 * c.max_speed_mps) +
                         needed_rotation(path, start) / (0.5 * c.max_angular_radps) + 2.0 * n;
    EXPECT_LT(run.steps * c.control_period_s, bound);
  }
}

// A robot that cannot change its speeds at once: the commanded twist is approached at the
// acceleration limits (as sim::RobotMotion does), then integrated exactly.
struct LaggingRobot {
  Pose2 pose;
  Twist actual;
  double accel = 1.0;          // m/s^2
  double angular_accel = 2.0;  // rad/s^2
  void step(const Twist& command, double dt) {
    actual.linear += std::clamp(command.linear - actual.linear, -accel * dt, accel * dt);
    actual.angular +=
        std::clamp(command.angular - actual.angular, -angular_accel * dt, angular_accel * dt);
    pose = integrate(pose, actual, dt);
  }
};

struct LaggingRun {
  bool finished = false;
  double time_s = 0.0;
  double rotation = 0.0;              // sum of |yaw change|
  std::vector<double> miss_distance;  // per waypoint: closest approach before the next one
};

// Drives the lagging robot; the closest approach to each waypoint is measured from the
// trajectory while that waypoint is the follower's current one or was.
LaggingRun drive_lagging(PathFollower& f, const std::vector<Point2>& path, LaggingRobot robot,
                         int max_steps, double drift_per_sqrt_m = 0.0) {
  f.set_path(path);
  // The estimate the follower sees drifts like a random walk in the distance driven (as
  // sim::DriftingLocalization does), from a fixed seed.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  Point2 error{0.0, 0.0};
  LaggingRun run;
  run.miss_distance.assign(path.size(), std::numeric_limits<double>::infinity());
  const double dt = f.config().control_period_s;
  for (int step = 0; step < max_steps; ++step) {
    const Twist t = f.command({robot.pose.x + error.x, robot.pose.y + error.y, robot.pose.yaw});
    for (std::size_t m = 0; m < path.size() && m <= f.current_waypoint(); ++m) {
      run.miss_distance[m] = std::min(
          run.miss_distance[m], std::hypot(robot.pose.x - path[m].x, robot.pose.y - path[m].y));
    }
    if (f.finished() && std::fabs(robot.actual.linear) < 1e-9 &&
        std::fabs(robot.actual.angular) < 1e-9) {
      run.finished = true;
      break;
    }
    const double yaw = robot.pose.yaw;
    const Pose2 before = robot.pose;
    robot.step(t, dt);
    const double sd =
        drift_per_sqrt_m * std::sqrt(std::hypot(robot.pose.x - before.x, robot.pose.y - before.y));
    error = {error.x + sd * normal(rng), error.y + sd * normal(rng)};
    run.rotation += std::fabs(wrap_angle(robot.pose.yaw - yaw));
    run.time_s += dt;
  }
  return run;
}

// An A* path through a bend, as the explorer gives it: cell centres 7.5 cm apart, simplified to
// straight runs joined by gentle (22.5 degree) and sharp (90 degree) bends.
std::vector<Point2> bending_path() {
  std::vector<Point2> path;
  Point2 p{0.0, 0.0};
  const double headings[] = {0.0, 0.3927, 0.7854, 0.3927, 0.0, 1.5708, 1.5708, 1.1781};
  for (const double h : headings) {
    p = {p.x + 1.2 * std::cos(h), p.y + 1.2 * std::sin(h)};
    path.push_back(p);
  }
  return path;
}

FollowerConfig fast_robot_config() {
  FollowerConfig c;
  c.max_speed_mps = 1.0;
  c.max_angular_radps = 1.0;
  c.slow_down_distance_m = 0.6;  // 1.2 times the braking distance at 1 m/s^2
  c.control_period_s = 0.05;
  return c;
}

// The robot's acceleration limits and a pose estimate drifting by 2 cm per sqrt(metre), as the
// wheeled robot's in the simulator.
TEST(PathFollower, PassRadiusDrivesThroughGentleBendsWithoutTurningBack) {
  const std::vector<Point2> path = bending_path();
  const Pose2 start{0.0, 0.0, 0.0};
  FollowerConfig c = fast_robot_config();
  c.pass_radius_m = 0.15;
  c.max_angular_accel_radps2 = 2.0;
  PathFollower f(c);
  const LaggingRun run = drive_lagging(f, path, LaggingRobot{start, {}, 1.0, 2.0}, 20000, 0.02);
  ASSERT_TRUE(run.finished);
  // Every waypoint was passed within the pass radius, in order.
  for (std::size_t m = 0; m < path.size(); ++m) {
    EXPECT_LE(run.miss_distance[m], c.pass_radius_m) << "waypoint " << m;
  }
  // The robot turned about as much as the path does (no turning round to come back to a
  // waypoint it overshot; steering onto each segment curves the approach a little) ...
  const double needed = needed_rotation(path, start);
  EXPECT_LE(run.rotation, needed + 1.0);
  // ... and took little more than the length at top speed plus the stops at the sharp bend and
  // the end (braking, turning 90 degrees, accelerating).
  const double length = path_length(path, start);
  EXPECT_LT(run.time_s, length / c.max_speed_mps + 6.0);
}

TEST(PathFollower, PaperToleranceAloneMakesALaggingRobotTurnBack) {
  // The same path and robot under the 1 cm rule alone: the overshoots the pass radius exists
  // for (and proof that the test above can fail).
  const std::vector<Point2> path = bending_path();
  const Pose2 start{0.0, 0.0, 0.0};
  PathFollower f(fast_robot_config());
  const LaggingRun run = drive_lagging(f, path, LaggingRobot{start, {}, 1.0, 2.0}, 20000, 0.02);
  EXPECT_GT(run.rotation, needed_rotation(path, start) + 3.0);
}

TEST(PathFollower, YawAccelerationLimitEndsATurnAtTheBearing) {
  // A waypoint behind: the turn on the spot brakes in time instead of swinging past the bearing.
  FollowerConfig c = fast_robot_config();
  c.max_angular_accel_radps2 = 2.0;
  PathFollower f(c);
  LaggingRobot robot{{0.0, 0.0, 0.0}, {}, 1.0, 2.0};
  f.set_path({{-0.3, 1.0}});
  const double bearing = std::atan2(1.0, -0.3);
  double max_past = 0.0;  // how far the heading went beyond the bearing
  for (int step = 0; step < 400 && robot.actual.linear < 1e-9; ++step) {
    robot.step(f.command(robot.pose), c.control_period_s);
    max_past = std::max(max_past, robot.pose.yaw - bearing);
  }
  EXPECT_GT(robot.actual.linear, 0.0);  // it did get to drive
  EXPECT_LT(max_past, 0.02);
}

TEST(PathFollower, ValidationNamesTheField) {
  FollowerConfig c;
  c.waypoint_tolerance_m = 0.0;
  try {
    PathFollower f(c);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("waypoint_tolerance_m"), std::string::npos);
  }
  c = {};
  c.turn_in_place_angle_rad = 4.0;
  EXPECT_THROW(PathFollower{c}, std::invalid_argument);
  c = {};
  c.control_period_s = std::nan("");
  EXPECT_THROW(PathFollower{c}, std::invalid_argument);
  c = {};
  c.pass_radius_m = -0.1;
  EXPECT_THROW(PathFollower{c}, std::invalid_argument);
  c = {};
  c.max_angular_accel_radps2 = std::numeric_limits<double>::infinity();
  EXPECT_THROW(PathFollower{c}, std::invalid_argument);
  c = {};
  c.pass_radius_m = 0.0;  // the paper's rule alone
  c.max_angular_accel_radps2 = 0.0;
  EXPECT_NO_THROW(PathFollower{c});
}

TEST(WrapAngle, IntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(3.0 * std::numbers::pi), std::numbers::pi);
  EXPECT_DOUBLE_EQ(wrap_angle(-std::numbers::pi), std::numbers::pi);
  EXPECT_NEAR(wrap_angle(2.5 * std::numbers::pi), 0.5 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.5), -0.5, 1e-15);
}

}  // namespace
}  // namespace burrow::control

namespace burrow::control {
namespace {

// Three metres east, then north: the 90 degree corner rounded twice by cuts of 0.5 m and
// 0.177 m (as explore::round_corners does), four bends of 22.5 degrees 0.25-0.35 m apart.
std::vector<Point2> rounded_corner_path() {
  const double cut = 0.5 / std::sqrt(2.0) / 4.0 * std::sqrt(2.0) * std::sqrt(2.0);  // 0.1768
  const double leg = cut / std::sqrt(2.0);                                          // 0.125
  return {{2.5 - cut, 0.0}, {2.5 + leg, leg}, {3.0 - leg, 0.5 - leg}, {3.0, 0.5 + cut}, {3.0, 3.0}};
}

TEST(PathFollower, ARoundedCornerIsDrivenWithoutTheStopOfASharpOne) {
  const Pose2 start{0.0, 0.0, 0.0};
  const std::vector<Point2> sharp{{3.0, 0.0}, {3.0, 3.0}};
  double time[2] = {0.0, 0.0};
  for (const bool rounded : {false, true}) {
    const std::vector<Point2> path = rounded ? rounded_corner_path() : sharp;
    FollowerConfig c = fast_robot_config();
    c.pass_radius_m = 0.15;
    c.max_angular_accel_radps2 = 2.0;
    PathFollower f(c);
    const LaggingRun run = drive_lagging(f, path, LaggingRobot{start, {}, 1.0, 2.0}, 20000, 0.02);
    ASSERT_TRUE(run.finished) << rounded;
    for (std::size_t m = 0; m < path.size(); ++m) {
      EXPECT_LE(run.miss_distance[m], c.pass_radius_m) << "waypoint " << m << " " << rounded;
    }
    EXPECT_LE(run.rotation, needed_rotation(path, start) + 1.0) << rounded;
    time[rounded ? 1 : 0] = run.time_s;
  }
  // The sharp corner: brake to a stop, turn 90 degrees on the spot, accelerate again.
  EXPECT_LT(time[1], time[0] - 1.0) << "sharp " << time[0] << " s, rounded " << time[1] << " s";
}

// The cross-track error: the distance from p to the nearest segment of the path (the first from
// the start pose).
double cross_track(const std::vector<Point2>& path, const Pose2& start, Point2 p) {
  double best = std::numeric_limits<double>::infinity();
  Point2 a{start.x, start.y};
  for (const Point2& b : path) {
    best = std::min(best, map::distance_to_segment(p, a, b));
    a = b;
  }
  return best;
}

// An arc of radius r turning left by `angle` from (0, 0) heading east, as waypoints `step` apart,
// then a straight run of `tail` metres.
std::vector<Point2> arc_path(double r, double angle, double step, double tail) {
  std::vector<Point2> path;
  const int n = static_cast<int>(std::ceil(r * angle / step));
  for (int k = 1; k <= n; ++k) {
    const double phi = angle * k / n;
    path.push_back({r * std::sin(phi), r * (1.0 - std::cos(phi))});
  }
  const Point2 end = path.back();
  path.push_back({end.x + tail * std::cos(angle), end.y + tail * std::sin(angle)});
  return path;
}

FollowerConfig pursuit_config() {
  FollowerConfig c = fast_robot_config();
  c.pass_radius_m = 0.15;
  c.max_angular_accel_radps2 = 2.0;
  c.lookahead_m = 0.6;
  return c;
}

TEST(PathFollower, PursuitSpeedIsTheBrakingCurveBeforeAStopAndTheYawRateOverTheCurvatureOnArcs) {
  const FollowerConfig c = pursuit_config();
  const double decel = 1.0 / (2.0 * c.slow_down_distance_m);  // vmax^2 / (2 slow-down distance)
  {
    // Straight, 10 waypoints 0.05 m apart before the last: sqrt(2 a s) until it reaches vmax.
    PathFollower f(c);
    std::vector<Point2> path;
    for (int k = 1; k <= 40; ++k) path.push_back({0.05 * k, 0.0});
    f.set_path(path);
    for (std::size_t k = 0; k < path.size(); ++k) {
      const double s = 0.05 * static_cast<double>(path.size() - 1 - k);
      EXPECT_NEAR(f.pursuit_speed(k), std::min(1.0, std::sqrt(2.0 * decel * s)), 1e-12) << k;
    }
  }
  for (const double r : {0.3, 0.5, 0.8}) {
    // Well inside a long arc of radius r (curvature 1 / r): the yaw-rate limit over the
    // curvature, 1 rad/s * r, within the discretisation of the lookahead window (a bend more
    // or less in a 0.6 m window of 0.05 m steps).
    PathFollower f(c);
    const std::vector<Point2> path = arc_path(r, 1.5 * std::numbers::pi, 0.05, 3.0);
    f.set_path(path);
    const std::size_t mid = path.size() / 2;
    EXPECT_NEAR(f.pursuit_speed(mid), std::min(1.0, c.max_angular_radps * r), 0.1 * r) << r;
  }
  PathFollower f(c);
  f.set_path({{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}});  // a 90 degree bend: a stop
  EXPECT_EQ(f.pursuit_speed(1), 0.0);
  EXPECT_NEAR(f.pursuit_speed(0), 1.0, 1e-12);  // 1 m before it: beyond the braking distance
}

TEST(PathFollower, PursuitFollowsAnArcAtTheSpeedItsCurvatureAllows) {
  const FollowerConfig c = pursuit_config();
  // Radii from above the lookahead (pursuit cuts inside a tighter arc, and drives it slower).
  for (const double r : {0.8, 1.5, 3.0}) {
    const std::vector<Point2> path = arc_path(r, std::numbers::pi, 0.05, 2.0);
    PathFollower f(c);
    f.set_path(path);
    LaggingRobot robot{{0.0, 0.0, 0.0}, {}, 1.0, 2.0};
    double worst = 0.0, speed_sum = 0.0;
    int on_arc = 0;
    for (int step = 0; step < 4000 && !f.finished(); ++step) {
      robot.step(f.command(robot.pose), c.control_period_s);
      worst = std::max(worst, cross_track(path, {0.0, 0.0, 0.0}, {robot.pose.x, robot.pose.y}));
      // The middle third of the arc: the speed the robot holds there.
      const double phi = std::atan2(robot.pose.x, r - robot.pose.y);
      if (phi > std::numbers::pi / 3.0 && phi < 2.0 * std::numbers::pi / 3.0) {
        speed_sum += robot.actual.linear;
        ++on_arc;
      }
    }
    ASSERT_TRUE(f.finished()) << r;
    EXPECT_LT(std::hypot(robot.pose.x - path.back().x, robot.pose.y - path.back().y),
              c.waypoint_tolerance_m + 0.02)
        << r;
    ASSERT_GT(on_arc, 0) << r;
    const double expected = std::min(c.max_speed_mps, c.max_angular_radps * r);
    EXPECT_NEAR(speed_sum / on_arc, expected, 0.2 * expected) << r;
    // Pure pursuit cuts inside an arc by about lookahead^2 / (2 r) at most.
    EXPECT_LT(worst, 0.6 * 0.6 / (2.0 * r) + 0.03) << r;
  }
}

TEST(PathFollower, PursuitDrivesARoundedCornerAtTheSpeedItsCurvatureAllows) {
  const Pose2 start{0.0, 0.0, 0.0};
  const std::vector<Point2> path = rounded_corner_path();
  double time[2] = {0.0, 0.0};
  for (const bool pursuit : {false, true}) {
    FollowerConfig c = pursuit_config();
    if (!pursuit) c.lookahead_m = 0.0;
    PathFollower f(c);
    f.set_path(path);
    LaggingRobot robot{start, {}, 1.0, 2.0};
    double slowest_in_corner = 1.0, worst = 0.0, t = 0.0;
    for (int step = 0; step < 4000 && !(f.finished() && robot.actual.linear == 0.0); ++step) {
      robot.step(f.command(robot.pose), c.control_period_s);
      t += c.control_period_s;
      worst = std::max(worst, cross_track(path, start, {robot.pose.x, robot.pose.y}));
      if (robot.pose.x > 2.0 && robot.pose.y < 1.0) {
        slowest_in_corner = std::min(slowest_in_corner, robot.actual.linear);
      }
    }
    ASSERT_TRUE(f.finished()) << pursuit;
    EXPECT_LT(std::hypot(robot.pose.x - 3.0, robot.pose.y - 3.0), c.waypoint_tolerance_m + 1e-3)
        << pursuit;
    time[pursuit ? 1 : 0] = t;
    if (pursuit) {
      // Through the corner at about the yaw-rate limit times its radius (0.7 m): no crawl.
      EXPECT_GT(slowest_in_corner, 0.4);
      EXPECT_LT(worst, 0.15);
    }
  }
  EXPECT_LT(time[1], time[0] - 0.5) << "waypoint law " << time[0] << " s, pursuit " << time[1];
}

TEST(PathFollower, PursuitOnRandomPathsEndsAtTheLastWaypointWithinTheLimits) {
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> len(0.02, 3.0), ang(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> turn(-0.6, 0.6);
  std::uniform_int_distribution<int> count(1, 25);
  for (int trial = 0; trial < 60; ++trial) {
    FollowerConfig c = pursuit_config();
    PathFollower f(c);
    const Pose2 start{0.3, -0.2, ang(rng)};
    std::vector<Point2> path;
    Point2 p{start.x, start.y};
    double heading = ang(rng);
    const int n = count(rng);
    for (int k = 0; k < n; ++k) {
      // Mostly gentle bends (what pursuit drives), now and then a sharp one (a stop).
      heading += trial % 3 == 0 ? ang(rng) : turn(rng);
      const double l = len(rng);
      p = {p.x + l * std::cos(heading), p.y + l * std::sin(heading)};
      path.push_back(p);
    }
    f.set_path(path);
    LaggingRobot robot{start, {}, 1.0, 2.0};
    double t = 0.0;
    SCOPED_TRACE(trial);
    for (int step = 0; step < 200000 &&
                       !(f.finished() && robot.actual.linear == 0.0 && robot.actual.angular == 0.0);
         ++step) {
      const Twist cmd = f.command(robot.pose);
      ASSERT_LE(cmd.linear, c.max_speed_mps + 1e-12);
      ASSERT_GE(cmd.linear, 0.0);
      ASSERT_LE(std::fabs(cmd.angular), c.max_angular_radps + 1e-12);
      robot.step(cmd, c.control_period_s);
      t += c.control_period_s;
    }
    ASSERT_TRUE(f.finished());
    // Within the tolerance, or within the pass radius where the last waypoint ended up beside or
    // behind the robot (the waypoint law's rule, FollowerConfig::pass_radius_m).
    EXPECT_LE(std::hypot(robot.pose.x - path.back().x, robot.pose.y - path.back().y),
              c.pass_radius_m);
    const double bound = path_length(path, start) / (0.2 * c.max_speed_mps) +
                         needed_rotation(path, start) / (0.5 * c.max_angular_radps) + 2.0 * n;
    EXPECT_LT(t, bound);
  }
}

// Two-way driving (FollowerConfig::two_way): a path behind the robot is driven in reverse at
// once, with no turn; the same path one way turns round first.
TEST(PathFollower, TwoWayReversesAlongAPathBehindTheRobot) {
  const std::vector<Point2> path{{-1.5, 0.0}, {-3.0, 0.05}};
  const Pose2 start{0.0, 0.0, 0.0};
  FollowerConfig c;
  c.max_speed_mps = 1.0;
  c.max_angular_radps = 1.0;
  c.slow_down_distance_m = 0.5;
  PathFollower one_way(c);
  const DriveResult forward = drive(one_way, path, start, 100000);
  EXPECT_TRUE(forward.finished);
  EXPECT_GE(forward.total_rotation, std::numbers::pi - 0.05);
  c.two_way = true;
  PathFollower f(c);
  f.set_path(path);
  const Twist first = f.command(start);
  EXPECT_TRUE(f.reversing());
  EXPECT_LT(first.linear, 0.0);
  const DriveResult reverse = drive(f, path, start, 100000);
  EXPECT_TRUE(reverse.finished);
  EXPECT_EQ(reverse.waypoints_hit, path.size());
  EXPECT_EQ(reverse.max_linear, 0.0);
  EXPECT_GE(reverse.min_linear, -c.max_speed_mps - 1e-12);
  EXPECT_LT(reverse.total_rotation, 0.1);
  // 3 m at top speed and the braking: far less time than the turn round and the same drive.
  EXPECT_LT(reverse.steps, forward.steps - static_cast<int>(2.5 / c.control_period_s));
  EXPECT_FALSE(f.reversing());  // finished: forward again
}

// A stretch ends at a stop (a bend of turn_in_place_angle_rad or more): the next one is driven in
// whichever direction needs the smaller turn, so no turn on the spot exceeds a quarter turn
// (plus what steering onto a waypoint beside the robot adds), on random paths, with and without
// pursuit.
TEST(PathFollower, TwoWayNeverTurnsOnTheSpotByMoreThanAQuarterTurn) {
  std::mt19937_64 rng(20261226);
  std::uniform_real_distribution<double> len(0.05, 3.0), ang(-std::numbers::pi, std::numbers::pi);
  std::uniform_int_distribution<int> count(1, 12);
  for (int trial = 0; trial < 40; ++trial) {
    FollowerConfig c;
    c.max_speed_mps = 1.0;
    c.max_angular_radps = 1.0;
    c.slow_down_distance_m = 0.5;
    c.two_way = true;
    if (trial % 2 == 1) {
      c.lookahead_m = 0.6;
      c.pass_radius_m = 0.1;
    }
    PathFollower f(c);
    const Pose2 start{0.3, -0.2, ang(rng)};
    const int n = count(rng);
    const std::vector<Point2> path = random_polyline(rng, {start.x, start.y}, n, len);
    SCOPED_TRACE(trial);
    f.set_path(path);
    Pose2 pose = start;
    double on_the_spot = 0.0;  // the yaw turned since the robot last drove
    double worst = 0.0;
    bool reversed = false;
    int step = 0;
    for (; step < 200000; ++step) {
      const Twist t = f.command(pose);
      if (f.finished()) break;
      ASSERT_LE(std::fabs(t.linear), c.max_speed_mps + 1e-12);
      ASSERT_LE(std::fabs(t.angular), c.max_angular_radps + 1e-12);
      reversed = reversed || t.linear < 0.0;
      if (t.linear == 0.0) {
        on_the_spot += std::fabs(t.angular) * c.control_period_s;
        worst = std::max(worst, on_the_spot);
      } else {
        on_the_spot = 0.0;
      }
      pose = integrate(pose, t, c.control_period_s);
    }
    ASSERT_TRUE(f.finished());
    EXPECT_LE(std::hypot(pose.x - path.back().x, pose.y - path.back().y),
              std::max(c.pass_radius_m, c.waypoint_tolerance_m));
    EXPECT_LE(worst, 0.5 * std::numbers::pi + 0.15);
    const double bound = path_length(path, start) / (0.2 * c.max_speed_mps) +
                         needed_rotation(path, start) / (0.5 * c.max_angular_radps) + 2.0 * n;
    EXPECT_LT(step * c.control_period_s, bound);
    if (n >= 4) {
      EXPECT_TRUE(reversed) << "random bends this sharp call for reverse somewhere";
    }
  }
}

// A path replaced while the robot drives keeps its direction unless the other is better by the
// hysteresis: a goal at right angles does not flip the robot at every replan.
TEST(PathFollower, TwoWayKeepsItsDirectionWithinTheHysteresis) {
  FollowerConfig c;
  c.two_way = true;
  PathFollower f(c);
  const Pose2 pose{0.0, 0.0, 0.0};
  f.set_path({{-2.0, 0.0}});
  f.command(pose);
  ASSERT_TRUE(f.reversing());
  const auto at_bearing = [](double deg) {
    const double a = deg * std::numbers::pi / 180.0;
    return std::vector<Point2>{{2.0 * std::cos(a), 2.0 * std::sin(a)}};
  };
  f.set_path(at_bearing(85.0));  // forward better by 10 degrees: kept in reverse
  f.command(pose);
  EXPECT_TRUE(f.reversing());
  f.set_path(at_bearing(60.0));  // forward better by 60 degrees: forward
  f.command(pose);
  EXPECT_FALSE(f.reversing());
  f.set_path(at_bearing(95.0));  // reverse better by 10 degrees: kept forward
  f.command(pose);
  EXPECT_FALSE(f.reversing());
  f.set_path(at_bearing(150.0));
  f.command(pose);
  EXPECT_TRUE(f.reversing());
}

TEST(PathFollower, TwoWayHysteresisOutOfRangeIsRefused) {
  FollowerConfig c;
  c.two_way_hysteresis_rad = -0.1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.two_way_hysteresis_rad = 1.6;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.two_way_hysteresis_rad = 0.0;
  EXPECT_NO_THROW(validate(c));
}

TEST(PathFollower, NegativeLookaheadIsRefused) {
  FollowerConfig c;
  c.lookahead_m = -0.1;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

}  // namespace
}  // namespace burrow::control
