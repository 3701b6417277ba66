#include "burrow/recording/depth_images.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "burrow/io/npy.h"
#include "burrow/recording/text_scan.h"

namespace burrow::recording {
namespace {

// Exactly `count` finite numbers separated by blanks or line breaks.
std::vector<double> read_numbers(std::span<const std::uint8_t> bytes, const std::string& name,
                                 std::size_t count, const char* what) {
  std::vector<double> out;
  detail::LineReader lines(detail::as_text(bytes));
  std::vector<std::string_view> w;
  while (const auto line = lines.next()) {
    detail::split_words(*line, w);
    for (const auto word : w) {
      const auto v = detail::parse_number<double>(word);
      if (!v || !std::isfinite(*v)) {
        throw io::FormatError(name + ": line " + std::to_string(lines.line_number()) + ": '" +
                              std::string(word) + "' is not a finite number");
      }
      if (out.size() == count) {
        throw io::FormatError(name + ": more than " + std::to_string(count) + " numbers (" + what +
                              ")");
      }
      out.push_back(*v);
    }
  }
  if (out.size() != count) {
    throw io::FormatError(name + ": " + std::to_string(out.size()) + " numbers, expected " +
                          std::to_string(count) + " (" + what + ")");
  }
  return out;
}

}  // namespace

PinholeIntrinsics parse_intrinsics(std::span<const std::uint8_t> bytes, const std::string& name) {
  const auto m = read_numbers(bytes, name, 9, "a 3x3 row-major pinhole matrix");
  if (m[3] != 0.0 || m[6] != 0.0 || m[7] != 0.0 || m[8] != 1.0) {
    throw io::FormatError(name + ": not a pinhole matrix (expected [fx s cx; 0 fy cy; 0 0 1])");
  }
  if (!(m[0] > 0.0) || !(m[4] > 0.0)) {
    throw io::FormatError(name + ": focal lengths must be > 0 pixels");
  }
  return {m[0], m[4], m[2], m[5], m[1]};
}

sensor::Pose parse_pose_matrix(std::span<const std::uint8_t> bytes, const std::string& name) {
  const auto m = read_numbers(bytes, name, 16, "a 4x4 row-major camera-to-world matrix");
  sensor::Pose pose;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = m[static_cast<std::size_t>(4 * r + c)];
  }
  if (const auto why = sensor::pose_error(pose, 1e-4)) {
    throw io::FormatError(name + ": not a rigid camera-to-world pose: " + *why);
  }
  pose.linear() = Eigen::Quaterniond(pose.rotation()).normalized().toRotationMatrix();
  return pose;
}

sensor::PointCloud depth_to_cloud(const io::Gray16Image& depth, const PinholeIntrinsics& k,
                                  const DepthConversion& conversion) {
  if (!(conversion.units_per_metre > 0.0) || !std::isfinite(conversion.units_per_metre)) {
    throw std::invalid_argument("depth scale must be a positive number of units per metre");
  }
  if (!(conversion.max_depth_m > 0.0)) throw std::invalid_argument("max depth must be > 0 m");
  if (conversion.stride < 1) throw std::invalid_argument("pixel stride must be >= 1");
  sensor::PointCloud cloud;
  const double scale = 1.0 / conversion.units_per_metre;
  for (int v = 0; v < depth.height; v += conversion.stride) {
    const double yn = (v - k.cy) / k.fy;
    for (int u = 0; u < depth.width; u += conversion.stride) {
      const std::uint16_t sample =
          depth.data[static_cast<std::size_t>(v) * static_cast<std::size_t>(depth.width) +
                     static_cast<std::size_t>(u)];
      if (sample == 0) continue;
      const double z = sample * scale;
      if (z > conversion.max_depth_m) continue;
      const double xn = (u - k.cx - k.skew * yn) / k.fx;
      cloud.points.emplace_back(static_cast<float>(xn * z), static_cast<float>(yn * z),
                                static_cast<float>(z));
    }
  }
  return cloud;
}

}  // namespace burrow::recording
