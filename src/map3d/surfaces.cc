#include "burrow/map3d/surfaces.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace burrow::map3d {

std::span<const std::int32_t> SurfaceColumns::at(std::int32_t x, std::int32_t y) const {
  if (!contains(x, y)) return {};
  const auto column = static_cast<std::size_t>(std::int64_t{y - min_y_} * cols_ + (x - min_x_));
  return std::span<const std::int32_t>(z_).subspan(begin_[column],
                                                   begin_[column + 1] - begin_[column]);
}

int clearance_voxels(double clearance_m, double resolution) {
  if (!(std::isfinite(clearance_m) && clearance_m > 0.0 && std::isfinite(resolution) &&
        resolution > 0.0)) {
    throw std::invalid_argument(
        "clearance_voxels: the clearance and the resolution must be "
        "finite and positive");
  }
  // 1e-9 keeps a clearance of a whole number of voxels from rounding up to one more.
  const double voxels = std::ceil(clearance_m / resolution - 1e-9);
  return static_cast<int>(std::clamp(voxels, 1.0, 1e6));
}

SurfaceColumns find_surfaces(const TiledOccupancyMap& map, const VoxelKey& lo, const VoxelKey& hi,
                             int clearance_voxels) {
  if (clearance_voxels < 1) {
    throw std::invalid_argument("find_surfaces: clearance_voxels must be at least 1");
  }
  if (lo.x > hi.x || lo.y > hi.y || lo.z > hi.z) {
    throw std::invalid_argument("find_surfaces: the box's lower corner lies above its upper one");
  }
  const std::int64_t top = std::int64_t{hi.z} + clearance_voxels;  // the highest voxel read
  if (!in_key_range(lo) || !in_key_range(hi) || top >= kKeyLimit) {
    throw std::invalid_argument(
        "find_surfaces: the box (and the clearance above it) must lie "
        "within kKeyLimit");
  }
  SurfaceColumns s;
  s.min_x_ = lo.x;
  s.min_y_ = lo.y;
  s.cols_ = hi.x - lo.x + 1;
  s.rows_ = hi.y - lo.y + 1;
  const OccupancyParams& params = map.params();

  // Each brick column from the top down, its 64 voxel columns side by side: per voxel column the
  // run of known free voxels right above the voxel being read (capped at the clearance), reset
  // by unknown and occupied voxels; an occupied voxel under a full run is a surface.
  std::vector<std::pair<std::int64_t, std::int32_t>> found;  // (column, z), z descending
  std::array<int, kBrickSide * kBrickSide> run{};
  const std::int32_t bz_top = static_cast<std::int32_t>(top >> kBrickShift);
  const std::int32_t bz_bottom = lo.z >> kBrickShift;
  for (std::int32_t by = lo.y >> kBrickShift; by <= hi.y >> kBrickShift; ++by) {
    for (std::int32_t bx = lo.x >> kBrickShift; bx <= hi.x >> kBrickShift; ++bx) {
      run.fill(0);
      for (std::int32_t bz = bz_top; bz >= bz_bottom; --bz) {
        const TiledOccupancyMap::Brick* brick = map.find_brick({bx, by, bz});
        if (brick == nullptr) {
          run.fill(0);  // unknown space
          continue;
        }
        for (int lz = kBrickSide - 1; lz >= 0; --lz) {
          const std::int32_t z = (bz << kBrickShift) | lz;
          if (z > top) continue;
          const bool may_stand = z >= lo.z && z <= hi.z;
          for (int ly = 0; ly < kBrickSide; ++ly) {
            const std::int32_t y = (by << kBrickShift) | ly;
            for (int lx = 0; lx < kBrickSide; ++lx) {
              const std::int32_t x = (bx << kBrickShift) | lx;
              const int column = lx + kBrickSide * ly;
              const float v =
                  brick->log_odds[static_cast<std::size_t>(offset_in_brick({lx, ly, lz}))];
              int& r = run[static_cast<std::size_t>(column)];
              if (v != v) {  // NaN: unknown
                r = 0;
              } else if (params.is_occupied(v)) {
                if (r >= clearance_voxels && may_stand && x >= lo.x && x <= hi.x && y >= lo.y &&
                    y <= hi.y) {
                  found.emplace_back(std::int64_t{y - lo.y} * s.cols_ + (x - lo.x), z);
                }
                r = 0;
              } else {
                r = std::min(r + 1, clearance_voxels);
              }
            }
          }
        }
      }
    }
  }
  std::sort(found.begin(), found.end());
  const auto columns = static_cast<std::size_t>(std::int64_t{s.cols_} * s.rows_);
  s.begin_.assign(columns + 1, 0);
  s.z_.reserve(found.size());
  std::size_t k = 0;
  for (std::size_t c = 0; c < columns; ++c) {
    s.begin_[c] = static_cast<std::uint32_t>(s.z_.size());
    for (; k < found.size() && found[k].first == static_cast<std::int64_t>(c); ++k) {
      s.z_.push_back(found[k].second);
    }
  }
  s.begin_[columns] = static_cast<std::uint32_t>(s.z_.size());
  return s;
}

}  // namespace burrow::map3d
