#include "burrow/map3d/tiled_occupancy_map.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace burrow::map3d {

namespace {
VoxelKey inner_of(const VoxelKey& b) {
  return {b.x >> TiledOccupancyMap::kInnerShift, b.y >> TiledOccupancyMap::kInnerShift,
          b.z >> TiledOccupancyMap::kInnerShift};
}
}  // namespace

const TiledOccupancyMap::Brick* TiledOccupancyMap::find_brick(const VoxelKey& b) const {
  if (!brick_in_key_range(b)) return nullptr;
  const std::uint32_t i = root_.find(root_key(inner_of(b)));
  if (i == map::IndexTable::kAbsent) return nullptr;
  const Inner& inner = *inners_.get(i);
  const int s = slot_of(b);
  if ((inner.mask[static_cast<std::size_t>(s >> 6)] >> (s & 63) & 1u) == 0) return nullptr;
  return bricks_.get(inner.brick[static_cast<std::size_t>(s)]);
}

TiledOccupancyMap::Brick* TiledOccupancyMap::ensure_brick(const VoxelKey& b) {
  if (!brick_in_key_range(b)) {
    throw std::out_of_range("TiledOccupancyMap: voxel key outside kKeyLimit");
  }
  const std::uint64_t rk = root_key(inner_of(b));
  std::uint32_t i = root_.find(rk);
  if (i == map::IndexTable::kAbsent) {
    i = inners_.allocate();  // all zero: an empty mask
    root_.insert(rk, i);
  }
  Inner& inner = *inners_.get(i);
  const int s = slot_of(b);
  std::uint64_t& word = inner.mask[static_cast<std::size_t>(s >> 6)];
  const std::uint64_t bit = std::uint64_t{1} << (s & 63);
  if ((word & bit) == 0) {
    const std::uint32_t bi = bricks_.allocate();
    bricks_.get(bi)->log_odds.fill(std::numeric_limits<float>::quiet_NaN());
    inner.brick[static_cast<std::size_t>(s)] = bi;
    word |= bit;
  }
  return bricks_.get(inner.brick[static_cast<std::size_t>(s)]);
}

std::optional<float> TiledOccupancyMap::get(const VoxelKey& k) const {
  const Brick* brick = find_brick(brick_of(k));
  if (brick == nullptr) return std::nullopt;
  const float v = brick->log_odds[static_cast<std::size_t>(offset_in_brick(k))];
  if (v != v) return std::nullopt;
  return v;
}

void TiledOccupancyMap::update(const VoxelKey& k, float delta) {
  update_in_brick(*ensure_brick(brick_of(k)), offset_in_brick(k), delta);
}

std::size_t TiledOccupancyMap::memory_bytes() const {
  return sizeof(*this) + root_.heap_bytes() + inners_.heap_bytes() + bricks_.heap_bytes();
}

}  // namespace burrow::map3d
