#include "burrow/sensor/point_cloud.h"

#include <cmath>
#include <sstream>

namespace burrow::sensor {

std::optional<std::string> pose_error(const Pose& pose, double tolerance) {
  const Eigen::Matrix4d& m = pose.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!std::isfinite(m(r, c))) {
        std::ostringstream s;
        s << "pose entry (" << r << ", " << c << ") is not finite (" << m(r, c) << ")";
        return s.str();
      }
    }
  }
  // Isometry3d keeps the full 4x4 matrix, so code that writes matrix() directly can break the
  // affine form; the transform would then not be the one the rotation and translation say.
  const Eigen::RowVector4d bottom = m.row(3);
  if ((bottom - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > tolerance) {
    std::ostringstream s;
    s << "pose bottom row is (" << bottom << "), not (0 0 0 1)";
    return s.str();
  }
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  const double deviation =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(deviation <= tolerance)) {
    std::ostringstream s;
    s << "pose rotation is not orthonormal: max |R^T R - I| = " << deviation << " > tolerance "
      << tolerance;
    return s.str();
  }
  const double det = rotation.determinant();
  if (det < 0.0) {
    std::ostringstream s;
    s << "pose rotation is a reflection (determinant " << det << ")";
    return s.str();
  }
  return std::nullopt;
}

}  // namespace burrow::sensor
