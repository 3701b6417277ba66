#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "burrow/map3d/tiled_occupancy_map.h"

namespace burrow::map3d {

/// Size of a BrickWindow, metres (rounded up to whole bricks on each axis).
struct BrickWindowExtent {
  double x_m = 24.0;
  double y_m = 24.0;
  double z_m = 8.0;
};

/// A robot-centric cache over a TiledOccupancyMap (the 3D counterpart of the 2D map's window):
/// a dense 3D array of pointers to the map's bricks covering a box around the sensor, so that a
/// scan's updates index an array instead of hashing the root and walking an inner node per
/// voxel. A slot is nullptr until first used; it then holds the brick's address, which the map
/// keeps stable. Absent bricks are not remembered (the slot stays nullptr), so updates made to the
/// map directly while a window exists never leave the window stale. Outside the box, updates and
/// reads go to the map itself. Updates through the window give exactly the map that the same
/// updates through the map give (BrickWindow.UpdatesGiveTheTreesMap).
///
/// The window refers to the map by address: the map must outlive the window and stay where it is
/// (not be moved from) while the window exists.
///
/// recentre() moves the box when the centre crosses into another brick: slots that stay inside
/// keep their pointers, the rest start empty; O(slots), a few tens of thousands at 5 cm.
class BrickWindow {
 public:
  BrickWindow(TiledOccupancyMap& map, const Eigen::Vector3d& centre, BrickWindowExtent extent = {});
  BrickWindow(const BrickWindow&) = delete;
  BrickWindow& operator=(const BrickWindow&) = delete;

  const OccupancyParams& params() const { return map_->params(); }
  TiledOccupancyMap& map() const { return *map_; }

  void recentre(const Eigen::Vector3d& centre);

  /// Lowest brick coordinate of the box and its size in bricks.
  VoxelKey min_brick() const { return lo_; }
  VoxelKey size_bricks() const { return n_; }
  bool contains_brick(const VoxelKey& b) const {
    return b.x >= lo_.x && b.y >= lo_.y && b.z >= lo_.z && b.x - lo_.x < n_.x &&
           b.y - lo_.y < n_.y && b.z - lo_.z < n_.z;
  }

  std::optional<float> get(const VoxelKey& k) const;

  void update(const VoxelKey& k, float delta) {
    const VoxelKey b = brick_of(k);
    if (!contains_brick(b)) {
      map_->update(k, delta);
      return;
    }
    TiledOccupancyMap::Brick*& slot = slots_[slot_index(b)];
    if (slot == nullptr) slot = map_->ensure_brick(b);
    map_->update_in_brick(*slot, offset_in_brick(k), delta);
  }

  std::size_t memory_bytes() const {
    return sizeof(*this) + slots_.capacity() * sizeof(TiledOccupancyMap::Brick*);
  }

 private:
  std::size_t slot_index(const VoxelKey& b) const {
    return (static_cast<std::size_t>(b.z - lo_.z) * static_cast<std::size_t>(n_.y) +
            static_cast<std::size_t>(b.y - lo_.y)) *
               static_cast<std::size_t>(n_.x) +
           static_cast<std::size_t>(b.x - lo_.x);
  }
  VoxelKey lowest_brick_for(const Eigen::Vector3d& centre) const;

  TiledOccupancyMap* map_;
  VoxelKey n_;
  VoxelKey lo_;
  std::vector<TiledOccupancyMap::Brick*> slots_;
};

}  // namespace burrow::map3d
