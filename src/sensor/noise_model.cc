#include "burrow/sensor/noise_model.h"

#include <cmath>
#include <sstream>

namespace burrow::sensor {
namespace {

// Far beyond any real sensor; keeps squared ranges well inside float.
constexpr double kMaxRange = 1e6;

// Checks shared by both models: coefficients finite and non-negative, 0 < min < max <= 1e6 m, and
// a variance that stays a positive finite float over the whole range, so every measurement the
// builder makes passes map::is_valid. The variance grows with range, so checking the two ends
// covers everything in between.
template <class Model>
std::optional<std::string> common_error(const Model& m, std::string_view name, double c0,
                                        std::string_view c0_name, double c1,
                                        std::string_view c1_name) {
  std::ostringstream s;
  if (!(std::isfinite(c0) && c0 >= 0.0)) {
    s << name << " noise model: " << c0_name << " must be finite and >= 0, got " << c0;
    return s.str();
  }
  if (!(std::isfinite(c1) && c1 >= 0.0)) {
    s << name << " noise model: " << c1_name << " must be finite and >= 0, got " << c1;
    return s.str();
  }
  if (!(m.min_range_m > 0.0 && m.min_range_m < m.max_range_m && m.max_range_m <= kMaxRange)) {
    s << name << " noise model: need 0 < min_range_m < max_range_m <= " << kMaxRange << ", got ["
      << m.min_range_m << ", " << m.max_range_m << "]";
    return s.str();
  }
  const auto near_var = static_cast<float>(m.variance(m.min_range_m));
  const auto far_var = static_cast<float>(m.variance(m.max_range_m));
  if (!(near_var > 0.0f)) {
    s << name << " noise model: variance at min range " << m.min_range_m
      << " m is not a positive float (" << m.variance(m.min_range_m) << ")";
    return s.str();
  }
  if (!std::isfinite(far_var)) {
    s << name << " noise model: variance at max range " << m.max_range_m << " m overflows a float ("
      << m.variance(m.max_range_m) << ")";
    return s.str();
  }
  return std::nullopt;
}

}  // namespace

RgbdNoiseModel RgbdNoiseModel::from_stereo(double subpixel_px, double focal_px, double baseline_m) {
  RgbdNoiseModel m;
  m.k_per_m = subpixel_px / (focal_px * baseline_m);
  return m;
}

std::optional<std::string> RgbdNoiseModel::validation_error() const {
  return common_error(*this, "rgbd", sigma0_m, "sigma0_m", k_per_m, "k_per_m");
}

double LidarNoiseModel::sigma(double range_m) const {
  return std::sqrt(variance(range_m));
}

std::optional<std::string> LidarNoiseModel::validation_error() const {
  return common_error(*this, "lidar", sigma_c_m, "sigma_c_m", k, "k");
}

}  // namespace burrow::sensor
