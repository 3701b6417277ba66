#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace burrow::sensor {

/// One range scan: points in the sensor frame (metres), as the driver delivers them. Points a
/// driver could not measure may be NaN or infinite; the measurement builder skips and counts them.
/// Vector3f has no alignment requirement, so a plain std::vector is fine.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  double timestamp_s = 0.0;  ///< acquisition time, seconds (any epoch; carried, not interpreted)

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
};

/// Pose of the sensor in the map frame: p_map = pose * p_sensor.
using Pose = Eigen::Isometry3d;

/// Default tolerance for pose_error: max |R^T R - I| entry. Loose enough for a rotation built
/// from a float quaternion (errors around 1e-7), tight enough to catch a scaled or sheared matrix.
inline constexpr double kPoseTolerance = 1e-5;

/// Why `pose` is not a rigid transform, or nothing when it is: every entry finite, bottom row
/// (0, 0, 0, 1), rotation orthonormal within `tolerance` and proper (determinant +1, not a
/// reflection).
std::optional<std::string> pose_error(const Pose& pose, double tolerance = kPoseTolerance);

inline bool is_valid_pose(const Pose& pose, double tolerance = kPoseTolerance) {
  return !pose_error(pose, tolerance).has_value();
}

}  // namespace burrow::sensor
