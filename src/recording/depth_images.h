#pragma once

// Depth images as RGB-D datasets store them (the 3DMatch / 7-Scenes layout): 16-bit grey PNG
// depth frames, a 3x3 pinhole intrinsics matrix and per-frame 4x4 camera-to-world poses, and
// their conversion into point clouds in the camera's optical frame (x right, y down, z along
// the optical axis).

#include <cstdint>
#include <span>
#include <string>

#include "burrow/io/png_image.h"
#include "burrow/sensor/point_cloud.h"

namespace burrow::recording {

struct PinholeIntrinsics {
  double fx = 0.0, fy = 0.0;  ///< focal lengths, pixels
  double cx = 0.0, cy = 0.0;  ///< principal point, pixels (pixel (u, v) is column u, row v)
  double skew = 0.0;
};

/// Nine numbers, the row-major matrix [fx s cx; 0 fy cy; 0 0 1], blanks and line breaks between
/// them free. Throws io::FormatError starting with `name` for another count, a non-number, a
/// bottom row other than (0 0 1), a non-zero (2,1) entry or a focal length that is not > 0.
PinholeIntrinsics parse_intrinsics(std::span<const std::uint8_t> bytes, const std::string& name);

/// Sixteen numbers, a row-major 4x4 camera-to-world matrix (metres). The rotation must be
/// orthonormal within 1e-4 (datasets print six digits) and proper; it is re-orthonormalised.
/// Throws io::FormatError starting with `name` otherwise.
sensor::Pose parse_pose_matrix(std::span<const std::uint8_t> bytes, const std::string& name);

struct DepthConversion {
  double units_per_metre = 1000.0;  ///< depth sample value of one metre (millimetres: 1000)
  double max_depth_m = 10.0;        ///< deeper samples are dropped (0 = no return always is)
  int stride = 1;                   ///< every stride-th pixel of every stride-th row
};

/// One point per pixel with a non-zero sample of at most max_depth_m, row by row:
///   z = sample / units_per_metre, y = (v - cy) z / fy, x = (u - cx - skew y / z) z / fx.
/// Throws std::invalid_argument for a scale or depth that is not > 0 or a stride < 1.
sensor::PointCloud depth_to_cloud(const io::Gray16Image& depth, const PinholeIntrinsics& k,
                                  const DepthConversion& conversion = {});

}  // namespace burrow::recording
