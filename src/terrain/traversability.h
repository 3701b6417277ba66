#pragma once

#include <cstdint>

#include "map/storage.h"
#include "terrain/config.h"
#include "terrain/layers.h"
#include "terrain/row_window.h"

namespace burrow::terrain {

namespace detail {

// Equation (3) on one row: `up`, `cur` and `down` are padded rows (index -1 and n valid and
// unknown). Writes kUnknown for unknown cells, else kUntraversable when the largest absolute
// height difference to a known 4-neighbour exceeds g_max (0 without known neighbours).
// Differences are taken in double, so they are exact for the stored float heights.
void classify_row(const float* up_h, const std::uint8_t* up_known, const float* h,
                  const std::uint8_t* known, const float* down_h, const std::uint8_t* down_known,
                  std::int32_t n, double g_max, std::uint8_t* out);

}  // namespace detail

// Traversability assessment over view.box(): fills layers.traversable (and sets layers.box).
// Reads every row of the box once through the view; cells outside the box count as unknown.
template <map::MapView V>
void assess_traversability(const V& view, const TerrainConfig& config, TerrainLayers& layers) {
  const map::CellBox box = view.box();
  detail::require_workable_box(box);
  layers.box = box;
  layers.traversable.resize(layers.cells());
  if (box.empty()) return;
  const std::int32_t rows = layers.rows();
  const std::int32_t cols = layers.cols();
  detail::RollingRows<V> window(view);
  for (std::int32_t r = 0; r < rows; ++r) {
    window.advance(r);
    detail::classify_row(window.prev().h(), window.prev().known(), window.cur().h(),
                         window.cur().known(), window.next().h(), window.next().known(), cols,
                         config.g_max,
                         layers.traversable.data() + static_cast<std::size_t>(r) * cols);
  }
}

}  // namespace burrow::terrain
