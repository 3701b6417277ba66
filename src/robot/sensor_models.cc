#include "burrow/robot/sensor_models.h"

#include <cmath>
#include <stdexcept>

namespace burrow::robot {

sensor::NoiseModel noise_model(const SensorSpec& spec) {
  if (const auto* c = std::get_if<RgbdCameraSpec>(&spec)) {
    sensor::RgbdNoiseModel m;
    m.sigma0_m = c->sigma0_m;
    m.k_per_m = c->k_per_m;
    m.min_range_m = c->min_range_m;
    m.max_range_m = c->max_range_m;
    return m;
  }
  const auto& l = std::get<LidarSpec>(spec);
  sensor::LidarNoiseModel m;
  m.sigma_c_m = l.sigma_m;
  m.k = 0.0;  // the simulated lidar's noise is constant over the range
  m.min_range_m = l.min_range_m;
  m.max_range_m = l.max_range_m;
  return m;
}

sensor::NoiseModel mapping_noise_model(const RobotProfile& profile) {
  const double heading = profile.mapping_heading_sigma_rad;
  if (!(heading >= 0.0) || !std::isfinite(heading)) {
    throw std::invalid_argument("robot profile " + profile.name +
                                ": mapping_heading_sigma_rad must be a finite number >= 0");
  }
  sensor::NoiseModel noise = noise_model(profile.sensor);
  if (heading == 0.0) return noise;
  const sensor::LidarNoiseModel* lidar = noise.lidar();
  if (lidar == nullptr) {
    throw std::invalid_argument("robot profile " + profile.name +
                                ": mapping_heading_sigma_rad is for a lidar; the camera's depth "
                                "noise already grows with the square of the range");
  }
  sensor::LidarNoiseModel m = *lidar;
  m.k = std::hypot(m.k, heading);
  return m;
}

std::optional<sensor::FreeSpaceBelowTest> free_space_test(const SensorSpec& spec) {
  if (const auto* lidar = std::get_if<LidarSpec>(&spec)) {
    return sensor::FreeSpaceBelowTest{.azimuth_columns = lidar->azimuth_steps};
  }
  return std::nullopt;
}

}  // namespace burrow::robot
