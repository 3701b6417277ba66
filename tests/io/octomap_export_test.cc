// The .bt export against liboctomap itself: the file is the one octomap::OcTree::writeBinary
// writes for a tree holding the same voxels, and OcTree::readBinary reads it back with every
// voxel occupied or free as in the map.

#include "burrow/io/octomap_export.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "../map3d/map3d_test_util.h"
#include "../map3d/octomap_util.h"
#include "burrow/map3d/insert.h"
#include "temp_dir.h"

namespace burrow::io::testing {
namespace {

using map3d::test::octo_key;
static_assert(map3d::test::kOctoOffset == kOctomapKeyOffset);

// OctoMap's own file for the map's voxels (maps of the default sensor model, OctoMap's): each
// set to its log-odds in a tree of the map's resolution, then OcTree::writeBinary (maximum
// likelihood, pruned).
std::string octomaps_file(const map3d::TiledOccupancyMap& map) {
  octomap::OcTree tree(map.params().resolution);
  map.for_each_known(
      [&](const map3d::VoxelKey& k, float v) { tree.setNodeValue(octo_key(k), v, false); });
  std::ostringstream out;
  EXPECT_TRUE(tree.writeBinary(out));
  return out.str();
}

// Every voxel of the map, looked up in OctoMap's reading of the file, has the map's state and
// OctoMap's value for it (the clamping bound of that state).
void expect_read_back(const map3d::TiledOccupancyMap& map, const std::string& bytes) {
  octomap::OcTree tree(0.1);
  std::istringstream in(bytes);
  ASSERT_TRUE(tree.readBinary(in));
  EXPECT_DOUBLE_EQ(tree.getResolution(), map.params().resolution);
  std::size_t checked = 0;
  map.for_each_known([&](const map3d::VoxelKey& k, float v) {
    const octomap::OcTreeNode* node = tree.search(octo_key(k));
    ASSERT_NE(node, nullptr) << k.x << " " << k.y << " " << k.z;
    EXPECT_EQ(tree.isNodeOccupied(node), map.params().is_occupied(v));
    ++checked;
  });
  EXPECT_EQ(checked, map.known_voxels());
  EXPECT_EQ(map3d::test::octo_known_voxels(tree), map.known_voxels());
}

map3d::TiledOccupancyMap scanned_map(double resolution, int clouds) {
  map3d::OccupancyParams params;
  params.resolution = resolution;
  params.max_range = 6.0;
  map3d::TiledOccupancyMap map(params);
  std::mt19937_64 rng(7);
  for (int c = 0; c < clouds; ++c) {
    const Eigen::Vector3f origin(0.3f * static_cast<float>(c), -0.2f, 0.4f);
    map3d::insert_point_cloud(map, origin, map3d::test::random_cloud(rng, 1500, origin, 8.0f),
                              params);
  }
  return map;
}

TEST(OctomapExport, IsTheFileOctoMapWritesForTheSameVoxels) {
  for (const double resolution : {0.05, 0.1}) {
    const map3d::TiledOccupancyMap map = scanned_map(resolution, 2);
    ASSERT_GT(map.known_voxels(), 10000u);
    const OctomapTree tree = octomap_tree(map);
    EXPECT_EQ(tree.bytes, octomaps_file(map)) << resolution;
    EXPECT_GT(tree.occupied_leaves, 0u);
    EXPECT_GT(tree.free_leaves, 0u);
    expect_read_back(map, tree.bytes);
  }
}

TEST(OctomapExport, TheTunnelScanReadsBackVoxelForVoxel) {
  map3d::OccupancyParams params;
  params.resolution = 0.075;
  map3d::TiledOccupancyMap map(params);
  map3d::insert_point_cloud(map, map3d::test::tunnel_origin(), map3d::test::tunnel_cloud(), params);
  const OctomapTree tree = octomap_tree(map);
  EXPECT_EQ(tree.bytes, octomaps_file(map));
  expect_read_back(map, tree.bytes);
  // Pruned: far fewer leaves than voxels.
  EXPECT_LT(tree.occupied_leaves + tree.free_leaves, map.known_voxels());
}

TEST(OctomapExport, EightSiblingsOfOneStateAreOneLeaf) {
  map3d::TiledOccupancyMap map;
  const float miss = map.params().miss;
  for (int i = 0; i < 8; ++i) map.update({i & 1, (i >> 1) & 1, (i >> 2) & 1}, miss);
  const OctomapTree free_octant = octomap_tree(map);
  // The root, 14 inner nodes on the way down, and one free leaf at depth 15.
  EXPECT_EQ(free_octant.nodes, 16u);
  EXPECT_EQ(free_octant.free_leaves, 1u);
  EXPECT_EQ(free_octant.occupied_leaves, 0u);
  EXPECT_EQ(free_octant.bytes, octomaps_file(map));
  // One sibling occupied: eight leaves under an inner node.
  map.update({1, 1, 1}, 3.0f);
  const OctomapTree mixed = octomap_tree(map);
  EXPECT_EQ(mixed.nodes, 16u + 8u);
  EXPECT_EQ(mixed.free_leaves, 7u);
  EXPECT_EQ(mixed.occupied_leaves, 1u);
  EXPECT_EQ(mixed.bytes, octomaps_file(map));
}

TEST(OctomapExport, ALogOddsAtTheThresholdIsOccupiedAsInOctoMap) {
  map3d::TiledOccupancyMap map;
  map.update({3, -4, 5}, 0.0f);  // an unknown voxel starts from 0: exactly the threshold
  ASSERT_TRUE(map.params().is_occupied(*map.get({3, -4, 5})));
  const OctomapTree tree = octomap_tree(map);
  EXPECT_EQ(tree.occupied_leaves, 1u);
  EXPECT_EQ(tree.bytes, octomaps_file(map));
  expect_read_back(map, tree.bytes);
}

TEST(OctomapExport, AnEmptyMapIsAnEmptyTree) {
  const map3d::TiledOccupancyMap map;
  const OctomapTree tree = octomap_tree(map);
  EXPECT_EQ(tree.nodes, 0u);
  EXPECT_EQ(tree.bytes, octomaps_file(map));
  octomap::OcTree read(0.1);
  std::istringstream in(tree.bytes);
  EXPECT_TRUE(read.readBinary(in));
  EXPECT_EQ(read.size(), 0u);
}

TEST(OctomapExport, VoxelsOutsideOctoMapsTreeAreRefusedByName) {
  for (const map3d::VoxelKey outside : {map3d::VoxelKey{32768, 0, 0}, map3d::VoxelKey{0, -32769, 0},
                                        map3d::VoxelKey{0, 0, 100000}}) {
    map3d::TiledOccupancyMap map;
    map.update({32767, -32768, 0}, 1.0f);  // the extremes it holds
    map.update(outside, 1.0f);
    try {
      (void)octomap_tree(map);
      ADD_FAILURE() << "no error";
    } catch (const std::out_of_range& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::to_string(outside.x) + ", " + std::to_string(outside.y) + ", " +
                          std::to_string(outside.z)),
                std::string::npos)
          << what;
    }
  }
  map3d::TiledOccupancyMap edges;
  edges.update({32767, -32768, 0}, 1.0f);
  edges.update({-32768, 32767, -1}, -1.0f);
  const OctomapTree tree = octomap_tree(edges);
  EXPECT_EQ(tree.bytes, octomaps_file(edges));
  expect_read_back(edges, tree.bytes);
}

TEST(OctomapExport, WritesAFileOctoMapOpens) {
  TempDir dir;
  const std::filesystem::path path = dir.path() / "map.bt";
  const map3d::TiledOccupancyMap map = scanned_map(0.1, 1);
  const OctomapTree written = export_octomap_bt(map, path);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, written.bytes);
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(path.string()));
  EXPECT_EQ(tree.size(), written.nodes);
  EXPECT_THROW((void)export_octomap_bt(map, dir.path() / "missing" / "map.bt"), std::runtime_error);
}

}  // namespace
}  // namespace burrow::io::testing
