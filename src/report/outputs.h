#pragma once

// What a mapping run writes, shared by a simulated mission and the offline `burrow map`: the
// map layers (map.npy, map_variance.npy), the picture (map.png), the saved map (map.burrow) and
// the report (report.json, report.html).

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "burrow/explore/stats.h"
#include "burrow/io/map_export.h"
#include "burrow/io/map_file.h"
#include "burrow/map/checksum.h"
#include "burrow/map/geometry.h"
#include "burrow/map/storage.h"

namespace burrow::report {

/// Drawn over the map picture, map coordinates (metres).
struct MapPictureOverlay {
  std::vector<map::Point2> trajectory;  ///< a red line
  std::vector<map::Point2> frontiers;   ///< orange dots
  std::vector<map::Point2> goals;       ///< white dots
};

/// map.npy and map_variance.npy (float32, rows along x, NaN unknown) and map.png (hillshade,
/// at most 2048 pixels a side, magnified up to about 1024 for small maps) of `layers`.
void write_layer_outputs(const io::MapLayers& layers, const std::filesystem::path& out_dir,
                         const MapPictureOverlay& overlay = {});

/// The layers of the whole map and the saved map file map.burrow (any storage, or the
/// map::ElevationMap holding one).
template <class S>
void write_map_outputs(const S& storage, const std::filesystem::path& out_dir,
                       const MapPictureOverlay& overlay = {}) {
  write_layer_outputs(io::extract_layers(storage), out_dir, overlay);
  io::save_map(out_dir / "map.burrow", storage);
}

/// 16 lower-case hex digits.
std::string hex64(std::uint64_t v);
/// What hex64 wrote: 1 to 16 hex digits (either case), nothing else; nothing for other text.
std::optional<std::uint64_t> parse_hex64(std::string_view text);

/// The report's "map" object: known cells, memory, bytes per known cell, content checksum.
template <class S>
nlohmann::json map_summary_json(const S& storage) {
  const map::MemoryUsage mem = storage.memory();
  return {{"known_cells", storage.known_cells()},
          {"memory_bytes", mem.bytes},
          {"bytes_per_known_cell", mem.bytes_per_known_cell()},
          {"checksum", hex64(map::content_checksum(storage))}};
}

/// The report's "steps" object: mean, p95, max and count of every step's time, ms.
nlohmann::json step_timings_json(const explore::StepTimings& timings);

/// report.json, and report.html with out_dir/map.png inlined (when it exists).
void write_report(const std::filesystem::path& out_dir, const nlohmann::json& report);

}  // namespace burrow::report
