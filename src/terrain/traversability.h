#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "burrow/map/storage.h"
#include "burrow/terrain/config.h"
#include "burrow/terrain/gap_bridging.h"
#include "burrow/terrain/layers.h"
#include "burrow/terrain/row_window.h"

namespace burrow::terrain {

namespace detail {

/// Equation (3) on one row, a 4-neighbour pair at a time: a pair of known cells is steep when
/// their absolute height difference exceeds g_max (|a - b| and |b - a| are the same number, so
/// each pair is judged once, not from both sides). `h`, `known` and `down_h`, `down_known` are
/// padded rows (index -1 and n valid and unknown), `down` the row below. Fills steep_down[j]
/// (cell j with the cell below) and, with steep_up (the row above's steep_down, or zeros),
/// writes kUnknown for unknown cells, else kUntraversable when any of the cell's four pairs is
/// steep (none without known neighbours). `steep_right` is scratch of n + 1 entries.
/// Differences are taken in double, so they are exact for the stored float heights.
void classify_row(const float* h, const std::uint8_t* known, const float* down_h,
                  const std::uint8_t* down_known, std::int32_t n, double g_max,
                  const std::uint8_t* steep_up, std::uint8_t* steep_down, std::uint8_t* steep_right,
                  std::uint8_t* out);

}  // namespace detail

/// Traversability assessment over view.box(): fills layers.traversable (and sets layers.box).
/// Reads every row of the box once through the view; cells outside the box count as unknown.
/// With config.bridge_max_gap_cells > 0 it also marks bridged gaps kBridged (gap_bridging.h),
/// from the same rows.
template <map::MapView V>
void assess_traversability(const V& view, const TerrainConfig& config, TerrainLayers& layers) {
  const map::CellBox box = view.box();
  detail::require_workable_box(box);
  layers.box = box;
  layers.traversable.resize(layers.cells());
  if (box.empty()) return;
  const std::int32_t rows = layers.rows();
  const std::int32_t cols = layers.cols();
  const auto n = static_cast<std::size_t>(cols);
  // Steep pairs with the row below, for this row and the one above; pairs within a row.
  std::vector<std::uint8_t> scratch(3 * n + 1, 0);
  std::uint8_t* steep_up = scratch.data();
  std::uint8_t* steep_down = steep_up + n;
  std::uint8_t* steep_right = steep_down + n;
  detail::RollingRows<V> window(view);
  std::optional<detail::ColumnGaps> columns;  // bridging on
  if (config.bridge_max_gap_cells > 0) columns.emplace(cols);
  std::uint8_t* t = layers.traversable.data();
  for (std::int32_t r = 0; r < rows; ++r) {
    window.advance(r);
    std::uint8_t* out = t + static_cast<std::size_t>(r) * n;
    detail::classify_row(window.cur().h(), window.cur().known(), window.next().h(),
                         window.next().known(), cols, config.g_max, steep_up, steep_down,
                         steep_right, out);
    std::swap(steep_up, steep_down);
    // Row r's codes are final here (the next row's classification reads heights, not codes),
    // so its gaps, and the column gaps it closes, can be marked at once.
    if (columns) {
      detail::bridge_row(window.cur().h(), window.cur().known(), out, cols, config);
      columns->add_row(r, window.cur().h(), window.cur().known(), t, config);
    }
  }
}

}  // namespace burrow::terrain
