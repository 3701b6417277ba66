#pragma once

// A lower bound on the distance a robot must drive before its sensor has seen a given share of
// the reachable ground: what no exploration strategy can beat, so that a strategy's distance to
// T99 can be read against it.
//
// The relaxation (every step makes the bound smaller, never larger, than the true optimum):
// - The sensor sees a cell only from within `sensor_reach_m` of it along the floor: a sight line
//   runs through the air over the world's floor, so the floor distance between the robot and
//   the cell is at most the line's length, at most the sensor's range. Field of view, minimum
//   range, occlusion by the robot and line of sight inside the floor are ignored.
// - Distances are taken on a raster of coarse cells (8-neighbour steps, corners cut), scaled by
//   cos(22.5 degrees) (an 8-neighbour path is at most 1/cos(22.5 degrees) as long as the straight
//   line it follows) and shortened by two cell diagonals (where in its cell a point lies).
// - Witnesses: a set Q of reachable cells holding more than (1 - coverage) of the reachable
//   cells cannot all stay unseen, so the robot must come within sensor reach of Q: into the set
//   S = {robot positions within reach of Q}. For witnesses Q_1..Q_k, a walk from the start
//   enters every S_i; ordered by first entry, its legs are each at least the distance between
//   the two sets, so the walk is at least as long as the minimum spanning tree over the start
//   and the S_i with those distances. The bound is that tree's length. Witnesses are picked
//   greedily, each as far as possible from the start and the sets before it.
// CoverageBound.NeverAboveTheShortestCoveringWalk (tests/sim/coverage_bound_test.cc) checks
// the bound against the brute-force shortest walk on small rasters.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "burrow/sim/ground_truth.h"

namespace burrow::sim {

/// The world on coarse cells, row-major (index = row * cols + col; row along x, col along y).
struct CoverageRaster {
  int rows = 0;
  int cols = 0;
  double cell_m = 0.6;
  double origin_x = 0.0, origin_y = 0.0;  ///< the corner of cell (0, 0)
  std::vector<std::uint8_t> floor;        ///< the world has floor in the cell (sight lines cross)
  std::vector<std::int64_t> reachable;    ///< reachable fine cells in the cell (0: none)
  std::size_t start = 0;                  ///< the cell of the robot's start

  std::int64_t reachable_cells() const;
};

/// The ground truth's floor and reachable cells on cells of `cells_per_side` x `cells_per_side`
/// of its own. Throws std::invalid_argument when cells_per_side < 1 or the truth has no start.
CoverageRaster coverage_raster(const GroundTruth& truth, int cells_per_side = 8);

struct CoverageBoundConfig {
  double sensor_reach_m = 10.0;  ///< the sensor's range plus its mount's offset from the centre
  double coverage = 0.99;        ///< the share of the reachable cells to be seen, in (0, 1]
  int max_witnesses = 200;
};

struct CoverageBound {
  double distance_m = 0.0;
  std::vector<std::size_t> witnesses;  ///< the raster cell each witness set grew from
};

/// Throws std::invalid_argument for a config out of range or a start that is not reachable.
CoverageBound coverage_distance_bound(const CoverageRaster& raster,
                                      const CoverageBoundConfig& config);

}  // namespace burrow::sim
