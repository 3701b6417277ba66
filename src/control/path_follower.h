#pragma once

// The paper's path following module (section 3): the path is a sequence of waypoints processed
// in order; the forward and angular velocities come from the distance and the angle to the
// current waypoint, and the next waypoint is taken once the robot is closer than 1 cm to it.

#include <cstddef>
#include <optional>
#include <vector>

#include "burrow/control/pose2.h"
#include "burrow/map/geometry.h"

namespace burrow::control {

struct FollowerConfig {
  /// The robot has reached a waypoint when it is closer than this (the paper's 1 cm).
  double waypoint_tolerance_m = 0.01;
  double max_speed_mps = 0.2;      ///< forward speed limit
  double max_angular_radps = 0.6;  ///< yaw rate limit
  /// Heading gain (1/s): the heading error decays like exp(-gain t) while driving.
  double angular_gain = 2.0;
  /// Speed falls to zero over this distance before a stop (the last waypoint, or one where the
  /// path turns by more than turn_in_place_angle_rad): a constant deceleration of
  /// max_speed^2 / (2 slow_down_distance), so the robot arrives in finite time and slowly enough
  /// to hit the tolerance instead of overshooting it.
  double slow_down_distance_m = 0.2;
  /// A heading error above this is first turned away on the spot (no forward motion): a robot
  /// driving while it turns hard would orbit a waypoint it cannot hit within the tolerance.
  double turn_in_place_angle_rad = 0.5;
  /// The interval between command() calls. The speed is capped so that one interval never
  /// carries the robot past the current waypoint.
  double control_period_s = 0.05;
  /// Beyond the paper (0 keeps its rule alone): a waypoint is also reached within this distance
  /// when the path is passed there at speed (a bend below turn_in_place_angle_rad), and any
  /// waypoint within this distance that the robot would have to turn on the spot for (heading
  /// error above turn_in_place_angle_rad: it lies beside or behind the robot) is reached too. A
  /// real robot cannot brake within one control period and its pose estimate jitters by millimetres
  /// per period, so under the 1 cm rule alone it overshoots waypoints it passes at speed and turns
  /// round on the spot to come back to them.
  double pass_radius_m = 0.0;
  /// The robot's yaw acceleration limit (0: none, the robot turns at once at the commanded rate).
  /// With a limit, the yaw rate is kept low enough to stop turning at the bearing instead of
  /// swinging past it (|omega| <= sqrt(2 a |alpha|)).
  double max_angular_accel_radps2 = 0.0;
  /// Beyond the paper (0: its waypoint law alone): between stops the robot steers to the point
  /// this far ahead along the path (pure pursuit: an arc of curvature 2 sin(alpha) / distance to
  /// that point) and drives at the speed the path's curvature allows within the yaw-rate limit,
  /// braking ahead of time (at the slow_down_distance_m deceleration) for tighter stretches and
  /// stops. The stops (the last waypoint, bends of turn_in_place_angle_rad or more) are
  /// approached with the waypoint law once they are within this distance, so the 1 cm tolerance
  /// still holds there. The waypoint law alone slows for every small bend of a rounded corner,
  /// since it aims at waypoints a few decimetres apart
  /// (PathFollower.PursuitDrivesARoundedCornerAtTheSpeedItsCurvatureAllows).
  double lookahead_m = 0.0;
  /// Beyond the paper (false: forward only): each stretch of path between stops (the path's
  /// start, bends of turn_in_place_angle_rad or more) is driven forward or in reverse, whichever
  /// leaves the smaller heading error at its start, so the robot turns on the spot by at most a
  /// quarter turn, never round. For robots whose sensor sees all around (a lidar on a mast); a
  /// camera looking ahead would map nothing backing along the path. A path replaced while the
  /// robot drives keeps the direction unless the other one is better by two_way_hysteresis_rad,
  /// so that a path at right angles does not flip it at every replan
  /// (PathFollower.TwoWayReversesAlongAPathBehindTheRobot).
  bool two_way = false;
  double two_way_hysteresis_rad = 0.35;
};

/// Throws std::invalid_argument naming the field when a value is not finite and positive
/// (turn_in_place_angle_rad must also be at most pi; pass_radius_m and
/// max_angular_accel_radps2 may be 0; two_way_hysteresis_rad is in [0, pi/2]).
void validate(const FollowerConfig& config);

/// Steers a unicycle along a waypoint sequence.
///
/// Control law for the current waypoint w at distance rho and heading error alpha:
///  - |alpha| > turn_in_place_angle (or too large for the yaw-rate limit): v = 0 and
///    omega = clamp(angular_gain * alpha), turning on the spot;
///  - otherwise v = min(max_speed, the deceleration profile towards the next stop, rho / period)
///    * cos(alpha), and omega = angular_gain * alpha + v sin(alpha) / rho. The second term cancels
///    the change of the bearing that driving causes (rho' = -v cos alpha, alpha' = -omega +
///    v sin(alpha) / rho), so the heading error decays exponentially and the distance shrinks
///    monotonically: no orbit. When that omega would exceed the yaw-rate limit, v is lowered until
///    it fits.
/// Waypoints where the path bends by less than turn_in_place_angle are passed at a speed that
/// falls linearly with the bend; sharper bends and the last waypoint are stops. With
/// FollowerConfig::lookahead_m the stretches between stops are driven by pure pursuit instead,
/// at the speed the curvature allows (pursuit_speed).
class PathFollower {
 public:
  explicit PathFollower(const FollowerConfig& config = {});

