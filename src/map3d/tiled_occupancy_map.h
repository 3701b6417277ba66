#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "burrow/map/tile_pool.h"
#include "burrow/map3d/occupancy_params.h"
#include "burrow/map3d/voxel_key.h"

namespace burrow::map3d {

class BrickWindow;

/// burrow's 3D occupancy storage: a shallow tree in the style of OpenVDB, mirroring the 2D
/// map::TiledTree.
///
/// Shape (per axis, all three alike, keys within +-kKeyLimit):
///   voxel (x, y, z) -> brick (x >> 3, ...)       8^3 voxels: 512 floats, NaN while unknown
///   brick           -> inner node (bx >> 3, ...) 8^3 brick slots (64^3 voxels) and a 512-bit
///                                                mask of the slots that hold a brick
///   inner node      -> root: an open-addressing hash table (map::IndexTable) keyed by the inner
///                      node's coordinate, three 21-bit fields in one 64-bit key.
/// Unknown space costs nothing: a brick exists only once one of its voxels was updated, an inner
/// node only once one of its bricks exists. Bricks and inner nodes live in map::ChunkedPool
/// chunks that never move, addressed by dense 32-bit indices, so a brick's address is stable
/// until the map is destroyed: what lets BrickWindow keep raw pointers. Nothing is freed one by
/// one (no operation forgets a voxel), so the pools need no free list.
///
/// Log-odds are floats, updated exactly as OctoMap does (updated_log_odds), so a map is bit for
/// bit DenseVoxelGrid's and OctoMap's (tests/map3d).
///
/// Memory (memory_bytes()): sizeof(*this) plus every heap block as glibc hands it out
/// (map::heap_block_bytes): the root table's slot array at its capacity, the inner-node and brick
/// pool chunks at their capacity (the unused tail of the last chunk included) and their chunk
/// pointer arrays. A full brick is 2048 B (4 B a voxel), an inner node 2112 B.
class TiledOccupancyMap {
 public:
  static constexpr int kInnerShift = 3;  ///< 8^3 bricks an inner node
  static constexpr int kInnerSide = 1 << kInnerShift;
  static constexpr int kInnerSlots = kInnerSide * kInnerSide * kInnerSide;

  struct Brick {
    std::array<float, kBrickVoxels> log_odds;
  };

  explicit TiledOccupancyMap(const OccupancyParams& params = {}) : params_(params) {}

  const OccupancyParams& params() const { return params_; }

  /// The voxel's log-odds, nullopt while unknown (or outside kKeyLimit).
  std::optional<float> get(const VoxelKey& k) const;
  /// Adds delta to the voxel's log-odds and clamps (updated_log_odds); throws std::out_of_range
  /// outside kKeyLimit.
  void update(const VoxelKey& k, float delta);

  std::size_t known_voxels() const { return known_; }
  std::size_t brick_count() const { return bricks_.size(); }
  std::size_t inner_count() const { return inners_.size(); }
  std::size_t memory_bytes() const;

  /// The brick of brick coordinate b (brick_of(key)), nullptr if it does not exist.
  const Brick* find_brick(const VoxelKey& b) const;
  /// f(key, log_odds) for every known voxel (root-table order, then z, y, x in each node).
  template <class F>
  void for_each_known(F&& f) const;
  /// f(brick coordinate, brick) for every brick (root-table order, then z, y, x in each node);
  /// a brick holds at least one known voxel, its unknown ones NaN.
  template <class F>
  void for_each_brick(F&& f) const;

 private:
  friend class BrickWindow;

  // The brick of brick coordinate b, created all unknown if it does not exist; its address stays
  // valid for the map's life. Private, as writes to a brick must go through update_in_brick.
  Brick* ensure_brick(const VoxelKey& b);
  // An update to a voxel of one of this map's bricks: what update() and BrickWindow share, so
  // that both count new voxels and clamp alike.
  void update_in_brick(Brick& brick, int offset, float delta) {
    float& v = brick.log_odds[static_cast<std::size_t>(offset)];
    if (v != v) ++known_;  // NaN: unknown until now
    v = updated_log_odds(v, delta, params_);
  }

  struct Inner {
    std::array<std::uint64_t, kInnerSlots / 64> mask;  ///< bit s: slot s holds a brick
    std::array<std::uint32_t, kInnerSlots> brick;      ///< brick pool index where the bit is set
  };
  static constexpr int kFieldBits = 21;
  static constexpr std::int32_t kFieldBias = std::int32_t{1} << (kFieldBits - 1);

  static std::uint64_t root_key(const VoxelKey& inner) {
    const auto field = [](std::int32_t c) {
      return static_cast<std::uint64_t>(static_cast<std::uint32_t>(c + kFieldBias));
    };
    return field(inner.x) | (field(inner.y) << kFieldBits) | (field(inner.z) << (2 * kFieldBits));
  }
  static VoxelKey inner_of_root_key(std::uint64_t key) {
    const auto field = [&](int i) {
      return static_cast<std::int32_t>((key >> (i * kFieldBits)) & ((1u << kFieldBits) - 1)) -
             kFieldBias;
    };
    return {field(0), field(1), field(2)};
  }
  static int slot_of(const VoxelKey& b) {
    constexpr int m = kInnerSide - 1;
    return (b.x & m) | ((b.y & m) << kInnerShift) | ((b.z & m) << (2 * kInnerShift));
  }

  OccupancyParams params_;
  map::IndexTable root_;
  // Chunks of at most 2^7 bricks (256 KiB) and 2^5 inner nodes (66 KiB): a pool's unused tail
  // is at most one chunk, and with 2 KiB objects bigger chunks would waste a sizeable part of a
  // small map (1024-brick chunks left half of the 10 cm tunnel scan's 4 MiB unused).
  map::ChunkedPool<Inner, 1, 5> inners_;
  map::ChunkedPool<Brick, 3, 7> bricks_;
  std::size_t known_ = 0;
};

template <class F>
void TiledOccupancyMap::for_each_brick(F&& f) const {
  root_.for_each([&](std::uint64_t key, std::uint32_t inner_index) {
    const VoxelKey in = inner_of_root_key(key);
    const Inner& inner = *inners_.get(inner_index);
    for (int w = 0; w < kInnerSlots / 64; ++w) {
      for (std::uint64_t bits = inner.mask[static_cast<std::size_t>(w)]; bits != 0;
           bits &= bits - 1) {
        const int s = w * 64 + std::countr_zero(bits);
        constexpr int m = kInnerSide - 1;
        const VoxelKey b{(in.x << kInnerShift) | (s & m),
                         (in.y << kInnerShift) | ((s >> kInnerShift) & m),
                         (in.z << kInnerShift) | (s >> (2 * kInnerShift))};
        f(b, *bricks_.get(inner.brick[static_cast<std::size_t>(s)]));
      }
    }
  });
}

template <class F>
void TiledOccupancyMap::for_each_known(F&& f) const {
  for_each_brick([&](const VoxelKey& b, const Brick& brick) {
    for (int o = 0; o < kBrickVoxels; ++o) {
      const float v = brick.log_odds[static_cast<std::size_t>(o)];
      if (v != v) continue;
      f(voxel_in_brick(b, o), v);
    }
  });
}

}  // namespace burrow::map3d
