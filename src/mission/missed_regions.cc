#include "burrow/mission/missed_regions.h"

#include <algorithm>
#include <tuple>

namespace burrow::mission {

std::vector<MissedRegion> group_missed_cells(std::vector<map::CellIndex> cells,
                                             const map::MapGeometry& geometry,
                                             std::size_t max_regions,
                                             const std::function<bool(map::CellIndex)>& observed) {
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  // Flood fill over the sorted cells: a neighbour is found by binary search, so no dense
  // raster of the (possibly kilometres wide) bounding box is needed.
  std::vector<bool> seen(cells.size(), false);
  auto find = [&](map::CellIndex c) -> std::ptrdiff_t {
    const auto it = std::lower_bound(cells.begin(), cells.end(), c);
    return it != cells.end() && *it == c ? it - cells.begin() : -1;
  };
  struct Found {
    MissedRegion region;
    map::CellIndex first;
  };
  std::vector<Found> found;
  std::vector<std::size_t> stack;
  const double cell_area = geometry.resolution() * geometry.resolution();
  for (std::size_t s = 0; s < cells.size(); ++s) {
    if (seen[s]) continue;
    MissedRegion r;
    r.min = r.max = cells[s];
    double sx = 0.0, sy = 0.0;
    seen[s] = true;
    stack.assign(1, s);
    while (!stack.empty()) {
      const map::CellIndex c = cells[stack.back()];
      stack.pop_back();
      ++r.cells;
      if (observed && observed(c)) ++r.observed_cells;
      const map::Point2 p = geometry.centre_of(c);
      sx += p.x;
      sy += p.y;
      r.min = {std::min(r.min.i, c.i), std::min(r.min.j, c.j)};
      r.max = {std::max(r.max.i, c.i), std::max(r.max.j, c.j)};
      for (std::int32_t di = -1; di <= 1; ++di) {
        for (std::int32_t dj = -1; dj <= 1; ++dj) {
          if (di == 0 && dj == 0) continue;
          const std::ptrdiff_t n = find({c.i + di, c.j + dj});
          if (n < 0 || seen[static_cast<std::size_t>(n)]) continue;
          seen[static_cast<std::size_t>(n)] = true;
          stack.push_back(static_cast<std::size_t>(n));
        }
      }
    }
    r.area_m2 = static_cast<double>(r.cells) * cell_area;
    r.observed_area_m2 = static_cast<double>(r.observed_cells) * cell_area;
    r.centroid = {sx / static_cast<double>(r.cells), sy / static_cast<double>(r.cells)};
    found.push_back({r, cells[s]});  // cells[s] is the region's smallest cell (sorted order)
  }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) {
    return std::tie(b.region.cells, a.first) < std::tie(a.region.cells, b.first);
  });
  if (max_regions > 0 && found.size() > max_regions) found.resize(max_regions);
  std::vector<MissedRegion> out;
  out.reserve(found.size());
  for (const Found& f : found) out.push_back(f.region);
  return out;
}

}  // namespace burrow::mission
