#include "burrow/recording/poses_file.h"

#include <cmath>

#include "burrow/io/npy.h"
#include "burrow/recording/text_scan.h"

namespace burrow::recording {

std::vector<PoseEntry> parse_poses(std::span<const std::uint8_t> bytes, const std::string& name) {
  std::vector<PoseEntry> out;
  detail::LineReader lines(detail::as_text(bytes));
  std::vector<std::string_view> w;
  while (const auto line = lines.next()) {
    detail::split_words(*line, w);
    if (w.empty() || w[0].front() == '#') continue;
    const std::string where = name + ": line " + std::to_string(lines.line_number()) + ": ";
    if (w.size() != 8) {
      throw io::FormatError(where + std::to_string(w.size()) +
                            " words, expected 8: file x y z qx qy qz qw");
    }
    double v[7];
    for (std::size_t k = 0; k < 7; ++k) {
      const auto x = detail::parse_number<double>(w[k + 1]);
      if (!x || !std::isfinite(*x)) {
        throw io::FormatError(where + "'" + std::string(w[k + 1]) + "' is not a finite number");
      }
      v[k] = *x;
    }
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // (w, x, y, z)
    const double norm = q.norm();
    // A unit quaternion written with a few digits is within 1e-3 of norm 1; far from it the
    // columns are probably in the wrong order (w first) or the line is not a pose at all, but
    // any clearly non-zero quaternion still names one rotation.
    if (!(norm > 1e-6)) {
      throw io::FormatError(where + "the quaternion (" + std::string(w[4]) + " " +
                            std::string(w[5]) + " " + std::string(w[6]) + " " + std::string(w[7]) +
                            ") is zero and names no rotation");
    }
    q.coeffs() /= norm;
    PoseEntry e;
    e.file = std::string(w[0]);
    e.line = lines.line_number();
    e.pose = sensor::Pose::Identity();
    e.pose.linear() = q.toRotationMatrix();
    e.pose.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace burrow::recording
