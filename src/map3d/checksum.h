#pragma once

#include <bit>
#include <cstdint>

#include "burrow/map/checksum.h"
#include "burrow/map3d/voxel_key.h"

namespace burrow::map3d {

inline std::uint64_t voxel_hash(const VoxelKey& k, float log_odds) {
  const std::uint64_t xy = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.x)) << 32) |
                           static_cast<std::uint32_t>(k.y);
  const std::uint64_t zv = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.z)) << 32) |
                           std::bit_cast<std::uint32_t>(log_odds);
  return map::mix64(map::mix64(xy) ^ (zv + 0x9e3779b97f4a7c15ULL));
}

/// Order-independent digest of a 3D map (every known voxel's key and the exact bits of its
/// log-odds), so storages that iterate in different orders compare by one number, as
/// map::content_checksum does for the elevation map. Storage: anything with
/// for_each_known(f(key, log_odds)).
template <class Storage>
std::uint64_t content_checksum(const Storage& s) {
  std::uint64_t sum = 0;
  std::uint64_t count = 0;
  s.for_each_known([&](const VoxelKey& k, float v) {
    sum += voxel_hash(k, v);
    ++count;
  });
  return map::mix64(sum ^ map::mix64(count));
}

}  // namespace burrow::map3d
