#include "burrow/control/path_follower.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace burrow::control {

namespace {

void require_positive(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw std::invalid_argument(std::string("FollowerConfig: ") + name +
                                " must be finite and positive, got " + std::to_string(v));
  }
}

void require_non_negative(double v, const char* name) {
  if (!(std::isfinite(v) && v >= 0.0)) {
    throw std::invalid_argument(std::string("FollowerConfig: ") + name +
                                " must be finite and >= 0, got " + std::to_string(v));
  }
}

}  // namespace

void validate(const FollowerConfig& config) {
  require_positive(config.waypoint_tolerance_m, "waypoint_tolerance_m");
  require_positive(config.max_speed_mps, "max_speed_mps");
  require_positive(config.max_angular_radps, "max_angular_radps");
  require_positive(config.angular_gain, "angular_gain");
  require_positive(config.slow_down_distance_m, "slow_down_distance_m");
  require_positive(config.turn_in_place_angle_rad, "turn_in_place_angle_rad");
  require_positive(config.control_period_s, "control_period_s");
  require_non_negative(config.pass_radius_m, "pass_radius_m");
  require_non_negative(config.max_angular_accel_radps2, "max_angular_accel_radps2");
  if (config.turn_in_place_angle_rad > std::numbers::pi) {
    throw std::invalid_argument("FollowerConfig: turn_in_place_angle_rad must be at most pi");
  }
}

PathFollower::PathFollower(const FollowerConfig& config) : config_(config) {
  validate(config_);
}

void PathFollower::set_path(std::vector<map::Point2> waypoints) {
  path_.clear();
  path_.reserve(waypoints.size());
  for (const map::Point2& p : waypoints) {
    if (!path_.empty() && distance(path_.back(), p) < 1e-9) continue;
    path_.push_back(p);
  }
  current_ = 0;
}

double PathFollower::remaining_m(const Pose2& estimate) const {
  if (finished()) return 0.0;
  double s = distance({estimate.x, estimate.y}, path_[current_]);
  for (std::size_t k = current_ + 1; k < path_.size(); ++k) s += distance(path_[k - 1], path_[k]);
  return s;
}

double PathFollower::pass_speed(std::size_t k, const map::Point2& from) const {
  if (k + 1 >= path_.size()) return 0.0;
  const map::Point2& w = path_[k];
  const map::Point2& next = path_[k + 1];
  const double in = std::atan2(w.y - from.y, w.x - from.x);
  const double out = std::atan2(next.y - w.y, next.x - w.x);
  const double bend = std::fabs(wrap_angle(out - in));
  if (bend >= config_.turn_in_place_angle_rad) return 0.0;
  return config_.max_speed_mps * (1.0 - bend / config_.turn_in_place_angle_rad);
}

double PathFollower::profile_speed(const Pose2& estimate, double rho) const {
  const double vmax = config_.max_speed_mps;
  const double decel = vmax * vmax / (2.0 * config_.slow_down_distance_m);
  double limit = vmax;
  double s = rho;  // path distance to waypoint k
  map::Point2 from{estimate.x, estimate.y};
  for (std::size_t k = current_; k < path_.size(); ++k) {
    if (k > current_) {
      s += distance(path_[k - 1], path_[k]);
      from = path_[k - 1];
    }
    // Beyond the slow-down distance no waypoint can lower the speed below vmax.
    if (s >= config_.slow_down_distance_m) break;
    const double vp = pass_speed(k, from);
    limit = std::min(limit, std::sqrt(vp * vp + 2.0 * decel * s));
    if (vp == 0.0) break;  // a stop: what lies beyond it is no tighter
  }
  return limit;
}

bool PathFollower::reached(const Pose2& estimate) const {
  const map::Point2& w = path_[current_];
  const map::Point2 p{estimate.x, estimate.y};
  const double rho = distance(p, w);
  if (rho < config_.waypoint_tolerance_m) return true;
  if (!(rho <= config_.pass_radius_m)) return false;
  // Beside or behind the robot: only a turn on the spot would aim at it again.
  const double alpha = wrap_angle(std::atan2(w.y - p.y, w.x - p.x) - estimate.yaw);
  if (std::fabs(alpha) > config_.turn_in_place_angle_rad) return true;
  return passed_at_speed(estimate);
}

bool PathFollower::passed_at_speed(const Pose2& estimate) const {
  const map::Point2 from = current_ > 0 ? path_[current_ - 1] : map::Point2{estimate.x, estimate.y};
  return pass_speed(current_, from) > 0.0;
}

double PathFollower::yaw_rate_limit(double alpha) const {
  double limit = std::min(config_.max_angular_radps, std::fabs(alpha) / config_.control_period_s);
  if (config_.max_angular_accel_radps2 > 0.0) {
    limit = std::min(limit, std::sqrt(2.0 * config_.max_angular_accel_radps2 * std::fabs(alpha)));
  }
  return limit;
}

Twist PathFollower::command(const Pose2& estimate) {
  while (current_ < path_.size() && reached(estimate)) ++current_;
  if (finished()) return {};
  const map::Point2& w = path_[current_];
  const double rho = distance({estimate.x, estimate.y}, w);
  const double alpha = wrap_angle(std::atan2(w.y - estimate.y, w.x - estimate.x) - estimate.yaw);
  const double wmax = config_.max_angular_radps;
  const double heading_rate = config_.angular_gain * alpha;

  Twist t;
  if (std::fabs(alpha) > config_.turn_in_place_angle_rad || std::fabs(heading_rate) >= wmax) {
    const double no_overshoot = yaw_rate_limit(alpha);
    t.angular = std::clamp(heading_rate, -no_overshoot, no_overshoot);
    return t;
  }
  double v = std::min(config_.max_speed_mps, profile_speed(estimate, rho));
  // Not past the waypoint within one period, unless it is passed at speed within the pass
  // radius (which the robot then enters before it gets there).
  if (!(config_.pass_radius_m > 0.0 && passed_at_speed(estimate))) {
    v = std::min(v, rho / config_.control_period_s);
  }
  v *= std::cos(alpha);
  // The feed-forward v sin(alpha) / rho keeps the bearing from growing while driving; lower v
  // until the total yaw rate fits the limit.
  const double sin_alpha = std::fabs(std::sin(alpha));
  if (sin_alpha > 0.0) {
    v = std::min(v, (wmax - std::fabs(heading_rate)) * rho / sin_alpha);
  }
  v = std::max(v, 0.0);
  t.linear = v;
  // Never turn past the bearing within one period: with steps as long as the distance left
  // (v = rho / period), the feed-forward would otherwise overshoot and the heading would ring.
  const double no_overshoot = yaw_rate_limit(alpha);
  t.angular = std::clamp(heading_rate + v * std::sin(alpha) / rho, -no_overshoot, no_overshoot);
  return t;
}

}  // namespace burrow::control
