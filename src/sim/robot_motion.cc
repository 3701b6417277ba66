#include "burrow/sim/robot_motion.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace burrow::sim {
namespace {

// Sub-steps are at most this long in time (so the acceleration ramps stay smooth) and in space
// (less than half a cell, so one sub-step crosses at most one cell boundary per axis).
constexpr double kMaxSubstepS = 0.05;
constexpr double kMaxSubstepCells = 0.45;
// A refused move slides along an axis only when that axis holds at least this share of it
// (the move is within about 45 degrees of the wall): a robot driving at a wall head-on stops.
constexpr double kMinSlideFraction = 0.7;

double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

// A velocity that moves from `from` toward `to` at no more than `accel` per second for h
// seconds: the new velocity and the exact integral over the sub-step (a linear ramp that may
// reach `to` part way and then stays there).
struct Ramp {
  double velocity;
  double integral;
};

Ramp ramp(double from, double to, double accel, double h) {
  const double gap = to - from;
  const double reach_s = std::abs(gap) / accel;
  if (reach_s >= h) {
    const double v = from + std::copysign(accel * h, gap);
    return {v, 0.5 * (from + v) * h};
  }
  return {to, 0.5 * (from + to) * reach_s + to * (h - reach_s)};
}

void require_positive(double value, const char* name) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw std::invalid_argument(std::string("robot profile: ") + name +
                                " must be finite and > 0, got " + std::to_string(value));
  }
}

double nan_to_zero(double v) {
  return std::isnan(v) ? 0.0 : v;
}

// How far along the move (dx, dy) from (x, y) the point stays inside cell c, as a fraction in
// [0, 1), a micrometre short of the boundary.
double exit_fraction(map::CellIndex c, double x, double y, double dx, double dy, double res) {
  double t = 1.0;
  auto limit = [&t](double from, double delta, double lo, double hi) {
    if (delta > 0.0) t = std::min(t, (hi - from) / delta);
    if (delta < 0.0) t = std::min(t, (lo - from) / delta);
  };
  limit(x, dx, c.i * res, (c.i + 1) * res);
  limit(y, dy, c.j * res, (c.j + 1) * res);
  const double length = std::hypot(dx, dy);
  if (!(length > 0.0)) return 0.0;
  return std::clamp(t - 1e-6 / length, 0.0, 1.0);
}

}  // namespace

