#pragma once

#include <cstddef>
#include <span>

#include "burrow/map/dense_grid.h"

namespace burrow::terrain {

/// A user's elevation grid (e.g. a DEM) as a map, so that it goes through the same processes as
/// a mapped scene: element [i][j] of the row-major `heights` (rows x cols) becomes cell (i, j)
/// of a DenseGrid with the given resolution and variance; NaN elements stay unknown. Heights are
/// stored as float, as in every map. Throws std::invalid_argument for an infinite height (naming
/// the cell) or when the sizes do not match.
map::DenseGrid dense_grid_from_heights(std::span<const double> heights, std::size_t rows,
                                       std::size_t cols, double resolution, float variance = 1e-4f);

/// The box [0, rows) x [0, cols) of such a grid.
map::CellBox grid_box(std::size_t rows, std::size_t cols);

}  // namespace burrow::terrain
