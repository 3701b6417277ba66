#pragma once

#include <algorithm>
#include <cstdint>

#include "burrow/map/geometry.h"

namespace burrow::terrain {

/// Parameters of the terrain processes. The defaults are a hexapod-class robot on the paper's
/// 7.5 cm map.
struct TerrainConfig {
  /// Cell size in metres; must be the resolution of the map the views read.
  double resolution = map::kDefaultResolution;
  /// Equation (3): a known cell is untraversable when the largest height difference to a known
  /// 4-neighbour exceeds g_max (metres per cell). 0.1 m is about the step a small hexapod takes
  /// between neighbouring 7.5 cm cells.
  double g_max = 0.1;
  /// Untraversable cells are grown by this radius (metres): the planner plans for the centre of
  /// the robot body.
  double robot_radius = 0.3;
  /// Cost map (see obstacle_cost): d(n) = cost_weight * max(0, 1 - dist / influence_distance)^2,
  /// where dist is the distance from the cell centre to the nearest untraversable cell centre.
  /// The weight is in metres of path length a step into the cell costs on top of its length;
  /// 0 disables the cost map.
  double cost_weight = 1.0;
  double influence_distance = 1.0;  ///< metres; d(n) = 0 from this distance on
  /// Frontier clusters are split until none has more cells than this (>= 1).
  int cluster_max_size = 20;
  /// 8-connected groups of frontier cells smaller than this are no frontier clusters (>= 1; 1
  /// keeps every group, as the paper does); explore_lite's min_frontier_size is the same rule in
  /// metres (Clustering.ComponentsBelowTheMinimumAreDroppedAndPartsOfLargerOnesKept,
  /// tests/terrain/clustering_test.cc). It drops the gaps of a cell or two a lidar leaves between
  /// its rings, but the far end of a tunnel seen from afar can be such groups alone, and the
  /// tunnel is then never driven to; hence the default (see docs/exploration.md, section
  /// 'The rules').
  int frontier_min_cells = 1;
  /// A* expansion budget per search (the paper's 20 000); 0 means unlimited.
  int max_expansions = 20000;
  /// Beyond the paper (gap_bridging.h, applied by assess_traversability): a run of at most this
  /// many unknown cells along a row or a column, between two known traversable cells whose heights
  /// differ by at most min(bridge_max_rise, g_max per cell step), is traversable. The foot of a
  /// step down lies in the step's shadow: seen from the upper side, a strip of 3-5 cells below the
  /// edge stays unknown, and a planner that crosses no unknown cell never goes down a step it could
  /// take. 0 (the default) leaves unknown cells unknown, as the paper does.
  int bridge_max_gap_cells = 0;
  double bridge_max_rise = 0.25;  ///< metres
};

/// Throws std::invalid_argument naming the offending field when a value is out of range
/// (resolution not finite and positive, negative or non-finite g_max, radius, weight or
/// influence distance or bridge rise, cluster size or frontier min cells < 1, negative budget or
/// bridge gap).
void validate(const TerrainConfig& config);

/// The cost of standing in a cell at `distance_m` metres from the nearest untraversable cell
/// (+inf when there is none): W * max(0, 1 - dist / L)^2 for L > 0, else 0. Non-negative,
/// non-increasing in the distance, zero from L on; at dist = 0 it is W.
inline double obstacle_cost(double distance_m, const TerrainConfig& config) {
  const double w = config.cost_weight;
  const double l = config.influence_distance;
  if (!(w > 0.0 && l > 0.0)) return 0.0;
  const double t = std::max(0.0, 1.0 - distance_m / l);  // +inf distance: t = 0
  return w * t * t;
}

/// The largest squared distance, in cells^2, at which a cell still lies within the robot radius
/// of an untraversable cell: growing marks every known cell with d^2 <= this. The tiny tolerance
/// makes radii that are whole multiples of the resolution behave as written (0.3 m at 7.5 cm is
/// exactly 4 cells) despite rounding in radius / resolution.
inline std::int64_t grow_limit_squared_cells(const TerrainConfig& config) {
  const double t = config.robot_radius / config.resolution;
  return static_cast<std::int64_t>(t * t + 1e-6);
}

}  // namespace burrow::terrain