sensor::Pose body_pose(const RobotState& s) {
  sensor::Pose p = sensor::Pose::Identity();
  p.translation() = Eigen::Vector3d(s.x, s.y, s.z);
  p.linear() = (Eigen::AngleAxisd(s.yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(s.pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(s.roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return p;
}

sensor::Pose sensor_mount(const robot::RobotProfile& profile) {
  sensor::Pose m = sensor::Pose::Identity();
  m.translation() = Eigen::Vector3d(profile.sensor_forward_m, 0.0, profile.sensor_height_m);
  // A positive rotation about y turns the x axis toward -z: the sensor looks down.
  m.linear() = Eigen::AngleAxisd(profile.sensor_pitch_deg * std::numbers::pi / 180.0,
                                 Eigen::Vector3d::UnitY())
                   .toRotationMatrix();
  return m;
}

sensor::Pose sensor_pose(const RobotState& s, const robot::RobotProfile& profile) {
  return body_pose(s) * sensor_mount(profile);
}

RobotMotion::RobotMotion(const robot::RobotProfile& profile, const TerrainOracle& terrain, double x,
                         double y, double yaw)
    : profile_(profile), terrain_(&terrain), geometry_(terrain.geometry()) {
  require_positive(profile.max_speed_mps, "max_speed_mps");
  require_positive(profile.max_angular_radps, "max_angular_radps");
  require_positive(profile.max_accel_mps2, "max_accel_mps2");
  require_positive(profile.max_angular_accel_radps2, "max_angular_accel_radps2");
  if (!(std::isfinite(profile.max_step_m) && profile.max_step_m >= 0.0)) {
    throw std::invalid_argument("robot profile: max_step_m must be finite and >= 0, got " +
                                std::to_string(profile.max_step_m));
  }
  if (!(std::isfinite(profile.radius_m) && profile.radius_m >= 0.0)) {
    throw std::invalid_argument("robot profile: radius_m must be finite and >= 0, got " +
                                std::to_string(profile.radius_m));
  }
  if (!std::isfinite(yaw)) throw std::invalid_argument("robot start: yaw must be finite");
  const auto c = geometry_.try_index_of(x, y);
  if (!c || !terrain.floor_height(*c)) {
    throw std::invalid_argument("robot start (" + std::to_string(x) + ", " + std::to_string(y) +
                                ") has no floor under it");
  }
  cell_ = *c;
  state_.x = x;
  state_.y = y;
  state_.yaw = wrap_angle(yaw);
  anchor_x_ = x;
  anchor_y_ = y;
  settle_on_terrain();
}

bool RobotMotion::can_step(map::CellIndex from, map::CellIndex to) const {
  const auto to_height = terrain_->floor_height(to);
  if (!to_height) return false;
  // Out of a traversable cell only into another; a robot that starts (or was put) on a
  // non-traversable cell may still walk off it, the step limit still holding.
  if (!terrain_->is_traversable(to) && terrain_->is_traversable(from)) return false;
  const auto from_height = terrain_->floor_height(from);
  return !from_height || std::abs(double{*to_height} - double{*from_height}) <= profile_.max_step_m;
}

bool RobotMotion::can_enter(map::CellIndex from, map::CellIndex to, double x0, double y0, double x1,
                            double y1) const {
  const int di = to.i - from.i;
  const int dj = to.j - from.j;
  if (di == 0 && dj == 0) return true;
  if (std::abs(di) > 1 || std::abs(dj) > 1) return false;  // sub-steps make this impossible
  if (di == 0 || dj == 0) return can_step(from, to);
  // A diagonal move crosses an i boundary and a j boundary: it passes through the side cell of
  // the boundary it crosses first, so a wall one cell thick cannot be slipped through at its
  // corners. Through the corner itself (within rounding) either side cell will do.
  const double r = geometry_.resolution();
  const double t_i = (std::max(from.i, to.i) * r - x0) / (x1 - x0);
  const double t_j = (std::max(from.j, to.j) * r - y0) / (y1 - y0);
  const map::CellIndex via_i{to.i, from.j};  // crossed the i boundary first
  const map::CellIndex via_j{from.i, to.j};
  const bool through_i = can_step(from, via_i) && can_step(via_i, to);
  const bool through_j = can_step(from, via_j) && can_step(via_j, to);
  constexpr double kCorner = 1e-9;
  if (t_i < t_j - kCorner) return through_i;
  if (t_j < t_i - kCorner) return through_j;
  return through_i || through_j;
}

std::optional<RobotMotion::Slide> RobotMotion::slide(double dx, double dy) const {
  const double length = std::hypot(dx, dy);
  if (!(length > 0.0)) return std::nullopt;
  std::optional<Slide> best;
  double best_part = kMinSlideFraction * length;
  for (const bool along_x : {true, false}) {
    const double sx = along_x ? dx : 0.0;
    const double sy = along_x ? 0.0 : dy;
    const double part = std::abs(along_x ? dx : dy);
    if (part < best_part) continue;
    const double nx = state_.x + sx;
    const double ny = state_.y + sy;
    const auto next = geometry_.try_index_of(nx, ny);
    if (!next || !can_enter(cell_, *next, state_.x, state_.y, nx, ny)) continue;
    best = Slide{nx, ny, *next};
    best_part = part;
  }
  return best;
}

std::optional<double> RobotMotion::height_at(double x, double y) const {
  const auto own = geometry_.try_index_of(x, y);
  if (!own) return std::nullopt;
  const auto own_height = terrain_->floor_height(*own);
  if (!own_height) return std::nullopt;
  const double r = geometry_.resolution();
  const double u = x / r - 0.5;
  const double t = y / r - 0.5;
  const double fu = std::floor(u);
  const double ft = std::floor(t);
  const auto i0 = static_cast<std::int32_t>(fu);
  const auto j0 = static_cast<std::int32_t>(ft);
  double h[2][2];
  double lo = INFINITY, hi = -INFINITY;
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      const auto f = terrain_->floor_height({i0 + a, j0 + b});
      if (!f) return double{*own_height};
      h[a][b] = *f;
      lo = std::min(lo, h[a][b]);
      hi = std::max(hi, h[a][b]);
    }
  }
  // Across a step (a ledge, a wall's foot) the floor is not a slope: stand on the own cell.
  if (hi - lo > profile_.max_step_m) return double{*own_height};
  const double wu = u - fu;
  const double wt = t - ft;
  return (1.0 - wu) * ((1.0 - wt) * h[0][0] + wt * h[0][1]) +
         wu * ((1.0 - wt) * h[1][0] + wt * h[1][1]);
}

void RobotMotion::settle_on_terrain() {
  const double z = height_at(state_.x, state_.y).value_or(state_.z);
  state_.z = z;
  // The body rests on its feet or wheels around the footprint: tilt from the floor one radius
  // ahead and behind, left and right (where there is floor there).
  const double r = std::max(profile_.radius_m, geometry_.resolution());
  const double c = std::cos(state_.yaw);
  const double s = std::sin(state_.yaw);
  auto at = [&](double forward, double left) {
    return height_at(state_.x + forward * c - left * s, state_.y + forward * s + left * c)
        .value_or(z);
  };
  state_.pitch = std::atan2(at(-r, 0.0) - at(r, 0.0), 2.0 * r);
  state_.roll = std::atan2(at(0.0, r) - at(0.0, -r), 2.0 * r);
}

StepResult RobotMotion::step(double cmd_v, double cmd_w, double dt) {
  StepResult result;
  if (!(std::isfinite(dt) && dt > 0.0)) return result;
  const double target_v =
      std::clamp(nan_to_zero(cmd_v), -profile_.max_speed_mps, profile_.max_speed_mps);
  const double target_w =
      std::clamp(nan_to_zero(cmd_w), -profile_.max_angular_radps, profile_.max_angular_radps);

  const double fastest = std::max(std::abs(state_.v), std::abs(target_v));
  const double max_len = kMaxSubstepCells * geometry_.resolution();
  const double n_space = std::ceil(fastest * dt / max_len);
  const double n_time = std::ceil(dt / kMaxSubstepS);
  const auto n = static_cast<long>(std::max({1.0, n_space, n_time}));
  const double h = dt / static_cast<double>(n);

  double blocked_s = 0.0;
  for (long k = 0; k < n; ++k) {
    const Ramp lin = ramp(state_.v, result.blocked ? 0.0 : target_v, profile_.max_accel_mps2, h);
    const Ramp ang = ramp(state_.w, target_w, profile_.max_angular_accel_radps2, h);
    const double yaw0 = state_.yaw;
    const double yaw1 = yaw0 + ang.integral;
    double dx, dy;
    if (std::abs(ang.integral) > 1e-9) {
      // The arc at the sub-step's mean speed and yaw rate: exact when they are constant.
      const double radius = lin.integral / ang.integral;
      dx = radius * (std::sin(yaw1) - std::sin(yaw0));
      dy = -radius * (std::cos(yaw1) - std::cos(yaw0));
    } else {
      const double mid = yaw0 + 0.5 * ang.integral;
      dx = lin.integral * std::cos(mid);
      dy = lin.integral * std::sin(mid);
    }
    state_.w = ang.velocity;
    state_.yaw = wrap_angle(yaw1);
    if (result.blocked) {
      blocked_s += h;
      continue;
    }
    const double nx = state_.x + dx;
    const double ny = state_.y + dy;
    const auto next = geometry_.try_index_of(nx, ny);
    if (!next || !can_enter(cell_, *next, state_.x, state_.y, nx, ny)) {
      // Grazing a wall, the body slides along it: the move's part along the free axis is kept
      // when it is most of the move. Without sliding a robot that drove into a one-cell pocket
      // at a shallow angle could not drive out of it at a shallow angle either, and would be
      // blocked there on every try (RobotMotion.SlidesAlongAWallItGrazesAndStopsAtOneItHits,
      // RobotMotion.DrivesOutOfAOneCellPocketAtAShallowAngle, tests/sim/robot_motion_test.cc).
      if (const auto slid = slide(dx, dy)) {
        state_.v = lin.velocity;
        result.distance += std::hypot(slid->x - state_.x, slid->y - state_.y);
        state_.x = slid->x;
        state_.y = slid->y;
        cell_ = slid->cell;
        continue;
      }
      result.blocked = true;
      state_.v = 0.0;
      blocked_s += h;
      // Stop against the obstacle, a hair inside the own cell, rather than a sub-step short of
      // it: pushing on then blocks at once instead of creeping closer step after step.
      const double t = exit_fraction(cell_, state_.x, state_.y, dx, dy, geometry_.resolution());
      const double ex = state_.x + t * dx;
      const double ey = state_.y + t * dy;
      if (geometry_.try_index_of(ex, ey) == std::optional<map::CellIndex>(cell_)) {
        result.distance += t * std::abs(lin.integral);
        state_.x = ex;
        state_.y = ey;
      }
      continue;
    }
    state_.v = lin.velocity;
    result.distance += std::abs(lin.integral);  // along the arc
    state_.x = nx;
    state_.y = ny;
    cell_ = *next;
  }
  settle_on_terrain();

  distance_ += result.distance;
  if (result.blocked) {
    blocked_run_s_ += blocked_s;
    blocked_total_s_ += blocked_s;
  } else {
    blocked_run_s_ = 0.0;
  }
  if (std::hypot(state_.x - anchor_x_, state_.y - anchor_y_) >= kProgressDistance) {
    anchor_x_ = state_.x;
    anchor_y_ = state_.y;
    stalled_s_ = 0.0;
  } else if (target_v != 0.0) {
    stalled_s_ += dt;
  }
  return result;
}

}  // namespace burrow::sim
