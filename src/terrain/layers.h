#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "burrow/map/cell_index.h"

namespace burrow::terrain {

/// Cell classes of the traversability layers (the codes the CLI writes).
inline constexpr std::uint8_t kUntraversable = 0;
inline constexpr std::uint8_t kTraversable = 1;
inline constexpr std::uint8_t kUnknown = 2;
/// Unknown in the map but bridged for planning (gap_bridging.h): growing, the cost map and the
/// planner take it as known and traversable; frontier detection as unknown. Codes below kUnknown
/// are the cells the map knows.
inline constexpr std::uint8_t kBridged = 3;

/// The results of the terrain processes over one box of cells (the robot window, or a whole
/// input grid), each a dense row-major layer: element (i - box.min.i) * cols + (j - box.min.j)
/// is cell (i, j). Every process fills its own layers and checks that the layers it builds on
/// cover the same box.
struct TerrainLayers {
  map::CellBox box;
  /// Equation (3): kUntraversable / kTraversable / kUnknown, and kBridged where bridged.
  std::vector<std::uint8_t> traversable;
  /// kUntraversable / kTraversable / kUnknown after growing by the robot radius (a bridged cell
  /// is grown as a known one).
  std::vector<std::uint8_t> grown;
  std::vector<float> distance;  ///< metres to the nearest untraversable cell centre, +inf if none
  std::vector<float> cost;      ///< d(n) where grown is kTraversable, NaN elsewhere
  std::vector<std::uint8_t> frontier;  ///< 1 for frontier cells, else 0

  std::int32_t rows() const { return static_cast<std::int32_t>(box.rows()); }
  std::int32_t cols() const { return static_cast<std::int32_t>(box.cols()); }
  std::size_t cells() const { return static_cast<std::size_t>(box.cells()); }
  bool contains(map::CellIndex c) const { return box.contains(c); }
  /// Index into the layers of a cell inside the box.
  std::size_t offset(map::CellIndex c) const {
    return static_cast<std::size_t>((std::int64_t{c.i} - box.min.i) * box.cols() +
                                    (std::int64_t{c.j} - box.min.j));
  }
  map::CellIndex cell_at(std::size_t k) const {
    const auto n = static_cast<std::size_t>(box.cols());
    return {box.min.i + static_cast<std::int32_t>(k / n),
            box.min.j + static_cast<std::int32_t>(k % n)};
  }
};

namespace detail {

/// Processes refuse layers that were computed over another box (or not at all).
inline void require_layer(const TerrainLayers& layers, std::size_t layer_size, const char* what) {
  if (layer_size != layers.cells()) {
    throw std::logic_error(std::string("terrain: ") + what +
                           " layer missing or over another box; run the earlier process first");
  }
}

/// A process that reads the map must read it over the box its inputs were computed for.
inline void require_same_box(const TerrainLayers& layers, const map::CellBox& view_box) {
  if (!(layers.box == view_box)) {
    throw std::logic_error("terrain: the view's box differs from the box of the layers");
  }
}

/// Boxes up to 2^31 cells a side and 2^40 cells in all (the layers index with 32-bit rows and
/// columns).
inline void require_workable_box(const map::CellBox& box) {
  if (box.rows() > INT32_MAX || box.cols() > INT32_MAX || box.cells() > (std::int64_t{1} << 40)) {
    throw std::length_error("terrain: box too large for dense layers");
  }
}

}  // namespace detail

}  // namespace burrow::terrain
