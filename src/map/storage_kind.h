#pragma once

// Choosing a storage by name at run time (CLI options, benchmarks) while the algorithms stay
// templates: with_storage() builds the storage and calls a generic callable with it.

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

#include "map/cached_quadtree.h"
#include "map/dense_grid.h"
#include "map/quadtree.h"
#include "map/tiled_tree.h"

namespace burrow::map {

enum class StorageKind { kGrid, kQuadtree, kCachedQuadtree, kTiled, kTiledQuantised };

inline constexpr std::array<std::string_view, 5> kStorageNames = {
    "grid", "quadtree", "cached_quadtree", "tiled", "tiled_quantised"};

// Throws std::invalid_argument for a value outside StorageKind.
inline std::string_view storage_name(StorageKind k) {
  const auto n = static_cast<std::size_t>(k);
  if (n >= kStorageNames.size()) {
    throw std::invalid_argument("storage kind " + std::to_string(static_cast<int>(k)) +
                                " does not exist");
  }
  return kStorageNames[n];
}

// Throws std::invalid_argument naming the accepted values.
inline StorageKind parse_storage_kind(std::string_view name) {
  for (std::size_t k = 0; k < kStorageNames.size(); ++k) {
    if (kStorageNames[k] == name) return static_cast<StorageKind>(k);
  }
  throw std::invalid_argument("unknown storage '" + std::string(name) +
                              "' (expected grid, quadtree, cached_quadtree, tiled or "
                              "tiled_quantised)");
}

// Builds the storage of kind `k` and returns f(storage).
template <class F>
decltype(auto) with_storage(StorageKind k, const MapGeometry& geometry, const WindowConfig& window,
                            F&& f) {
  switch (k) {
    case StorageKind::kGrid: {
      DenseGrid s(geometry, window);
      return f(s);
    }
    case StorageKind::kQuadtree: {
      Quadtree s(geometry, window);
      return f(s);
    }
    case StorageKind::kCachedQuadtree: {
      CachedQuadtree s(geometry, window);
      return f(s);
    }
    case StorageKind::kTiled: {
      TiledTree s(geometry, window);
      return f(s);
    }
    case StorageKind::kTiledQuantised: {
      TiledTree s(geometry, window, TiledTreeOptions{.quantised = true});
      return f(s);
    }
  }
  throw std::invalid_argument("with_storage: storage kind " + std::to_string(static_cast<int>(k)) +
                              " does not exist");
}

}  // namespace burrow::map
