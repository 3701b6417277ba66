#include "burrow/map3d/brick_window.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace burrow::map3d {

namespace {
std::int32_t bricks_for(double metres, double brick_m) {
  if (!(metres > 0.0) || !std::isfinite(metres)) {
    throw std::invalid_argument("BrickWindow: the extent must be positive and finite");
  }
  // At most 1024 bricks a side (8192 voxels): bounds the slot array.
  return static_cast<std::int32_t>(std::clamp(std::ceil(metres / brick_m), 1.0, 1024.0));
}
}  // namespace

BrickWindow::BrickWindow(TiledOccupancyMap& map, const Eigen::Vector3d& centre,
                         BrickWindowExtent extent)
    : map_(&map) {
  const double brick_m = map.params().resolution * kBrickSide;
  n_ = {bricks_for(extent.x_m, brick_m), bricks_for(extent.y_m, brick_m),
        bricks_for(extent.z_m, brick_m)};
  lo_ = lowest_brick_for(centre);
  slots_.assign(static_cast<std::size_t>(n_.x) * static_cast<std::size_t>(n_.y) *
                    static_cast<std::size_t>(n_.z),
                nullptr);
}

VoxelKey BrickWindow::lowest_brick_for(const Eigen::Vector3d& centre) const {
  // The centre's brick, clamped so that the whole box stays within kKeyLimit.
  const double inv_brick = 1.0 / (map_->params().resolution * kBrickSide);
  const std::int32_t limit = kKeyLimit >> kBrickShift;
  const auto axis = [&](double c, std::int32_t n) {
    const double b = std::isfinite(c) ? std::floor(c * inv_brick) : 0.0;
    const double lo =
        std::clamp(b - n / 2, static_cast<double>(-limit + 1), static_cast<double>(limit - n));
    return static_cast<std::int32_t>(lo);
  };
  return {axis(centre.x(), n_.x), axis(centre.y(), n_.y), axis(centre.z(), n_.z)};
}

void BrickWindow::recentre(const Eigen::Vector3d& centre) {
  const VoxelKey lo = lowest_brick_for(centre);
  if (lo == lo_) return;
  std::vector<TiledOccupancyMap::Brick*> moved(slots_.size(), nullptr);
  std::size_t i = 0;
  for (std::int32_t z = 0; z < n_.z; ++z) {
    for (std::int32_t y = 0; y < n_.y; ++y) {
      for (std::int32_t x = 0; x < n_.x; ++x, ++i) {
        const VoxelKey b{lo.x + x, lo.y + y, lo.z + z};
        if (contains_brick(b)) moved[i] = slots_[slot_index(b)];
      }
    }
  }
  slots_ = std::move(moved);
  lo_ = lo;
}

std::optional<float> BrickWindow::get(const VoxelKey& k) const {
  const VoxelKey b = brick_of(k);
  if (!contains_brick(b)) return map_->get(k);
  const TiledOccupancyMap::Brick* brick = slots_[slot_index(b)];
  if (brick == nullptr) brick = map_->find_brick(b);
  if (brick == nullptr) return std::nullopt;
  const float v = brick->log_odds[static_cast<std::size_t>(offset_in_brick(k))];
  if (v != v) return std::nullopt;
  return v;
}

}  // namespace burrow::map3d
