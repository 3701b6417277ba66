#pragma once

// Geometric questions the explorer asks of the terrain layers of its window: which cells a
// straight segment crosses, whether the robot may drive along it, the nearest cell the planner
// can start from, and the shortening of an A* cell path into the waypoints where it bends.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "burrow/map/geometry.h"
#include "burrow/terrain/layers.h"

namespace burrow::explore {

/// Calls visit(cell) for every cell the segment a -> b passes through, in order from a's cell to
/// b's cell, until visit returns false; returns false then, true otherwise. Where the segment goes
/// exactly through a cell corner, both cells beside the corner are visited too (the planner's
/// no-corner-cutting rule), so a straight 8-connected run of cell centres visits exactly what the
/// planner allowed.
template <class Visit>
bool for_each_cell_on_segment(const map::MapGeometry& geometry, map::Point2 a, map::Point2 b,
                              Visit&& visit) {
  const double r = geometry.resolution();
  const double u0 = a.x / r, v0 = a.y / r, u1 = b.x / r, v1 = b.y / r;
  if (!(std::isfinite(u0) && std::isfinite(v0) && std::isfinite(u1) && std::isfinite(v1))) {
    return false;
  }
  map::CellIndex c{static_cast<std::int32_t>(std::floor(u0)),
                   static_cast<std::int32_t>(std::floor(v0))};
  const map::CellIndex end{static_cast<std::int32_t>(std::floor(u1)),
                           static_cast<std::int32_t>(std::floor(v1))};
  const double du = u1 - u0, dv = v1 - v0;
  const std::int32_t si = du > 0 ? 1 : (du < 0 ? -1 : 0);
  const std::int32_t sj = dv > 0 ? 1 : (dv < 0 ? -1 : 0);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double delta_u = si != 0 ? 1.0 / std::fabs(du) : kInf;
  const double delta_v = sj != 0 ? 1.0 / std::fabs(dv) : kInf;
  double t_u = si > 0 ? (std::floor(u0) + 1.0 - u0) * delta_u
                      : (si < 0 ? (u0 - std::floor(u0)) * delta_u : kInf);
  double t_v = sj > 0 ? (std::floor(v0) + 1.0 - v0) * delta_v
                      : (sj < 0 ? (v0 - std::floor(v0)) * delta_v : kInf);
  if (!visit(c)) return false;
  // Each step moves one cell along i or j (or both at a corner): at most this many steps.
  std::int64_t steps =
      std::llabs(std::int64_t{end.i} - c.i) + std::llabs(std::int64_t{end.j} - c.j);
  constexpr double kCornerTolerance = 1e-9;
  while (steps > 0 && !(c == end)) {
    if (std::fabs(t_u - t_v) <= kCornerTolerance && si != 0 && sj != 0) {
      if (!visit(map::CellIndex{c.i + si, c.j}) || !visit(map::CellIndex{c.i, c.j + sj})) {
        return false;
      }
      c = {c.i + si, c.j + sj};
      t_u += delta_u;
      t_v += delta_v;
      steps -= 2;
    } else if (t_u < t_v) {
      c.i += si;
      t_u += delta_u;
      --steps;
    } else {
      c.j += sj;
      t_v += delta_v;
      --steps;
    }
    if (!visit(c)) return false;
  }
  // Rounding can leave the walk a cell short of the end; the end cell is checked regardless.
  return c == end || visit(end);
}

/// A cell the planner can use: inside the layers' box and traversable after growing.
inline bool is_planning_node(const terrain::TerrainLayers& layers, map::CellIndex c) {
  return layers.contains(c) && layers.grown[layers.offset(c)] == terrain::kTraversable;
}

/// Every cell under the segment is a planning node (known, traversable after growing, inside the
/// box).
bool segment_on_nodes(const terrain::TerrainLayers& layers, const map::MapGeometry& geometry,
                      map::Point2 a, map::Point2 b);

/// No cell under the segment is known to be untraversable after growing (unknown cells and cells
/// outside the box pass: for a stretch the robot has just driven, they are the ground under it).
bool segment_passable(const terrain::TerrainLayers& layers, const map::MapGeometry& geometry,
                      map::Point2 a, map::Point2 b);

/// The planning node nearest to `c` (Euclidean distance between cell centres, ties to the lower
/// layer offset) within `radius_cells`; `c` itself when it is a node.
std::optional<map::CellIndex> nearest_planning_node(const terrain::TerrainLayers& layers,
                                                    map::CellIndex c, std::int32_t radius_cells);
/// The same among the planning nodes for which accept(cell) holds.
std::optional<map::CellIndex> nearest_planning_node(
    const terrain::TerrainLayers& layers, map::CellIndex c, std::int32_t radius_cells,
    const std::function<bool(map::CellIndex)>& accept);

/// The waypoints for an A* cell path: the cell centres where the path bends, by Douglas-Peucker
/// with `tolerance_m` (a cell is dropped when it lies within the tolerance of the straight line
/// between the kept cells around it), and only where that straight line lies on planning nodes, so
/// a shortcut never leaves what the planner allowed. The first and last cells are always kept;
/// tolerance 0 keeps every cell.
std::vector<map::Point2> simplify_path(const terrain::TerrainLayers& layers,
                                       const map::MapGeometry& geometry,
                                       std::span<const map::CellIndex> cells, double tolerance_m);

/// Rounds the path's corners for driving at speed: each interior waypoint whose bend exceeds
/// `min_bend_rad` is replaced by two points, on the segments before and after it, a quarter of
/// the shorter one's length away (at most `max_cut_m`), where the straight line between them lies
/// on planning nodes (segment_on_nodes); `rounds` times over (Chaikin's corner cutting). A 90
/// degree corner becomes four bends of about 22 degrees. The first and last waypoints stay.
std::vector<map::Point2> round_corners(const terrain::TerrainLayers& layers,
                                       const map::MapGeometry& geometry,
                                       std::vector<map::Point2> waypoints, double max_cut_m,
                                       int rounds, double min_bend_rad);

/// Where a robot standing at `robot` joins a path that was planned from another cell (its own
/// cell was unknown or inside the grown obstacles, so planning started from a node nearby): the
/// point of the path's first `max_arc_m` metres nearest to the robot, when the straight line to it
/// is passable (segment_passable). The waypoints are returned from that point on (it becomes the
/// first), so a robot whose planning start lies behind it does not drive back to it first. A
/// robot beside the path's first waypoint, or one that cannot join further on, gets the
/// waypoints as they are.
std::vector<map::Point2> join_path(const terrain::TerrainLayers& layers,
                                   const map::MapGeometry& geometry,
                                   std::vector<map::Point2> waypoints, map::Point2 robot,
                                   double max_arc_m);

}  // namespace burrow::explore
