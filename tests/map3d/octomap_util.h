#pragma once

// OctoMap's side of the comparisons the map3d tests and benchmarks make: the same cloud as an
// octomap::Pointcloud, voxel keys in OctoMap's key space, and how many voxels an
// octomap::OcTree knows.

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "burrow/map3d/voxel_key.h"

namespace burrow::map3d::test {

/// OctoMap's keys are ours plus 2^15 (its key space is centred on 0), 16 bits an axis.
inline constexpr std::int32_t kOctoOffset = 1 << 15;

inline octomap::OcTreeKey octo_key(const VoxelKey& k) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(k.x + kOctoOffset),
                            static_cast<octomap::key_type>(k.y + kOctoOffset),
                            static_cast<octomap::key_type>(k.z + kOctoOffset));
}
inline VoxelKey our_key(const octomap::OcTreeKey& k) {
  return {static_cast<std::int32_t>(k[0]) - kOctoOffset,
          static_cast<std::int32_t>(k[1]) - kOctoOffset,
          static_cast<std::int32_t>(k[2]) - kOctoOffset};
}

inline octomap::Pointcloud octo_cloud(const std::vector<Eigen::Vector3f>& cloud) {
  octomap::Pointcloud c;
  for (const auto& p : cloud) c.push_back(p.x(), p.y(), p.z());
  return c;
}

/// Voxels known in OctoMap's tree: its leaves, a pruned leaf at depth d standing for 2^(16-d)
/// voxels a side.
inline std::size_t octo_known_voxels(const octomap::OcTree& tree) {
  std::size_t n = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const std::size_t side = std::size_t{1} << (tree.getTreeDepth() - it.getDepth());
    n += side * side * side;
  }
  return n;
}

}  // namespace burrow::map3d::test
