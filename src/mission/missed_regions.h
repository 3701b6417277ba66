#pragma once
// Where a mission's coverage was lost: the cells the robot could have reached (the ground
// truth) that the map never saw, grouped into connected regions, largest first. A coverage of
// 0.95 says how much is missing; the regions say where, so a user can look there in map.png.

#include <cstdint>
#include <vector>

#include "map/cell_index.h"
#include "map/geometry.h"

namespace burrow::mission {

struct MissedRegion {
  std::int64_t cells = 0;
  double area_m2 = 0.0;
  map::Point2 centroid;  // mean of the cell centres, metres (the world's frame)
  map::CellIndex min;    // bounding box, inclusive
  map::CellIndex max;
};

// Groups the cells into 8-connected regions. Returns them by cell count, largest first (ties:
// the region with the smallest cell first), at most max_regions of them (0: all). Duplicate cells
// count once.
std::vector<MissedRegion> group_missed_cells(std::vector<map::CellIndex> cells,
                                             const map::MapGeometry& geometry,
                                             std::size_t max_regions = 0);

}  // namespace burrow::mission