  /// Replaces the path; the first waypoint becomes the current one. Consecutive duplicates (closer
  /// than 1e-9 m) are merged.
  void set_path(std::vector<map::Point2> waypoints);
  void clear() { set_path({}); }

  /// The command for the robot at `estimate`. Advances past every waypoint within the tolerance
  /// first; returns a zero twist once the last waypoint is reached (or without a path).
  Twist command(const Pose2& estimate);

  /// Two-way driving: the current stretch is driven in reverse (false when two_way is off).
  bool reversing() const { return reverse_; }

  /// Every waypoint reached (true for an empty path).
  bool finished() const { return current_ >= path_.size(); }
  /// The distance left to drive from `estimate`: to the current waypoint, then along the rest of
  /// the path (0 when finished).
  double remaining_m(const Pose2& estimate) const;
  /// Index of the waypoint being approached (== path().size() when finished).
  std::size_t current_waypoint() const { return current_; }
  const std::vector<map::Point2>& path() const { return path_; }
  const FollowerConfig& config() const { return config_; }

  /// Pursuit (lookahead_m > 0): the highest speed at path distance 0 from waypoint `k` (of the
  /// current path) that lets the robot slow in time for every bend and stop ahead at the
  /// slow_down_distance_m deceleration, a bend's speed being max_angular_radps over the path's
  /// curvature there (its turning over the lookahead distance around it). 0 at a stop.
  double pursuit_speed(std::size_t k) const;

 private:
  /// The deceleration the speed profiles brake with: from top speed to a stop over
  /// slow_down_distance_m.
  double deceleration() const {
    return config_.max_speed_mps * config_.max_speed_mps / (2.0 * config_.slow_down_distance_m);
  }
  /// Speed allowed at distance `rho` from the current waypoint by the stops and bends ahead.
  double profile_speed(const Pose2& estimate, double rho) const;
  /// The speed at which waypoint k may be passed (0 for a stop).
  double pass_speed(std::size_t k, const map::Point2& from) const;
  /// The largest yaw rate that turns by `alpha` without overshooting it: within one control
  /// period, and within the yaw acceleration limit's braking distance.
  double yaw_rate_limit(double alpha) const;
  /// The path goes on almost straight at the current waypoint: it is passed at speed, not a stop.
  bool passed_at_speed(const Pose2& estimate) const;
  /// Whether the current waypoint counts as reached from `estimate`.
  bool reached(const Pose2& estimate) const;
  /// The first stop at or after waypoint k: the last waypoint or a bend too sharp to pass.
  std::size_t next_stop(std::size_t k) const;
  /// The heading change at waypoint k (0 at the ends), in [0, pi].
  double bend(std::size_t k) const;
  /// Pursuit: the command between stops, or nothing when the next stop is within the lookahead
  /// (the waypoint law then takes over).
  std::optional<Twist> pursue(const Pose2& estimate);
  /// The forward command for the robot at `estimate` (in reverse: the pose turned round).
  Twist forward_command(const Pose2& estimate);
  /// Two-way: chooses the direction of the stretch that starts at the current waypoint.
  void choose_direction(const Pose2& estimate);
  /// The pose the control law steers: the estimate, turned round when reversing.
  Pose2 steered(const Pose2& estimate) const;

  FollowerConfig config_;
  std::vector<map::Point2> path_;
  std::size_t current_ = 0;
  bool reverse_ = false;
  /// Two-way: the stop that ends the stretch whose direction was chosen, or nothing when the
  /// direction is to be chosen at the next command.
  std::optional<std::size_t> stretch_end_;
};

}  // namespace burrow::control
