#include "burrow/map3d/insert.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "burrow/map3d/ray.h"

namespace burrow::map3d {

namespace {

void grow_box(VoxelKey& lo, VoxelKey& hi, const VoxelKey& k) {
  lo = {std::min(lo.x, k.x), std::min(lo.y, k.y), std::min(lo.z, k.z)};
  hi = {std::max(hi.x, k.x), std::max(hi.y, k.y), std::max(hi.z, k.z)};
}

// Two bitmaps (free, occupied) over a box of voxels, x fastest. A ray that rounding carries out
// of the box (the box has a voxel of margin, so in practice none) is kept in `outside`.
class DenseMarks {
 public:
  DenseMarks(VoxelKey lo, VoxelKey size)
      : lo_(lo), size_(size), free_((volume(size) + 63) / 64, 0), occupied_(free_.size(), 0) {}

  static std::size_t volume(VoxelKey size) {
    return static_cast<std::size_t>(size.x) * static_cast<std::size_t>(size.y) *
           static_cast<std::size_t>(size.z);
  }

  void mark_free(const VoxelKey& k) {
    std::size_t i = 0;
    if (index(k, i)) {
      free_[i >> 6] |= std::uint64_t{1} << (i & 63);
    } else {
      outside_.push_back(k);
    }
  }
  void mark_occupied(const VoxelKey& k) {
    std::size_t i = 0;
    index(k, i);  // the box holds every end voxel
    occupied_[i >> 6] |= std::uint64_t{1} << (i & 63);
  }

  void emit(CloudUpdate& out) {
    for (std::size_t w = 0; w < free_.size(); ++w) {
      for (std::uint64_t bits = free_[w] & ~occupied_[w]; bits != 0; bits &= bits - 1) {
        out.free.push_back(key_at(w * 64 + static_cast<std::size_t>(std::countr_zero(bits))));
      }
      for (std::uint64_t bits = occupied_[w]; bits != 0; bits &= bits - 1) {
        out.occupied.push_back(key_at(w * 64 + static_cast<std::size_t>(std::countr_zero(bits))));
      }
    }
    // Outside the box, so none of them is occupied.
    // std:: algorithms, not std::ranges: clang (the fuzz build, which links this module through
    // burrow::io) cannot compile libstdc++ 12's ranges.
    std::sort(outside_.begin(), outside_.end());
    const auto tail = std::unique(outside_.begin(), outside_.end());
    out.free.insert(out.free.end(), outside_.begin(), tail);
  }

 private:
  bool index(const VoxelKey& k, std::size_t& i) const {
    const std::int64_t x = std::int64_t{k.x} - lo_.x;
    const std::int64_t y = std::int64_t{k.y} - lo_.y;
    const std::int64_t z = std::int64_t{k.z} - lo_.z;
    if (x < 0 || y < 0 || z < 0 || x >= size_.x || y >= size_.y || z >= size_.z) return false;
    i = (static_cast<std::size_t>(z) * static_cast<std::size_t>(size_.y) +
         static_cast<std::size_t>(y)) *
            static_cast<std::size_t>(size_.x) +
        static_cast<std::size_t>(x);
    return true;
  }
  VoxelKey key_at(std::size_t i) const {
    const auto sx = static_cast<std::size_t>(size_.x);
    const auto sy = static_cast<std::size_t>(size_.y);
    return {lo_.x + static_cast<std::int32_t>(i % sx),
            lo_.y + static_cast<std::int32_t>((i / sx) % sy),
            lo_.z + static_cast<std::int32_t>(i / (sx * sy))};
  }

  VoxelKey lo_;
  VoxelKey size_;
  std::vector<std::uint64_t> free_;
  std::vector<std::uint64_t> occupied_;
  std::vector<VoxelKey> outside_;
};

// The same sets in hashed 8^3 masks, for clouds whose bounding box is too large for bitmaps.
class BrickMarks {
 public:
  void mark_free(const VoxelKey& k) { mark(k, false); }
  void mark_occupied(const VoxelKey& k) { mark(k, true); }

  void emit(CloudUpdate& out) const {
    for (const auto& [b, i] : index_) {
      const Masks& m = masks_[i];
      for (std::size_t w = 0; w < m.free.size(); ++w) {
        for (std::uint64_t bits = m.free[w] & ~m.occupied[w]; bits != 0; bits &= bits - 1) {
          out.free.push_back(voxel_in_brick(b, static_cast<int>(w * 64) + std::countr_zero(bits)));
        }
        for (std::uint64_t bits = m.occupied[w]; bits != 0; bits &= bits - 1) {
          out.occupied.push_back(
              voxel_in_brick(b, static_cast<int>(w * 64) + std::countr_zero(bits)));
        }
      }
    }
  }

