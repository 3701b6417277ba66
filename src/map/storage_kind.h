#pragma once

// The storages by name, for choosing one at run time (CLI options, benchmarks); map::ElevationMap
// (map/elevation_map.h) holds the one chosen.

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

namespace burrow::map {

enum class StorageKind { kGrid, kQuadtree, kCachedQuadtree, kTiled, kTiledQuantised };

inline constexpr std::array<std::string_view, 5> kStorageNames = {
    "grid", "quadtree", "cached_quadtree", "tiled", "tiled_quantised"};

/// Throws std::invalid_argument for a value outside StorageKind.
inline std::string_view storage_name(StorageKind k) {
  const auto n = static_cast<std::size_t>(k);
  if (n >= kStorageNames.size()) {
    throw std::invalid_argument("storage kind " + std::to_string(static_cast<int>(k)) +
                                " does not exist");
  }
  return kStorageNames[n];
}

/// Throws std::invalid_argument naming the accepted values.
inline StorageKind parse_storage_kind(std::string_view name) {
  for (std::size_t k = 0; k < kStorageNames.size(); ++k) {
    if (kStorageNames[k] == name) return static_cast<StorageKind>(k);
  }
  throw std::invalid_argument("unknown storage '" + std::string(name) +
                              "' (expected grid, quadtree, cached_quadtree, tiled or "
                              "tiled_quantised)");
}

}  // namespace burrow::map
