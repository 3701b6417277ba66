#pragma once

// A map built offline from a recorded stream (`burrow map`): every frame of a
// sensor::CloudSource goes through explore::Explorer::integrate, the same mapping a mission
// runs (the window follows the sensor, the cloud is filtered, fused, and the terrain processes
// run over the window), and the run writes the outputs of a mission (report/outputs.h).

#include <cstddef>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "burrow/map/geometry.h"
#include "burrow/map/storage_kind.h"
#include "burrow/robot/explorer_config.h"
#include "burrow/sensor/stamped_cloud.h"

namespace burrow::offline {

struct MapConfig {
  map::StorageKind storage = map::StorageKind::kTiled;
  std::string robot = "wheeled";  ///< a robot::robot_profile name: g_max, radius, mount, sensor
  /// What is set on top of the robot profile (resolution, g_max, radius, noise model, sensor
  /// height, clearance, window, the fusion's conflict rule), as for a mission; the explorer's
  /// options there play no part in the map.
  robot::ExplorerOptions options;
  /// true: a frame whose files are missing or malformed is skipped and counted (with its
  /// message in the report); false: the first one ends the run with its io::FormatError.
  bool skip_bad_frames = false;
};

struct Progress {
  std::size_t frames_done = 0;              ///< read or skipped
  std::optional<std::size_t> frames_total;  ///< when the source knows it
  std::size_t points = 0;                   ///< read so far
  std::size_t known_cells = 0;
};
using ProgressCallback = std::function<void(const Progress&)>;

/// Maps every frame of `source` and writes map.burrow, map.npy, map_variance.npy, map.png,
/// report.json and report.html into out_dir; returns the report. Throws std::invalid_argument
/// for a bad config and io::FormatError for a bad frame (unless skipped).
nlohmann::json build_map(sensor::CloudSource& source, const MapConfig& config,
                         const std::filesystem::path& out_dir,
                         std::optional<std::size_t> frames_total = std::nullopt,
                         const ProgressCallback& progress = {});

}  // namespace burrow::offline
