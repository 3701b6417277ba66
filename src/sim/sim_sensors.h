#pragma once

// The simulated range sensors, ray cast against a World: an RGB-D depth camera (the paper's D435)
// and a spinning 3-D lidar. Clouds are in the sensor frame (x forward, y left, z up) with the range
// noise the matching sensor::NoiseModel describes, so the mapping weighs the points by the noise
// they really carry.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "burrow/robot/robot_profile.h"
#include "burrow/sensor/cloud_to_measurements.h"
#include "burrow/sensor/noise_model.h"
#include "burrow/sensor/point_cloud.h"
#include "burrow/sim/world.h"

namespace burrow::sim {

/// One sensor with its ray directions computed once.
///  - RGB-D: a pinhole pixel grid, columns x rows, pixel centres spread evenly over the image plane
///    that spans the horizontal and vertical field of view, row 0 at the top and column 0 on the
///    left. Noise along the ray: sigma(r) = sigma0 + k r^2.
///  - Lidar: `beams` rings at elevations spread evenly over [-vfov/2, +vfov/2] (both ends
///    included), each sampled at `azimuth_steps` azimuths spread evenly over 360 degrees, starting
///    straight ahead and turning left. Constant noise sigma.
/// A ray returns a point when it hits a surface and its measured (noisy) range lies within
/// [min_range, max_range]. The other rays return nothing, except that a lidar with
/// report_no_returns delivers each ray with no hit or a range beyond max_range as a point
/// kNoReturnRangeM out along it.
inline constexpr double kNoReturnRangeM = 1.0e6;

class Scanner {
 public:
  /// Throws std::invalid_argument for a spec that cannot be sampled (counts < 1, a field of view
  /// outside (0, 180) degrees for the camera or (0, 180] vertically for the lidar, or range and
  /// noise values the matching noise model rejects).
  explicit Scanner(const robot::SensorSpec& spec);

  const robot::SensorSpec& spec() const { return spec_; }
  /// Unit ray directions in the sensor frame, one per pixel or beam and azimuth.
  const std::vector<Eigen::Vector3f>& directions() const { return directions_; }
  std::size_t ray_count() const { return directions_.size(); }
  double rate_hz() const;

  /// One cloud from the sensor at `true_sensor_pose` (sensor frame to map frame), with range noise
  /// drawn from `seed`: the same inputs give the same cloud, bit for bit. A lidar's points come
  /// firing after firing, each firing's beams from the lowest up; when every beam is in the cloud
  /// (no return is reported, and no range fell short of the minimum) the cloud says so in its
  /// layout (sensor::ScanLayout, firing-major).
  sensor::PointCloud scan(const World& world, const sensor::Pose& true_sensor_pose,
                          std::uint64_t seed) const;

 private:
  robot::SensorSpec spec_;
  std::vector<Eigen::Vector3f> directions_;
};

/// A one-off scan (builds the ray directions every call: keep a Scanner for repeated scans).
sensor::PointCloud scan(const World& world, const robot::SensorSpec& spec,
                        const sensor::Pose& true_sensor_pose, std::uint64_t seed);

}  // namespace burrow::sim
