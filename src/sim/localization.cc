#include "sim/localization.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace burrow::sim {
namespace {

void require_non_negative(double value, const char* name) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    throw std::invalid_argument(std::string("localization drift: ") + name +
                                " must be finite and >= 0, got " + std::to_string(value));
  }
}

double yaw_of(const Eigen::Matrix3d& r) {
  return std::atan2(r(1, 0), r(0, 0));
}

// A standard normal from the Box-Muller transform of two 53-bit uniforms. Written out rather
// than std::normal_distribution, whose algorithm differs between standard libraries: the same
// seed gives the same drift everywhere.
double standard_normal(std::mt19937_64& rng) {
  constexpr double kScale = 1.0 / 9007199254740992.0;                   // 2^-53
  const double u1 = (static_cast<double>(rng() >> 11) + 1.0) * kScale;  // (0, 1]
  const double u2 = static_cast<double>(rng() >> 11) * kScale;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// The scale error is drawn from a generator of its own, so that the random walks' draws (and with
// them every track of a drift without a scale error) are those of the seed alone.
double draw_scale(double sd, std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x5ca1e5ca1e5ca1e5ULL);
  return sd * standard_normal(rng);
}

}  // namespace

DriftingLocalization::DriftingLocalization(const LocalizationDrift& drift, std::uint64_t seed,
                                           bool perfect)
    : drift_(drift), perfect_(perfect), rng_(seed) {
  require_non_negative(drift.yaw_scale_sd, "yaw_scale_sd");
  yaw_scale_ = draw_scale(drift.yaw_scale_sd, seed);
  require_non_negative(drift.position_per_m, "position_per_m");
  require_non_negative(drift.yaw_per_rad, "yaw_per_rad");
  require_non_negative(drift.yaw_per_m, "yaw_per_m");
  require_non_negative(drift.height_per_m, "height_per_m");
}

double DriftingLocalization::gaussian() {
  return standard_normal(rng_);
}

sensor::Pose DriftingLocalization::update(const sensor::Pose& true_pose) {
  if (!started_) {
    started_ = true;
    last_true_ = true_pose;
    estimate_ = true_pose;
    return estimate_;
  }
  const double d = (true_pose.translation() - last_true_.translation()).norm();
  const double signed_turn = std::remainder(
      yaw_of(true_pose.linear()) - yaw_of(last_true_.linear()), 2.0 * std::numbers::pi);
  const double turn = std::abs(signed_turn);
  last_true_ = true_pose;
  distance_ += d;
  turned_ += turn;
  net_turn_ += signed_turn;
  if (perfect_) {
    estimate_ = true_pose;
    return estimate_;
  }
  // Independent increments whose variances add up: after D metres and A radians the error has
  // the variances documented on LocalizationDrift, whatever the step sizes.
  const double sd = std::sqrt(d);
  position_error_.x() += drift_.position_per_m * sd * gaussian();
  position_error_.y() += drift_.position_per_m * sd * gaussian();
  position_error_.z() += drift_.height_per_m * sd * gaussian();
  const double yaw_var =
      drift_.yaw_per_rad * drift_.yaw_per_rad * turn + drift_.yaw_per_m * drift_.yaw_per_m * d;
  yaw_error_ += std::sqrt(yaw_var) * gaussian() + yaw_scale_ * signed_turn;

  estimate_ = sensor::Pose::Identity();
  estimate_.translation() = true_pose.translation() + position_error_;
  estimate_.linear() = Eigen::AngleAxisd(yaw_error_, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                       true_pose.linear();
  return estimate_;
}

namespace {

void put_double(std::ostringstream& out, double v) {
  char b[40];
  std::snprintf(b, sizeof b, " %.17g", v);  // 17 digits: every double reads back exactly
  out << b;
}

void put_pose(std::ostringstream& out, const sensor::Pose& p) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) put_double(out, p.matrix()(r, c));
  }
}

void get_pose(std::istringstream& in, sensor::Pose& p) {
  p = sensor::Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) in >> p.matrix()(r, c);
  }
}

}  // namespace

std::string DriftingLocalization::save_state() const {
  std::ostringstream out;
  out << "drift2 " << (started_ ? 1 : 0);
  put_pose(out, last_true_);
  put_pose(out, estimate_);
  for (int k = 0; k < 3; ++k) put_double(out, position_error_[k]);
  put_double(out, yaw_error_);
  put_double(out, distance_);
  put_double(out, turned_);
  put_double(out, net_turn_);
  put_double(out, yaw_scale_);
  out << ' ' << rng_;
  return out.str();
}

void DriftingLocalization::restore_state(const std::string& state) {
  std::istringstream in(state);
  std::string tag;
  int started = 0;
  in >> tag >> started;
  DriftingLocalization s = *this;
  get_pose(in, s.last_true_);
  get_pose(in, s.estimate_);
  for (int k = 0; k < 3; ++k) in >> s.position_error_[k];
  in >> s.yaw_error_ >> s.distance_ >> s.turned_;
  // drift1 (written before the scale error) has neither field: no net turn recorded, and the
  // scale error of this track's seed.
  if (tag == "drift2") in >> s.net_turn_ >> s.yaw_scale_;
  in >> s.rng_;
  if ((tag != "drift1" && tag != "drift2") || !in || (started != 0 && started != 1)) {
    throw std::invalid_argument("localization state is not one save_state() wrote");
  }
  s.started_ = started == 1;
  *this = s;
}

}  // namespace burrow::sim
