#pragma once

// The terrain processes treat cells outside their box as unknown. On the robot window that is
// wrong near the border, in three ways: a known traversable cell of the outer ring has an
// "unknown" neighbour outside the box and becomes a frontier; equation (3) misses the height step
// to a neighbour outside the box (the top of a wall whose foot lies outside looks flat); and
// growing misses the untraversable cells outside the box. Together they put false frontiers all
// along the window border (on floor and on wall tops alike), which the robot would chase.
//
// Every one of those effects reaches at most `unreliable_border_cells` cells into the box: a
// cell farther in has its 4-neighbours, the untraversable cells within the robot radius and their
// 4-neighbours all inside the box, so its traversability, growing and frontier status are exactly
// those a run over the whole map would give. The explorer uses frontiers only in that interior
// (and its global memory treats only the interior as seen); frontiers in the ring are dropped and
// come back into the interior as the window moves.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "burrow/map/cell_index.h"
#include "burrow/terrain/config.h"
#include "burrow/terrain/layers.h"

namespace burrow::explore {

/// Width, in cells, of the ring along the box border where the layers may differ from those of
/// a run over the whole map: the growing radius plus one cell for equation (3)'s neighbours.
inline std::int32_t unreliable_border_cells(const terrain::TerrainConfig& config) {
  const double radius_cells = std::sqrt(static_cast<double>(grow_limit_squared_cells(config)));
  return static_cast<std::int32_t>(std::floor(radius_cells + 1e-9)) + 1;
}

/// The box without its outer ring of `margin` cells (empty when nothing is left).
inline map::CellBox interior_of(const map::CellBox& box, std::int32_t margin) {
  const map::CellBox inner{{box.min.i + margin, box.min.j + margin},
                           {box.max.i - margin, box.max.j - margin}};
  return inner.empty() ? map::CellBox{} : inner;
}

/// Clears layers.frontier outside `interior`; returns the number of frontier cells cleared.
inline std::size_t drop_frontiers_outside(terrain::TerrainLayers& layers,
                                          const map::CellBox& interior) {
  std::size_t dropped = 0;
  const map::CellBox& box = layers.box;
  const std::size_t cols = static_cast<std::size_t>(box.cols());
  for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
    std::uint8_t* row = layers.frontier.data() + static_cast<std::size_t>(i - box.min.i) * cols;
    const bool inner_row = i >= interior.min.i && i < interior.max.i;
    const std::int64_t keep_lo = inner_row ? interior.min.j - box.min.j : 0;
    const std::int64_t keep_hi = inner_row ? interior.max.j - box.min.j : 0;
    for (std::size_t k = 0; k < cols; ++k) {
      const auto kk = static_cast<std::int64_t>(k);
      if (row[k] && (kk < keep_lo || kk >= keep_hi)) {
        row[k] = 0;
        ++dropped;
      }
    }
  }
  return dropped;
}

}  // namespace burrow::explore
