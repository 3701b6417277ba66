#pragma once

// The fusion's defaults, in a header of their own so that the C++17 side of the ROS node reads
// the same values as the library (map/fusion.h).

namespace burrow::map {

/// The conflict rule's default (FusionConfig::conflict_sigmas), everywhere burrow maps: the
/// library, missions, `burrow map` and the ROS node. 0 would be the paper's update alone.
inline constexpr double kDefaultConflictSigmas = 3.0;

}  // namespace burrow::map
