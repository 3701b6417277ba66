#pragma once

#include <cmath>
#include <numbers>

namespace burrow::control {

/// Planar pose of the robot in the map frame: position (metres) and heading (radians,
/// counter-clockwise from the map x axis).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  friend bool operator==(const Pose2&, const Pose2&) = default;
};

/// Velocity command for a unicycle (differential drive or a walking gait steered like one).
struct Twist {
  double linear = 0.0;   ///< forward speed, m/s (never negative from the follower)
  double angular = 0.0;  ///< yaw rate, rad/s, counter-clockwise positive
};

/// The angle in (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

}  // namespace burrow::control