 private:
  struct Masks {
    std::array<std::uint64_t, kBrickVoxels / 64> free{};
    std::array<std::uint64_t, kBrickVoxels / 64> occupied{};
  };
  void mark(const VoxelKey& k, bool occupied) {
    const VoxelKey b = brick_of(k);
    // Consecutive voxels of a ray mostly share a brick: look the table up only on a change.
    if (masks_.empty() || !(b == last_)) {
      const auto [it, inserted] = index_.try_emplace(b, masks_.size());
      if (inserted) masks_.emplace_back();
      last_ = b;
      last_index_ = it->second;
    }
    Masks& m = masks_[last_index_];
    const int o = offset_in_brick(k);
    auto& words = occupied ? m.occupied : m.free;
    words[static_cast<std::size_t>(o >> 6)] |= std::uint64_t{1} << (o & 63);
  }

  std::unordered_map<VoxelKey, std::size_t, VoxelKeyHash> index_;
  std::vector<Masks> masks_;
  VoxelKey last_;
  std::size_t last_index_ = 0;
};

template <class Marks>
void mark_all(Marks& marks, const Eigen::Vector3f& origin, const std::vector<Eigen::Vector3f>& ends,
              const std::vector<VoxelKey>& hits, double resolution, double inv_resolution) {
  for (const VoxelKey& k : hits) marks.mark_occupied(k);
  for (const Eigen::Vector3f& end : ends) {
    for_each_ray_key(origin, end, resolution, inv_resolution,
                     [&](const VoxelKey& k) { marks.mark_free(k); });
  }
}

}  // namespace

InsertStats compute_cloud_update(const Eigen::Vector3f& origin,
                                 std::span<const Eigen::Vector3f> points,
                                 const OccupancyParams& params, CloudUpdate& out,
                                 const CloudUpdateOptions& options) {
  out.free.clear();
  out.occupied.clear();
  InsertStats stats;
  stats.points = points.size();
  const double resolution = params.resolution;
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("compute_cloud_update: the resolution must be positive");
  }
  const double inv_resolution = 1.0 / resolution;
  const auto origin_key = key_of(origin, inv_resolution);
  if (!origin.allFinite() || !origin_key) {
    stats.out_of_range = points.size();
    return stats;
  }

  // The rays' ends (the point, or the point at max_range) and the voxels hit, as OctoMap's
  // computeUpdate computes them: the distance from the float difference's float squared norm.
  std::vector<Eigen::Vector3f> ends;
  std::vector<VoxelKey> hits;
  ends.reserve(points.size());
  hits.reserve(points.size());
  VoxelKey lo = *origin_key;
  VoxelKey hi = *origin_key;
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) {
      ++stats.non_finite;
      continue;
    }
    const float dx = p.x() - origin.x();
    const float dy = p.y() - origin.y();
    const float dz = p.z() - origin.z();
    const double norm = std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
    if (params.max_range < 0.0 || norm <= params.max_range) {
      const auto k = key_of(p, inv_resolution);
      if (!k) {
        ++stats.out_of_range;
        continue;
      }
      ends.push_back(p);
      hits.push_back(*k);
      grow_box(lo, hi, *k);
    } else {
      ++stats.beyond_max_range;
      const float len = static_cast<float>(norm);  // Vector3::normalize() divides by float(norm)
      const float range = static_cast<float>(params.max_range);
      const Eigen::Vector3f end(origin.x() + (dx / len) * range, origin.y() + (dy / len) * range,
                                origin.z() + (dz / len) * range);
      const auto k = key_of(end, inv_resolution);
      if (!k) {
        ++stats.out_of_range;
        continue;
      }
      ends.push_back(end);
      grow_box(lo, hi, *k);
    }
  }

  // One voxel of margin: rounding can carry a ray's walk one voxel past its end's coordinates.
  const VoxelKey box_lo{lo.x - 1, lo.y - 1, lo.z - 1};
  const VoxelKey box_size{hi.x - lo.x + 3, hi.y - lo.y + 3, hi.z - lo.z + 3};
  if (DenseMarks::volume(box_size) <= options.max_dense_voxels) {
    DenseMarks marks(box_lo, box_size);
    mark_all(marks, origin, ends, hits, resolution, inv_resolution);
    marks.emit(out);
  } else {
    BrickMarks marks;
    mark_all(marks, origin, ends, hits, resolution, inv_resolution);
    marks.emit(out);
  }
  stats.free_voxels = out.free.size();
  stats.occupied_voxels = out.occupied.size();
  return stats;
}

}  // namespace burrow::map3d
