#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "burrow/map3d/occupancy_params.h"
#include "burrow/map3d/voxel_key.h"

namespace burrow::map3d {

/// The reference storage: one float of log-odds per voxel of a fixed box, NaN while unknown.
/// Nothing clever, so that TiledOccupancyMap and BrickWindow are checked against it
/// (tests/map3d/storage_equivalence_test). An update outside the box throws: a reference that
/// dropped voxels silently would hide the errors it is there to find.
class DenseVoxelGrid {
 public:
  /// The box [min, min + size) of voxel keys; size > 0 on each axis.
  DenseVoxelGrid(const OccupancyParams& params, VoxelKey min, VoxelKey size)
      : params_(params), min_(min), size_(size) {
    if (size.x <= 0 || size.y <= 0 || size.z <= 0) {
      throw std::invalid_argument("DenseVoxelGrid: the box must have a positive size");
    }
    if (!in_key_range(min) ||
        !in_key_range({min.x + size.x - 1, min.y + size.y - 1, min.z + size.z - 1})) {
      throw std::invalid_argument("DenseVoxelGrid: the box must lie within kKeyLimit");
    }
    values_.assign(static_cast<std::size_t>(size.x) * static_cast<std::size_t>(size.y) *
                       static_cast<std::size_t>(size.z),
                   std::numeric_limits<float>::quiet_NaN());
  }

  const OccupancyParams& params() const { return params_; }
  VoxelKey min() const { return min_; }
  VoxelKey size() const { return size_; }

  bool contains(const VoxelKey& k) const {
    return k.x >= min_.x && k.y >= min_.y && k.z >= min_.z && k.x - min_.x < size_.x &&
           k.y - min_.y < size_.y && k.z - min_.z < size_.z;
  }

  std::optional<float> get(const VoxelKey& k) const {
    if (!contains(k)) return std::nullopt;
    const float v = values_[index(k)];
    if (std::isnan(v)) return std::nullopt;
    return v;
  }

  /// Adds delta to the voxel's log-odds and clamps (updated_log_odds).
  void update(const VoxelKey& k, float delta) {
    if (!contains(k)) throw std::out_of_range("DenseVoxelGrid::update: voxel outside the box");
    float& v = values_[index(k)];
    if (std::isnan(v)) ++known_;
    v = updated_log_odds(v, delta, params_);
  }

  std::size_t known_voxels() const { return known_; }
  std::size_t memory_bytes() const { return sizeof(*this) + values_.capacity() * sizeof(float); }

  /// f(key, log_odds) for every known voxel, in key order (z, y, x).
  template <class F>
  void for_each_known(F&& f) const {
    std::size_t i = 0;
    for (std::int32_t z = 0; z < size_.z; ++z) {
      for (std::int32_t y = 0; y < size_.y; ++y) {
        for (std::int32_t x = 0; x < size_.x; ++x, ++i) {
          if (!std::isnan(values_[i])) f(VoxelKey{min_.x + x, min_.y + y, min_.z + z}, values_[i]);
        }
      }
    }
  }

 private:
  std::size_t index(const VoxelKey& k) const {
    return (static_cast<std::size_t>(k.z - min_.z) * static_cast<std::size_t>(size_.y) +
            static_cast<std::size_t>(k.y - min_.y)) *
               static_cast<std::size_t>(size_.x) +
           static_cast<std::size_t>(k.x - min_.x);
  }

  OccupancyParams params_;
  VoxelKey min_;
  VoxelKey size_;
  std::vector<float> values_;
  std::size_t known_ = 0;
};

}  // namespace burrow::map3d
