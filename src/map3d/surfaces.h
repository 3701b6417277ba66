#pragma once

// The ground a robot can stand on, read from a 3D occupancy map: per column of voxels, every
// surface, lowest first. A 2.5D map keeps one surface a cell; a ramp over a drift, or a tunnel
// under another, has two or more in the same column, and each is a place to stand.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "burrow/map3d/tiled_occupancy_map.h"
#include "burrow/map3d/voxel_key.h"

namespace burrow::map3d {

/// The surfaces of a box of voxel columns: for column (x, y), the z keys of its surface voxels in
/// ascending order. A surface voxel is occupied and has at least the clearance of known free
/// voxels right above it (unknown or occupied space within the clearance is no room to stand);
/// a robot standing on it has its feet at the voxel's top face, (z + 1) * resolution.
class SurfaceColumns {
 public:
  SurfaceColumns() = default;

  /// Columns x in [min_x, min_x + cols), y in [min_y, min_y + rows).
  std::int32_t min_x() const { return min_x_; }
  std::int32_t min_y() const { return min_y_; }
  std::int32_t cols() const { return cols_; }
  std::int32_t rows() const { return rows_; }
  bool contains(std::int32_t x, std::int32_t y) const {
    return x >= min_x_ && x - min_x_ < cols_ && y >= min_y_ && y - min_y_ < rows_;
  }
  /// The surfaces of column (x, y), ascending z; empty for a column outside the box.
  std::span<const std::int32_t> at(std::int32_t x, std::int32_t y) const;
  /// All columns' surfaces.
  std::size_t size() const { return z_.size(); }

 private:
  friend SurfaceColumns find_surfaces(const TiledOccupancyMap& map, const VoxelKey& lo,
                                      const VoxelKey& hi, int clearance_voxels);

  std::int32_t min_x_ = 0;
  std::int32_t min_y_ = 0;
  std::int32_t cols_ = 0;
  std::int32_t rows_ = 0;
  std::vector<std::uint32_t> begin_;  ///< per column (row-major in y, then x), then the end
  std::vector<std::int32_t> z_;
};

/// The number of voxels that holds `clearance_m` of free space at `resolution` (rounded up, so
/// that the room is at least the clearance). Throws std::invalid_argument unless both are finite
/// and positive.
int clearance_voxels(double clearance_m, double resolution);

/// The surfaces of the columns of box [lo, hi] (inclusive on each axis): every occupied voxel
/// with z in [lo.z, hi.z] whose next clearance_voxels voxels above (read beyond hi.z where they
/// lie above it) are known and free (map.params().is_occupied false). Reads the map brick by
/// brick: a brick that does not exist is unknown space and costs one step per column.
/// Throws std::invalid_argument for a box with lo above hi on an axis, one outside kKeyLimit
/// (the clearance above it included), or clearance_voxels below 1.
SurfaceColumns find_surfaces(const TiledOccupancyMap& map, const VoxelKey& lo, const VoxelKey& hi,
                             int clearance_voxels);

}  // namespace burrow::map3d
