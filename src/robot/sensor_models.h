#pragma once

// What the mapping needs to know about a robot's sensor: how noisy its points are and whether
// the lidar's free-space test applies to its clouds. The same for a simulated sensor and a
// real one of the same spec, so `burrow map`, the ROS node and a mission weigh points alike.

#include <optional>

#include "burrow/robot/robot_profile.h"
#include "burrow/sensor/cloud_to_measurements.h"
#include "burrow/sensor/noise_model.h"

namespace burrow::robot {

/// The sensor's own noise: the sigma the simulator adds (sim::Scanner), and the same range
/// limits. The mapping weighs a robot's points with mapping_noise_model, which adds the pose's
/// part.
sensor::NoiseModel noise_model(const SensorSpec& spec);
/// The noise model the mapping weighs a robot's points with: the sensor's (noise_model) plus the
/// pose's heading uncertainty (RobotProfile::mapping_heading_sigma_rad), which for the lidar
/// adds to its per-metre term: k = hypot(k, sigma_heading). Throws std::invalid_argument for a
/// camera profile with a heading sigma (see RobotProfile) or a negative or non-finite one.
sensor::NoiseModel mapping_noise_model(const RobotProfile& profile);

/// Test (d) of the surface filter for clouds of this sensor: a spinning lidar's firings are
/// vertical planes through it, one column per azimuth step, so the test drops the ceiling points
/// its shallow beams pass under (see sensor::FreeSpaceBelowTest). A camera's columns are not
/// such planes: nothing.
std::optional<sensor::FreeSpaceBelowTest> free_space_test(const SensorSpec& spec);

}  // namespace burrow::robot
