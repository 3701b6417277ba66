#pragma once

// The poses file of a folder of clouds: one line per cloud,
//   file x y z qx qy qz qw
// `file` relative to the clouds folder (no blanks in it), (x, y, z) the sensor position in the
// map frame (metres) and (qx, qy, qz, qw) its orientation, map <- sensor. Blank lines and lines
// starting with '#' are ignored. The quaternion must be finite and not (near) zero; it is
// normalised. Anything else is rejected with the line number.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "burrow/sensor/point_cloud.h"

namespace burrow::recording {

struct PoseEntry {
  std::string file;
  sensor::Pose pose = sensor::Pose::Identity();  ///< map <- sensor
  std::size_t line = 0;                          ///< 1-based, in the poses file
};

/// Throws io::FormatError starting with `name` and the line number.
std::vector<PoseEntry> parse_poses(std::span<const std::uint8_t> bytes, const std::string& name);

}  // namespace burrow::recording
