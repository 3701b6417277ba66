#include "burrow/control/path_follower.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "burrow/map/polyline.h"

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
  require_non_negative(config.lookahead_m, "lookahead_m");
  require_non_negative(config.two_way_hysteresis_rad, "two_way_hysteresis_rad");
  if (config.two_way_hysteresis_rad > 0.5 * std::numbers::pi) {
    throw std::invalid_argument("FollowerConfig: two_way_hysteresis_rad must be at most pi/2");
  }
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
  stretch_end_.reset();
  if (path_.empty()) reverse_ = false;
}

Pose2 PathFollower::steered(const Pose2& estimate) const {
  if (!reverse_) return estimate;
  Pose2 turned = estimate;
  turned.yaw = wrap_angle(estimate.yaw + std::numbers::pi);
  return turned;
}

void PathFollower::choose_direction(const Pose2& estimate) {
  const map::Point2& w = path_[current_];
  const double bearing = std::atan2(w.y - estimate.y, w.x - estimate.x);
  const double ahead = std::fabs(wrap_angle(bearing - estimate.yaw));  // forward's error
  const double behind = std::numbers::pi - ahead;                      // reverse's error
  const double h = config_.two_way_hysteresis_rad;
  reverse_ = reverse_ ? !(ahead + h < behind) : behind + h < ahead;
  // The current waypoint's bend is the one from the robot to it and on (bend() takes the path's
  // own, from the waypoint before, 0 for the first).
  const map::Point2 here{estimate.x, estimate.y};
  stretch_end_ = pass_speed(current_, here) == 0.0 ? current_ : next_stop(current_ + 1);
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
  const double decel = deceleration();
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

double PathFollower::bend(std::size_t k) const {
  if (k == 0 || k + 1 >= path_.size()) return 0.0;
  const map::Point2& a = path_[k - 1];
  const map::Point2& w = path_[k];
  const map::Point2& b = path_[k + 1];
  return std::fabs(wrap_angle(std::atan2(b.y - w.y, b.x - w.x) - std::atan2(w.y - a.y, w.x - a.x)));
}

std::size_t PathFollower::next_stop(std::size_t k) const {
  while (k + 1 < path_.size() && bend(k) < config_.turn_in_place_angle_rad) ++k;
  return k;
}

double PathFollower::pursuit_speed(std::size_t k) const {
  if (k >= path_.size()) return 0.0;
  const double vmax = config_.max_speed_mps;
  const double decel = deceleration();
  const double half = 0.5 * config_.lookahead_m;
  const std::size_t stop = next_stop(k);
  auto curvature_at = [&](std::size_t m) {
    double turned = bend(m);
    double s = 0.0;
    for (std::size_t j = m; j > 0; --j) {  // behind m
      s += distance(path_[j - 1], path_[j]);
      if (s > half) break;
      turned += bend(j - 1);
    }
    s = 0.0;
    for (std::size_t j = m + 1; j < path_.size(); ++j) {  // ahead of m
      s += distance(path_[j - 1], path_[j]);
      if (s > half) break;
      turned += bend(j);
    }
    return turned / config_.lookahead_m;
  };
  double limit = vmax;
  double s = 0.0;  // path distance from k to m
  for (std::size_t m = k; m <= stop; ++m) {
    if (m > k) s += distance(path_[m - 1], path_[m]);
    // Beyond the braking distance from full speed nothing ahead lowers the speed at k.
    if (s >= config_.slow_down_distance_m) break;
    double vm = 0.0;
    if (m != stop) {
      const double kappa = curvature_at(m);
      vm = kappa > 0.0 ? std::min(vmax, config_.max_angular_radps / kappa) : vmax;
    }
    limit = std::min(limit, std::sqrt(vm * vm + 2.0 * decel * s));
  }
  return limit;
}

std::optional<Twist> PathFollower::pursue(const Pose2& estimate) {
  const map::Point2 p{estimate.x, estimate.y};
  // Past a waypoint that is no stop once across the bisector of its bend (towards the outgoing
  // segment): the robot cuts the corner and may never come within a tolerance of it.
  while (current_ + 1 < path_.size() && bend(current_) < config_.turn_in_place_angle_rad) {
    const map::Point2& w = path_[current_];
    const map::Point2& next = path_[current_ + 1];
    const double lo = distance(w, next);
    map::Point2 u{(next.x - w.x) / lo, (next.y - w.y) / lo};
    if (current_ > 0) {
      const map::Point2& prev = path_[current_ - 1];
      const double li = distance(prev, w);
      u = {u.x + (w.x - prev.x) / li, u.y + (w.y - prev.y) / li};
    }
    if ((p.x - w.x) * u.x + (p.y - w.y) * u.y < 0.0) break;
    ++current_;
  }
  const std::size_t stop = next_stop(current_);
  // The robot's projection onto the segment it is on (from the robot itself before the first
  // waypoint), and the path distance from there to the stop.
  const map::Point2& b = path_[current_];
  const map::Point2 q = map::closest_point_on_segment(p, current_ > 0 ? path_[current_ - 1] : p, b);
  const double to_b = distance(q, b);
  double to_stop = to_b;
  for (std::size_t k = current_ + 1; k <= stop; ++k) to_stop += distance(path_[k - 1], path_[k]);
  const double lookahead = config_.lookahead_m;
  if (to_stop <= lookahead) return std::nullopt;
  // The point `lookahead` ahead of the projection along the path (before the stop).
  map::Point2 carrot = b;
  double left = lookahead;
  if (left < to_b) {
    carrot = {q.x + (b.x - q.x) * left / to_b, q.y + (b.y - q.y) * left / to_b};
  } else {
    left -= to_b;
    for (std::size_t k = current_ + 1; k <= stop; ++k) {
      const double len = distance(path_[k - 1], path_[k]);
      if (left <= len) {
        const double f = left / len;
        carrot = {path_[k - 1].x + f * (path_[k].x - path_[k - 1].x),
                  path_[k - 1].y + f * (path_[k].y - path_[k - 1].y)};
        break;
      }
      left -= len;
    }
  }
  const double rho = distance(p, carrot);
  const double alpha = wrap_angle(std::atan2(carrot.y - p.y, carrot.x - p.x) - estimate.yaw);
  Twist cmd;
  if (std::fabs(alpha) > config_.turn_in_place_angle_rad) {
    const double no_overshoot = yaw_rate_limit(alpha);
    cmd.angular = std::clamp(config_.angular_gain * alpha, -no_overshoot, no_overshoot);
    return cmd;
  }
  const double vmax = config_.max_speed_mps;
  const double decel = deceleration();
  const double ahead = pursuit_speed(current_);
  double v = std::min(vmax, std::sqrt(ahead * ahead + 2.0 * decel * to_b));
  const double kappa = rho > 0.0 ? 2.0 * std::sin(alpha) / rho : 0.0;
  if (std::fabs(kappa) > 0.0) v = std::min(v, config_.max_angular_radps / std::fabs(kappa));
  cmd.linear = v;
  cmd.angular = v * kappa;
  return cmd;
}

Twist PathFollower::command(const Pose2& estimate) {
  if (!config_.two_way) return forward_command(estimate);
  while (current_ < path_.size() && reached(steered(estimate))) ++current_;
  if (!finished() && (!stretch_end_ || current_ > *stretch_end_)) choose_direction(estimate);
  // Turned round, the waypoints the reached() test skips may differ: forward_command takes them
  // again, from the pose it steers.
  Twist t = forward_command(steered(estimate));
  if (finished()) {
    reverse_ = false;
    return {};
  }
  if (reverse_) t.linear = -t.linear;
  return t;
}

Twist PathFollower::forward_command(const Pose2& estimate) {
  while (current_ < path_.size() && reached(estimate)) ++current_;
  if (finished()) return {};
  if (config_.lookahead_m > 0.0) {
    if (const std::optional<Twist> t = pursue(estimate)) return *t;
  }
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
