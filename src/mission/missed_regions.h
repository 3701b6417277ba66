#pragma once
// Where a mission's coverage was lost: the cells the robot could have reached (the ground
// truth) that the map never saw, grouped into connected regions, largest first. A coverage of
// 0.95 says how much is missing; the regions say where, so a user can look there in map.png.
// And why: a region the sensor measured (its cells in the mission's ObservedArea, measurements
// placed with the true pose) was explored and drawn elsewhere by the localization drift; one it
// never measured was not explored.

#include <cstdint>
#include <functional>
#include <vector>

#include "burrow/map/cell_index.h"
#include "burrow/map/geometry.h"

namespace burrow::mission {

struct MissedRegion {
  std::int64_t cells = 0;
  double area_m2 = 0.0;
  std::int64_t observed_cells = 0;  ///< of `cells`, those `observed` holds
  double observed_area_m2 = 0.0;
  map::Point2 centroid;  ///< mean of the cell centres, metres (the world's frame)
  map::CellIndex min;    ///< bounding box, inclusive
  map::CellIndex max;
};

/// Groups the cells into 8-connected regions. Returns them by cell count, largest first (ties:
/// the region with the smallest cell first), at most max_regions of them (0: all). Duplicate cells
/// count once. `observed` (none: no cell) says which cells the sensor measured.
std::vector<MissedRegion> group_missed_cells(
    std::vector<map::CellIndex> cells, const map::MapGeometry& geometry,
    std::size_t max_regions = 0, const std::function<bool(map::CellIndex)>& observed = {});

}  // namespace burrow::mission
