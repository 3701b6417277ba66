#pragma once

#include <Eigen/Core>
#include <cmath>
#include <compare>
#include <cstdint>
#include <optional>

#include "burrow/map/checksum.h"

namespace burrow::map3d {

/// Integer coordinates of a voxel: voxel (x, y, z) is the cube
/// [x r, (x + 1) r) x [y r, (y + 1) r) x [z r, (z + 1) r) of resolution r.
/// Every map3d storage accepts |coordinate| < kKeyLimit on each axis, so that a tile coordinate
/// packs into 64 bits (TiledOccupancyMap); at 1 cm that is +-671 km.
struct VoxelKey {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t z = 0;

  friend constexpr bool operator==(const VoxelKey&, const VoxelKey&) = default;
  /// Ordered by z, then y, then x (the storages' memory order).
  friend constexpr std::strong_ordering operator<=>(const VoxelKey& a, const VoxelKey& b) {
    if (a.z != b.z) return a.z <=> b.z;
    if (a.y != b.y) return a.y <=> b.y;
    return a.x <=> b.x;
  }
};

inline constexpr std::int32_t kKeyLimit = std::int32_t{1} << 26;

constexpr bool in_key_range(const VoxelKey& k) {
  return k.x > -kKeyLimit && k.x < kKeyLimit && k.y > -kKeyLimit && k.y < kKeyLimit &&
         k.z > -kKeyLimit && k.z < kKeyLimit;
}

/// The voxel coordinate of a coordinate: floor(coordinate * (1 / resolution)), multiplying by the
/// inverse in double as OctoMap's coordToKey does. For float coordinates that is floor(coordinate
/// / resolution) at the usual resolutions (VoxelKey.RoundsAsOctoMapDoes: a float is never within
/// the double rounding of a non-dyadic boundary); written as OctoMap writes it so that no
/// resolution can make the keys differ. nullopt outside kKeyLimit or not finite.
inline std::optional<std::int32_t> coordinate_key(double coordinate, double inv_resolution) {
  const double scaled = std::floor(inv_resolution * coordinate);
  if (!(scaled > -kKeyLimit && scaled < kKeyLimit)) return std::nullopt;
  return static_cast<std::int32_t>(scaled);
}

inline std::optional<VoxelKey> key_of(const Eigen::Vector3f& p, double inv_resolution) {
  const auto x = coordinate_key(p.x(), inv_resolution);
  const auto y = coordinate_key(p.y(), inv_resolution);
  const auto z = coordinate_key(p.z(), inv_resolution);
  if (!x || !y || !z) return std::nullopt;
  return VoxelKey{*x, *y, *z};
}

/// Centre of voxel k along one axis, as OctoMap's keyToCoord computes it.
inline double key_coordinate(std::int32_t k, double resolution) {
  return (static_cast<double>(k) + 0.5) * resolution;
}

inline Eigen::Vector3d voxel_centre(const VoxelKey& k, double resolution) {
  return {key_coordinate(k.x, resolution), key_coordinate(k.y, resolution),
          key_coordinate(k.z, resolution)};
}

/// Hash of a key (for std::unordered_* in tests and tools).
struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    const std::uint64_t a = static_cast<std::uint32_t>(k.x);
    const std::uint64_t b = static_cast<std::uint32_t>(k.y);
    const std::uint64_t c = static_cast<std::uint32_t>(k.z);
    return static_cast<std::size_t>(map::mix64(map::mix64(a | (b << 32)) ^ c));
  }
};

/// Brick (8 x 8 x 8 voxels) coordinates: the voxel key shifted right by 3 (arithmetic, so it
/// floors for negative keys), and a voxel's offset in its brick, x fastest.
inline constexpr int kBrickShift = 3;
inline constexpr int kBrickSide = 1 << kBrickShift;
inline constexpr int kBrickVoxels = kBrickSide * kBrickSide * kBrickSide;

constexpr VoxelKey brick_of(const VoxelKey& k) {
  return {k.x >> kBrickShift, k.y >> kBrickShift, k.z >> kBrickShift};
}
constexpr int offset_in_brick(const VoxelKey& k) {
  constexpr int m = kBrickSide - 1;
  return (k.x & m) | ((k.y & m) << kBrickShift) | ((k.z & m) << (2 * kBrickShift));
}
/// The voxel at `offset` (offset_in_brick) of brick `b` (brick_of): the inverse of the two.
constexpr VoxelKey voxel_in_brick(const VoxelKey& b, int offset) {
  constexpr int m = kBrickSide - 1;
  return {(b.x << kBrickShift) | (offset & m), (b.y << kBrickShift) | ((offset >> kBrickShift) & m),
          (b.z << kBrickShift) | (offset >> (2 * kBrickShift))};
}
/// Whether brick coordinate b holds voxels within kKeyLimit (the bricks a storage accepts).
constexpr bool brick_in_key_range(const VoxelKey& b) {
  constexpr std::int32_t limit = kKeyLimit >> kBrickShift;
  return b.x >= -limit && b.x < limit && b.y >= -limit && b.y < limit && b.z >= -limit &&
         b.z < limit;
}

}  // namespace burrow::map3d
