#include "burrow/explore/layer_queries.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "burrow/map/polyline.h"

namespace burrow::explore {

bool segment_on_nodes(const terrain::TerrainLayers& layers, const map::MapGeometry& geometry,
                      map::Point2 a, map::Point2 b) {
  return for_each_cell_on_segment(geometry, a, b,
                                  [&](map::CellIndex c) { return is_planning_node(layers, c); });
}

bool segment_passable(const terrain::TerrainLayers& layers, const map::MapGeometry& geometry,
                      map::Point2 a, map::Point2 b) {
  return for_each_cell_on_segment(geometry, a, b, [&](map::CellIndex c) {
    return !layers.contains(c) || layers.grown[layers.offset(c)] != terrain::kUntraversable;
  });
}

std::optional<map::CellIndex> nearest_planning_node(const terrain::TerrainLayers& layers,
                                                    map::CellIndex c, std::int32_t radius_cells) {
  return nearest_planning_node(layers, c, radius_cells, [](map::CellIndex) { return true; });
}

std::optional<map::CellIndex> nearest_planning_node(
    const terrain::TerrainLayers& layers, map::CellIndex c, std::int32_t radius_cells,
    const std::function<bool(map::CellIndex)>& accept) {
  if (is_planning_node(layers, c) && accept(c)) return c;
  const map::CellBox search =
      map::CellBox::around(c, std::max(radius_cells, 0)).intersected(layers.box);
  std::optional<map::CellIndex> best;
  std::int64_t best_d2 = std::int64_t{radius_cells} * radius_cells;
  for (std::int32_t i = search.min.i; i < search.max.i; ++i) {
    for (std::int32_t j = search.min.j; j < search.max.j; ++j) {
      const std::int64_t di = std::int64_t{i} - c.i, dj = std::int64_t{j} - c.j;
      const std::int64_t d2 = di * di + dj * dj;
      // Row-major scan: the first cell at the smallest distance has the lowest offset.
      if (d2 > best_d2 || (best && d2 == best_d2)) continue;
      if (layers.grown[layers.offset({i, j})] != terrain::kTraversable) continue;
      if (!accept(map::CellIndex{i, j})) continue;
      best = map::CellIndex{i, j};
      best_d2 = d2;
    }
  }
  return best;
}

std::vector<map::Point2> simplify_path(const terrain::TerrainLayers& layers,
                                       const map::MapGeometry& geometry,
                                       std::span<const map::CellIndex> cells, double tolerance_m) {
  std::vector<map::Point2> centres;
  centres.reserve(cells.size());
  for (const map::CellIndex c : cells) centres.push_back(geometry.centre_of(c));
  if (cells.size() <= 2 || !(tolerance_m > 0.0)) return centres;

  const std::vector<char> keep =
      map::douglas_peucker(centres, tolerance_m, [&](std::size_t a, std::size_t b) {
        return segment_on_nodes(layers, geometry, centres[a], centres[b]);
      });
  std::vector<map::Point2> out;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (keep[k]) out.push_back(centres[k]);
  }
  return out;
}

std::vector<map::Point2> join_path(const terrain::TerrainLayers& layers,
                                   const map::MapGeometry& geometry,
                                   std::vector<map::Point2> waypoints, map::Point2 robot,
                                   double max_arc_m) {
  if (waypoints.size() < 2) return waypoints;
  // The nearest point over the segments that start within max_arc_m of the path's start (the
  // last one clipped at max_arc_m).
  double best_d = std::hypot(waypoints[0].x - robot.x, waypoints[0].y - robot.y);
  std::size_t best_seg = 0;
  map::Point2 best_p = waypoints[0];
  double arc = 0.0;
  for (std::size_t k = 0; k + 1 < waypoints.size() && arc < max_arc_m; ++k) {
    const map::Point2 a = waypoints[k], b = waypoints[k + 1];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len <= 0.0) continue;
    const double t_max = std::min(1.0, (max_arc_m - arc) / len);
    double t = ((robot.x - a.x) * (b.x - a.x) + (robot.y - a.y) * (b.y - a.y)) / (len * len);
    t = std::clamp(t, 0.0, t_max);
    const map::Point2 p{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
    const double d = std::hypot(p.x - robot.x, p.y - robot.y);
    if (d < best_d - 1e-12) {
      best_d = d;
      best_seg = k;
      best_p = p;
    }
    arc += len;
  }
  if (best_seg == 0 && best_p.x == waypoints[0].x && best_p.y == waypoints[0].y) return waypoints;
  if (!segment_passable(layers, geometry, robot, best_p)) return waypoints;
  std::vector<map::Point2> out;
  out.reserve(waypoints.size() - best_seg);
  out.push_back(best_p);
  for (std::size_t k = best_seg + 1; k < waypoints.size(); ++k) out.push_back(waypoints[k]);
  return out;
}

std::vector<map::Point2> round_corners(const terrain::TerrainLayers& layers,
                                       const map::MapGeometry& geometry,
                                       std::vector<map::Point2> waypoints, double max_cut_m,
                                       int rounds, double min_bend_rad) {
  for (int round = 0; round < rounds && waypoints.size() >= 3; ++round) {
    std::vector<map::Point2> out;
    out.reserve(2 * waypoints.size());
    out.push_back(waypoints.front());
    for (std::size_t k = 1; k + 1 < waypoints.size(); ++k) {
      const map::Point2 a = waypoints[k - 1], p = waypoints[k], b = waypoints[k + 1];
      const double la = distance(a, p), lb = distance(p, b);
      const double in = std::atan2(p.y - a.y, p.x - a.x),
                   out_dir = std::atan2(b.y - p.y, b.x - p.x);
      const double bend = std::fabs(std::remainder(out_dir - in, 2.0 * 3.14159265358979323846));
      if (la < 1e-9 || lb < 1e-9 || bend <= min_bend_rad) {
        out.push_back(p);
        continue;
      }
      // The same cut on both sides splits the bend into two equal halves.
      const double ca = std::min(max_cut_m, 0.25 * std::min(la, lb)), cb = ca;
      const map::Point2 q{p.x + (a.x - p.x) * ca / la, p.y + (a.y - p.y) * ca / la};
      const map::Point2 r{p.x + (b.x - p.x) * cb / lb, p.y + (b.y - p.y) * cb / lb};
      if (segment_on_nodes(layers, geometry, q, r)) {
        out.push_back(q);
        out.push_back(r);
      } else {
        out.push_back(p);
      }
    }
    out.push_back(waypoints.back());
    waypoints = std::move(out);
  }
  return waypoints;
}

}  // namespace burrow::explore
