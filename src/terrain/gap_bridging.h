#pragma once

// Beyond the paper: narrow strips of unknown cells between known traversable cells count as
// traversable (TerrainConfig::bridge_max_gap_cells). A sensor looking down a step sees the upper
// floor and, beyond the step's shadow, the lower one, but never the strip at the step's foot;
// the paper's planner crosses no unknown cell, so a robot that meets a step from above never
// goes down it, however gentle it is. Bridging reads the heights on both sides of the strip and
// lets it through only when they are close enough for the robot to drive from one to the other.
//
// assess_traversability runs these kernels on each row right after equation (3), from the rows
// it has read anyway. Runs are found from the view's known flags, so a cell bridged along its
// row is still part of the unknown run of its column; cells outside the box count as unknown.
// Growing, the cost map and planning take bridged cells as known and traversable; frontier
// detection takes them as unknown, so the frontier at a step's edge stays until the sensor has
// seen the strip (a bridged region is still unexplored). The map is not changed.

#include <cstdint>
#include <vector>

#include "burrow/terrain/config.h"
#include "burrow/terrain/layers.h"

namespace burrow::terrain {

namespace detail {

/// Whether a gap of `unknown` cells between known traversable cells at heights a and b is
/// bridged: 1 <= unknown <= bridge_max_gap_cells and |a - b| <= min(bridge_max_rise,
/// g_max * (unknown + 1)), the difference taken in double.
bool bridges(float a, float b, std::int32_t unknown, const TerrainConfig& config);

/// Gaps along one row: `h` and `known` the view's row, `traversable` the row's codes from
/// equation (3); unknown cells of bridged gaps become kBridged. Cells beyond the row's ends
/// count as unknown, so a run that reaches an end is not bridged.
void bridge_row(const float* h, const std::uint8_t* known, std::uint8_t* traversable,
                std::int32_t n, const TerrainConfig& config);

/// Gaps along the columns, fed one row at a time from the first: remembers each column's last
/// known cell and, when row r closes a gap of unknown cells below it, writes kBridged into
/// those rows of `traversable` (the whole layer, row-major, n columns).
class ColumnGaps {
 public:
  explicit ColumnGaps(std::int32_t n)
      : last_row_(static_cast<std::size_t>(n), -1),
        last_h_(static_cast<std::size_t>(n), 0.0f),
        last_ok_(static_cast<std::size_t>(n), 0),
        closes_(static_cast<std::size_t>(n), 0) {}
  void add_row(std::int32_t r, const float* h, const std::uint8_t* known, std::uint8_t* traversable,
               const TerrainConfig& config);

 private:
  std::vector<std::int32_t> last_row_;  ///< -1: no known cell yet
  std::vector<float> last_h_;
  std::vector<std::uint8_t> last_ok_;  ///< the last known cell is kTraversable
  std::vector<std::uint8_t> closes_;   ///< scratch: the known cell ends a gap in its column
};

}  // namespace detail

}  // namespace burrow::terrain
