#pragma once

// OctoMap's binary tree file (.bt), as octomap::OcTree::writeBinary writes it, from a 3D map:
// what octovis, octomap_server and MoveIt open.
//
// The file holds the maximum-likelihood map: each known voxel occupied or free (log-odds at or
// above the map's occupancy threshold, OctoMap's isNodeOccupied rule), no log-odds. Reading it,
// OctoMap gives an occupied voxel its clamping maximum and a free one its clamping minimum. The
// tree is pruned as writeBinary prunes it (8 sibling leaves of one state become their parent),
// so the file is the one OctoMap writes for a tree of the same voxels (tests/io).
//
// Layout: the text header
//   # Octomap OcTree binary file
//   # (feel free to add / change comments, but leave the first line as it is!)
//   #
//   id OcTree
//   size N        the tree's node count
//   res R         the resolution, as a C++ stream prints a double (6 significant digits)
//   data
// then the inner nodes depth first from the root, each as two bytes: child i (x + 2 y + 4 z of
// the key's bits at that depth) in bits 2 (i % 4) and 2 (i % 4) + 1 of byte i / 4, the first set
// for a free leaf, the second for an occupied leaf, both for an inner node, none for unknown.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "burrow/map3d/tiled_occupancy_map.h"

namespace burrow::io {

/// OctoMap's tree has 16 levels: a voxel key k is stored as k + 32768, so every known voxel
/// must have each coordinate within [-32768, 32767] (+-1638 m at 5 cm).
inline constexpr std::int32_t kOctomapKeyOffset = 32768;

struct OctomapTree {
  std::string bytes;      ///< the whole .bt file
  std::size_t nodes = 0;  ///< the header's size: inner nodes and leaves, the root included
  std::size_t occupied_leaves = 0;
  std::size_t free_leaves = 0;
};

/// The .bt file of `map`. Throws std::out_of_range naming the first voxel (in key order) that
/// OctoMap's 16-level tree cannot hold. An empty map gives a file of size 0 and no nodes.
OctomapTree octomap_tree(const map3d::TiledOccupancyMap& map);

/// Writes octomap_tree(map) to `path` atomically; returns what it wrote. Throws
/// std::out_of_range as octomap_tree does (nothing is written then), std::runtime_error naming
/// the file when it cannot be written.
OctomapTree export_octomap_bt(const map3d::TiledOccupancyMap& map,
                              const std::filesystem::path& path);

}  // namespace burrow::io
