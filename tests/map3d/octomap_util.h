#pragma once

// OctoMap's side of the comparisons the map3d tests and benchmarks make: the same cloud as an
// octomap::Pointcloud, and how many voxels an octomap::OcTree knows.

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace burrow::map3d::test {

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
