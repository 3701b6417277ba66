#pragma once

// The standard synthetic scene of the map benchmarks: a square of ground crossed by a network of
// winding tunnels, rasterised at the map resolution. Deterministic from a seed.

#include <cstdint>
#include <vector>

#include "burrow/map/cell.h"
#include "burrow/map/cell_index.h"
#include "burrow/map/geometry.h"

namespace burrow::sim {

struct TunnelSceneConfig {
  double size_m = 1000.0;           ///< side of the square, metres (cells from 0 to size)
  double tunnel_length_m = 5000.0;  ///< total centreline length
  double min_width_m = 4.0;
  double max_width_m = 6.0;
  double resolution = map::kDefaultResolution;
  std::uint64_t seed = 1;
};

struct TunnelScene {
  map::MapGeometry geometry;
  /// Centrelines, one polyline per tunnel, points about 1 m apart.
  std::vector<std::vector<map::Point2>> tunnels;
  /// Every floor cell once, in the order a robot driving the tunnels one after the other would
  /// first see them, with its value (a smooth floor plus a per-cell offset of up to 1 mm, so
  /// neighbouring cells practically never share a height and index mix-ups show).
  std::vector<map::CellIndex> cells;
  std::vector<map::Cell> values;
  double centreline_length_m = 0.0;
};

TunnelScene make_tunnel_scene(const TunnelSceneConfig& config);

/// The floor height of the scene at a position (without the per-cell offset).
double tunnel_floor_height(double x, double y);

}  // namespace burrow::sim
