#include "explore/layer_queries.h"

#include <algorithm>
#include <utility>

namespace burrow::explore {

namespace {

// Distance from p to the segment a-b.
double distance_to_segment(map::Point2 p, map::Point2 a, map::Point2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

}  // namespace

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

  std::vector<char> keep(cells.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, cells.size() - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b - a < 2) continue;
    std::size_t farthest = a + 1;
    double max_d = -1.0;
    for (std::size_t k = a + 1; k < b; ++k) {
      const double d = distance_to_segment(centres[k], centres[a], centres[b]);
      if (d > max_d) {
        max_d = d;
        farthest = k;
      }
    }
    if (max_d <= tolerance_m && segment_on_nodes(layers, geometry, centres[a], centres[b])) {
      continue;  // the straight line replaces cells a + 1 .. b - 1
    }
    // Too far from the line: split where it is farthest. Close enough but the line leaves the
    // nodes: split in the middle.
    const std::size_t split = max_d > tolerance_m ? farthest : (a + b) / 2;
    keep[split] = 1;
    stack.push_back({a, split});
    stack.push_back({split, b});
  }
  std::vector<map::Point2> out;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (keep[k]) out.push_back(centres[k]);
  }
  return out;
}

}  // namespace burrow::explore
