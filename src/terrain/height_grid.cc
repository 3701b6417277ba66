#include "burrow/terrain/height_grid.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace burrow::terrain {

map::CellBox grid_box(std::size_t rows, std::size_t cols) {
  if (rows > static_cast<std::size_t>(INT32_MAX) || cols > static_cast<std::size_t>(INT32_MAX)) {
    throw std::invalid_argument("grid of " + std::to_string(rows) + " x " + std::to_string(cols) +
                                " cells is too large (at most 2^31 - 1 a side)");
  }
  return {{0, 0}, {static_cast<std::int32_t>(rows), static_cast<std::int32_t>(cols)}};
}

map::DenseGrid dense_grid_from_heights(std::span<const double> heights, std::size_t rows,
                                       std::size_t cols, double resolution, float variance) {
  const map::CellBox box = grid_box(rows, cols);
  if (heights.size() != rows * cols) {
    throw std::invalid_argument("height grid has " + std::to_string(heights.size()) +
                                " values for " + std::to_string(rows) + " x " +
                                std::to_string(cols) + " cells");
  }
  map::DenseGrid grid{map::MapGeometry(resolution)};
  if (box.empty()) return grid;
  for (std::size_t k = 0; k < heights.size(); ++k) {
    const double h = heights[k];
    if (std::isnan(h)) continue;
    const map::CellIndex c{static_cast<std::int32_t>(k / cols),
                           static_cast<std::int32_t>(k % cols)};
    if (!std::isfinite(h) || std::fabs(h) > 3.0e38) {
      throw std::invalid_argument("height of cell (" + std::to_string(c.i) + ", " +
                                  std::to_string(c.j) + ") is not finite (use NaN for unknown)");
    }
    grid.set(c, map::Cell{static_cast<float>(h), variance});
  }
  return grid;
}

}  // namespace burrow::terrain
