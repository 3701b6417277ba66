#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace burrow::sensor {

/// How a spinning lidar's scan orders its points, when its producer knows: an organised scan
/// holds every beam of every firing (a beam without a return kept, as a NaN point or one beyond
/// the maximum range), so a point's index gives its firing. For test (d) of the measurement
/// builder a firing is a column (sensor::FreeSpaceBelowTest), found without an angle.
struct ScanLayout {
  /// The order of the points.
  enum class Order : std::uint8_t {
    /// A firing's beams one after another: beam b of firing f is point f * beams + b.
    kFiringMajor,
    /// A ring after another, as in an organised PointCloud2 of height = rings: beam b of firing
    /// f is point b * firings + f.
    kRingMajor,
  };
  /// Points per firing (the lidar's rings); 0: not organised, the points in any order.
  std::uint32_t beams = 0;
  Order order = Order::kFiringMajor;

  bool organised() const { return beams > 0; }
  friend bool operator==(const ScanLayout& a, const ScanLayout& b) {
    return a.beams == b.beams && a.order == b.order;
  }
};

/// One range scan: points in the sensor frame (metres), as the driver delivers them. Points a
/// driver could not measure may be NaN or infinite; the measurement builder skips and counts them.
/// Vector3f has no alignment requirement, so a plain std::vector is fine.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  double timestamp_s = 0.0;  ///< acquisition time, seconds (any epoch; carried, not interpreted)
  /// The scan's order when it is an organised lidar scan (its size a multiple of layout.beams);
  /// default: not organised.
  ScanLayout layout{};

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
