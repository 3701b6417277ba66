#pragma once

// Polylines in the map frame: the distance from a point to a segment and the Douglas-Peucker
// reduction the planner's paths (explore::simplify_path) and the soak's tour (sim::Tour) share.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "burrow/map/geometry.h"

namespace burrow::map {

/// The point of the segment a-b closest to p (a when the segment is a point).
inline Point2 closest_point_on_segment(Point2 p, Point2 a, Point2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  if (len2 <= 0.0) return a;
  const double s = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0);
  return {a.x + s * dx, a.y + s * dy};
}

/// Distance from p to the segment a-b (to a when the segment is a point), metres.
inline double distance_to_segment(Point2 p, Point2 a, Point2 b) {
  return distance(p, closest_point_on_segment(p, a, b));
}

/// Douglas-Peucker with a line test: which points of `points` to keep (1) so that every point
/// dropped lies within `tolerance_m` of the kept segment over it and `line_ok(a, b)` holds for
/// every kept segment from point a to point b. A segment within the tolerance that fails the
/// test (a straight line through a narrow spot) is split in the middle; one beyond it where it
/// is farthest from the line. The first and the last point are always kept.
/// PolylineSimplification.* (tests/map/polyline_test.cc) checks it against brute force.
template <class LineOk>
std::vector<char> douglas_peucker(std::span<const Point2> points, double tolerance_m,
                                  LineOk&& line_ok) {
  std::vector<char> keep(points.size(), 0);
  if (points.empty()) return keep;
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> todo{{0, points.size() - 1}};
  while (!todo.empty()) {
    const auto [a, b] = todo.back();
    todo.pop_back();
    if (b < a + 2) continue;
    std::size_t farthest = a + 1;
    double max_d = -1.0;
    for (std::size_t k = a + 1; k < b; ++k) {
      const double d = distance_to_segment(points[k], points[a], points[b]);
      if (d > max_d) {
        max_d = d;
        farthest = k;
      }
    }
    if (max_d <= tolerance_m && line_ok(a, b)) continue;  // the line replaces a + 1 .. b - 1
    const std::size_t split = max_d > tolerance_m ? farthest : a + (b - a) / 2;
    keep[split] = 1;
    todo.emplace_back(a, split);
    todo.emplace_back(split, b);
  }
  return keep;
}

}  // namespace burrow::map
