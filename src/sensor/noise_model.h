#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <variant>

namespace burrow::sensor {

/// Structured-light / active-stereo depth camera such as the Intel RealSense D435 (the hexapod's
/// sensor in the paper). The depth error standard deviation grows with the square of the range:
///   sigma(r) = sigma0 + k r^2,   variance(r) = sigma(r)^2.
/// The quadratic term is Intel's published RMS error formula for its stereo cameras,
///   RMS = r^2 * subpixel / (focal_px * baseline),
/// so k = subpixel / (focal_px * baseline) (see from_stereo). For the D435 at 1280 x 720 (87 deg
/// horizontal field of view: focal_px = 640 / tan(43.5 deg) = 674 px), baseline 50 mm and
/// Intel's typical subpixel RMS of 0.08 px, k = 0.08 / (674 * 0.050) = 2.4e-3 m / m^2: 2.4 mm at
/// 1 m, 24 cm at the 10 m far limit. sigma0 = 1 mm covers what the formula leaves out
/// (calibration, quantisation) and keeps the variance positive at short range.
/// The formula is for depth along the optical axis; using the Euclidean range instead is
/// conservative (depth = r cos(angle) <= r inside the field of view).
struct RgbdNoiseModel {
  double sigma0_m = 0.001;    ///< constant term, metres; >= 0
  double k_per_m = 0.0024;    ///< quadratic coefficient, metres of sigma per m^2 of range; >= 0
  double min_range_m = 0.2;   ///< closer points are dropped (D435 minimum depth is ~0.2-0.3 m)
  double max_range_m = 10.0;  ///< farther points are dropped (D435 usable depth ~10 m)

  /// The quadratic coefficient of Intel's RMS formula: k = subpixel / (focal_px * baseline_m).
  /// Other fields keep their defaults.
  static RgbdNoiseModel from_stereo(double subpixel_px, double focal_px, double baseline_m);

  double sigma(double range_m) const { return sigma0_m + k_per_m * range_m * range_m; }
  double variance(double range_m) const {
    const double s = sigma(range_m);
    return s * s;
  }
  /// Why the parameters are unusable, or nothing when they are fine: coefficients must be finite
  /// and >= 0, 0 < min_range_m < max_range_m <= 1e6, and the variance over that range a positive
  /// finite float (so every measurement passes map::is_valid).
  std::optional<std::string> validation_error() const;
};

/// 3D lidar (the wheeled robot's sensor in the paper): a constant ranging noise plus a part
/// proportional to the range (beam divergence, incidence angle):
///   variance(r) = sigma_c^2 + (k r)^2.
/// Defaults: sigma_c = 1.5 cm (the precision class of common 16-64 beam spinning lidars) and
/// k = 1 mm per metre, so sigma goes from 1.5 cm at 0.5 m to 3.4 cm at the 30 m far limit.
struct LidarNoiseModel {
  double sigma_c_m = 0.015;  ///< constant standard deviation, metres; >= 0
  /// Standard deviation per metre of range (dimensionless); >= 0. A mapping that also weighs the
  /// pose's heading uncertainty folds it in here (robot::mapping_noise_model).
  double k = 0.001;
  double min_range_m = 0.5;   ///< closer returns are the robot itself or the near-field blind zone
  double max_range_m = 30.0;  ///< farther returns are too sparse for 7.5 cm cells

  double variance(double range_m) const {
    const double kr = k * range_m;
    return sigma_c_m * sigma_c_m + kr * kr;
  }
  double sigma(double range_m) const;
  std::optional<std::string> validation_error() const;
};

/// Either noise model, as a plain value, so the measurement pipeline needs no template for it.
class NoiseModel {
 public:
  enum class Kind { kRgbd, kLidar };

  NoiseModel() = default;  ///< the RGB-D camera with its defaults
  /// Implicit on purpose: a config can say `noise = LidarNoiseModel{}`.
  NoiseModel(const RgbdNoiseModel& m) : model_(m) {}   // NOLINT(google-explicit-constructor)
  NoiseModel(const LidarNoiseModel& m) : model_(m) {}  // NOLINT(google-explicit-constructor)

  Kind kind() const { return model_.index() == 0 ? Kind::kRgbd : Kind::kLidar; }
  std::string_view name() const { return kind() == Kind::kRgbd ? "rgbd" : "lidar"; }

  /// The model itself, or null when it is the other kind.
  const RgbdNoiseModel* rgbd() const { return std::get_if<RgbdNoiseModel>(&model_); }
  const LidarNoiseModel* lidar() const { return std::get_if<LidarNoiseModel>(&model_); }

  double min_range_m() const {
    return std::visit([](const auto& m) { return m.min_range_m; }, model_);
  }
  double max_range_m() const {
    return std::visit([](const auto& m) { return m.max_range_m; }, model_);
  }
  /// Inclusive range limits.
  bool in_range(double range_m) const {
    return range_m >= min_range_m() && range_m <= max_range_m();
  }
  double sigma(double range_m) const {
    return std::visit([range_m](const auto& m) { return m.sigma(range_m); }, model_);
  }
  double variance(double range_m) const {
    return std::visit([range_m](const auto& m) { return m.variance(range_m); }, model_);
  }
  std::optional<std::string> validation_error() const {
    return std::visit([](const auto& m) { return m.validation_error(); }, model_);
  }

 private:
  std::variant<RgbdNoiseModel, LidarNoiseModel> model_;
};

}  // namespace burrow::sensor
