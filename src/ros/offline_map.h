#pragma once

// The node's parameters as an explorer configuration, and the offline build of a map from a
// recorded stream with them: the reference the ROS integration test compares the live node
// against (the same clouds through the same explore::integrate_recorded, so the same map).

#include <cstdint>
#include <filesystem>

#include "burrow/explore/config.h"
#include "burrow/map/storage_kind.h"
#include "burrow/ros/node_params.h"
#include "burrow/sensor/stamped_cloud.h"

namespace burrow::ros {

map::StorageKind storage_kind(const NodeParams& p);

/// The explorer configuration for these parameters: a mission's for the robot profile
/// (robot::explorer_config), with gmax, robot_radius, window, local_only, resolution and the
/// control rate applied. Throws std::invalid_argument as validate() does.
explore::ExplorerConfig explorer_config(const NodeParams& p);

struct OfflineMapResult {
  std::int64_t clouds = 0;
  std::int64_t points = 0;
  std::size_t known_cells = 0;
  std::uint64_t checksum = 0;  ///< map::content_checksum
};

/// Maps every cloud of `source` with the storage and configuration `params` name, and saves the
/// map to `map_file` (io::save_map) when it is not empty.
OfflineMapResult build_offline_map(const NodeParams& params, sensor::CloudSource& source,
                                   const std::filesystem::path& map_file = {});

}  // namespace burrow::ros
