// TiledOccupancyMap, BrickWindow and DenseVoxelGrid given the same clouds end with the same map,
// bit for bit; insert_point_cloud's rules (occupied wins, clamping, max range, bad input).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "burrow/map3d/brick_window.h"
#include "burrow/map3d/checksum.h"
#include "burrow/map3d/dense_voxel_grid.h"
#include "burrow/map3d/insert.h"
#include "burrow/map3d/tiled_occupancy_map.h"
#include "map3d_test_util.h"

namespace burrow::map3d {
namespace {

using test::cloud_box;
using test::random_cloud;

// Every known voxel of the reference has the same log-odds bits in the others and the counts
// agree (so nothing else is known there).
template <class A, class B>
void expect_same_map(const A& reference, const B& other) {
  EXPECT_EQ(other.known_voxels(), reference.known_voxels());
  EXPECT_EQ(content_checksum(other), content_checksum(reference));
  std::size_t differing = 0;
  reference.for_each_known([&](const VoxelKey& k, float v) {
    const auto w = other.get(k);
    if (!w || std::bit_cast<std::uint32_t>(*w) != std::bit_cast<std::uint32_t>(v)) ++differing;
  });
  EXPECT_EQ(differing, 0u);
}

struct WindowView {  // for_each_known / known_voxels of the map behind a window
  const BrickWindow& w;
  std::size_t known_voxels() const { return w.map().known_voxels(); }
  std::optional<float> get(const VoxelKey& k) const { return w.get(k); }
  template <class F>
  void for_each_known(F&& f) const {
    w.map().for_each_known(f);
  }
};

TEST(VoxelStorageEquivalence, RandomCloudsGiveTheSameMapInTreeWindowAndDenseGrid) {
  for (const double res : {0.05, 0.1, 0.075}) {
    SCOPED_TRACE(res);
    OccupancyParams params;
    params.resolution = res;
    params.max_range = 3.0;
    std::mt19937_64 rng(21);
    // A path of origins; clouds around each, some points beyond max range.
    std::vector<Eigen::Vector3f> origins;
    std::vector<std::vector<Eigen::Vector3f>> clouds;
    std::vector<Eigen::Vector3f> all;
    for (int c = 0; c < 6; ++c) {
      const Eigen::Vector3f o(-1.5f + 0.7f * static_cast<float>(c),
                              0.3f * static_cast<float>(c % 2), -0.2f);
      origins.push_back(o);
      clouds.push_back(random_cloud(rng, 1500, o, 3.5f));
      all.insert(all.end(), clouds.back().begin(), clouds.back().end());
      all.push_back(o);
    }
    const auto [min, size] = cloud_box(all, origins.front(), res);
    DenseVoxelGrid dense(params, min, size);
    TiledOccupancyMap tree(params);
    TiledOccupancyMap windowed(params);
    // A small window (2 m x 2 m x 1 m), so that many updates fall outside it and it moves.
    BrickWindow window(windowed, origins.front().cast<double>(), {2.0, 2.0, 1.0});
    CloudUpdate scratch;  // the tree's, reused from cloud to cloud
    for (std::size_t c = 0; c < clouds.size(); ++c) {
      window.recentre(origins[c].cast<double>());
      insert_point_cloud(dense, origins[c], clouds[c], params);
      insert_point_cloud(tree, origins[c], clouds[c], params, scratch);
      insert_point_cloud(window, origins[c], clouds[c], params);
    }
    ASSERT_GT(dense.known_voxels(), 10000u);
    expect_same_map(dense, tree);
    expect_same_map(tree, dense);
    expect_same_map(dense, WindowView{window});
    expect_same_map(tree, windowed);
  }
}

TEST(BrickWindow, UpdatesGiveTheTreesMap) {
  // Direct updates, some inside the window and some outside, a recentre between them, and
  // updates to the map itself while the window exists (the window must not go stale).
  OccupancyParams params;
  TiledOccupancyMap a(params);
  TiledOccupancyMap b(params);
  BrickWindow window(b, {0, 0, 0}, {3.2, 3.2, 1.6});
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<std::int32_t> key(-40, 40);
  std::uniform_real_distribution<float> delta(-1.0f, 1.0f);
  for (int n = 0; n < 20000; ++n) {
    const VoxelKey k{key(rng), key(rng), key(rng) / 4};
    const float d = delta(rng);
    a.update(k, d);
    if (n % 7 == 0) {
      b.update(k, d);
    } else {
      window.update(k, d);
    }
    if (n % 5000 == 4999) window.recentre({0.1 * key(rng), 0.1 * key(rng), 0.0});
    ASSERT_EQ(window.get(k), a.get(k));
  }
  expect_same_map(a, b);
}

TEST(CloudUpdate, EveryMarkingModeGivesTheSameSets) {
  OccupancyParams params;
  params.resolution = 0.1;
  params.max_range = 2.5;
  std::mt19937_64 rng(31);
  const Eigen::Vector3f o(0.05f, -0.3f, 0.2f);
  const auto cloud = random_cloud(rng, 3000, o, 3.0f);
  CloudUpdate dense;
  CloudUpdate hashed;
  const InsertStats s1 = compute_cloud_update(o, cloud, params, dense);
  const InsertStats s2 = compute_cloud_update(o, cloud, params, hashed, {.max_dense_voxels = 0});
  EXPECT_GT(s1.beyond_max_range, 0u);
  EXPECT_EQ(s1.free_voxels, s2.free_voxels);
  EXPECT_EQ(s1.occupied_voxels, s2.occupied_voxels);
  for (auto* u : {&dense, &hashed}) {
    std::ranges::sort(u->free);
    std::ranges::sort(u->occupied);
  }
  EXPECT_EQ(dense.free, hashed.free);
  EXPECT_EQ(dense.occupied, hashed.occupied);
  // Each voxel once, and free and occupied disjoint.
  EXPECT_EQ(std::ranges::unique(dense.free).begin(), dense.free.end());
  EXPECT_EQ(std::ranges::unique(dense.occupied).begin(), dense.occupied.end());
  std::vector<VoxelKey> both;
  std::ranges::set_intersection(dense.free, dense.occupied, std::back_inserter(both));
  EXPECT_TRUE(both.empty());
}

TEST(InsertPointCloud, AVoxelHitAndPassedInOneCloudEndsOccupiedCountedOnce) {
  OccupancyParams params;
  params.resolution = 0.1;
  TiledOccupancyMap map(params);
  const Eigen::Vector3f o(0.05f, 0.05f, 0.05f);
  // One ray ends in voxel (5, 0, 0); one passes it on its way to (9, 0, 0); five more end there.
  std::vector<Eigen::Vector3f> cloud = {{0.55f, 0.05f, 0.05f}, {0.95f, 0.05f, 0.05f}};
  for (int i = 0; i < 5; ++i)
    cloud.push_back({0.52f + 0.01f * static_cast<float>(i), 0.05f, 0.05f});
  const InsertStats stats = insert_point_cloud(map, o, cloud, params);
  EXPECT_EQ(stats.occupied_voxels, 2u);
  EXPECT_EQ(stats.free_voxels, 8u);  // 0..4 and 6..8
  EXPECT_EQ(map.get({5, 0, 0}), params.hit);
  EXPECT_EQ(map.get({9, 0, 0}), params.hit);
  EXPECT_EQ(map.get({6, 0, 0}), params.miss);
  EXPECT_EQ(map.get({0, 0, 0}), params.miss);
  EXPECT_EQ(map.get({10, 0, 0}), std::nullopt);
  EXPECT_EQ(map.known_voxels(), 10u);
}

TEST(InsertPointCloud, RepeatedCloudsClampAtTheBounds) {
  OccupancyParams params;
  params.resolution = 0.1;
  std::mt19937_64 rng(41);
  const Eigen::Vector3f o(0.01f, 0.02f, 0.03f);
  const auto cloud = random_cloud(rng, 500, o, 1.5f);
  TiledOccupancyMap map(params);
  CloudUpdate update;
  compute_cloud_update(o, cloud, params, update);
  for (int n = 0; n < 12; ++n) insert_point_cloud(map, o, cloud, params);
  // 5 hits exceed 3.5 and 5 misses -2.0: after 12 every voxel sits at its bound exactly.
  for (const VoxelKey& k : update.occupied) ASSERT_EQ(map.get(k), params.clamp_max);
  for (const VoxelKey& k : update.free) ASSERT_EQ(map.get(k), params.clamp_min);
  EXPECT_EQ(map.known_voxels(), update.free.size() + update.occupied.size());
}

TEST(InsertPointCloud, PointsBeyondMaxRangeFreeOnlyUpToIt) {
  OccupancyParams params;
  params.resolution = 0.1;
  params.max_range = 2.0;
  TiledOccupancyMap map(params);
  const Eigen::Vector3f o(0.05f, 0.05f, 0.05f);
  const std::vector<Eigen::Vector3f> cloud = {{5.05f, 0.05f, 0.05f}};
  const InsertStats stats = insert_point_cloud(map, o, cloud, params);
  EXPECT_EQ(stats.beyond_max_range, 1u);
  EXPECT_EQ(stats.occupied_voxels, 0u);
  EXPECT_EQ(stats.free_voxels, 20u);  // voxels 0..19: the ray's end at 2.05 m is in voxel 20
  EXPECT_EQ(map.get({19, 0, 0}), params.miss);
  EXPECT_EQ(map.get({20, 0, 0}), std::nullopt);
  EXPECT_EQ(map.get({50, 0, 0}), std::nullopt);
}

TEST(InsertPointCloud, NonFinitePointsAreSkipped) {
  OccupancyParams params;
  std::mt19937_64 rng(51);
  const Eigen::Vector3f o(0.01f, 0.02f, 0.03f);
  auto clean = random_cloud(rng, 300, o, 2.0f);
  auto dirty = clean;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  dirty.insert(dirty.begin() + 10, {nan, 0.0f, 0.0f});
  dirty.insert(dirty.begin() + 20, {0.0f, inf, 0.0f});
  dirty.push_back({0.0f, 0.0f, -inf});
  dirty.push_back({1e12f, 0.0f, 0.0f});  // finite, outside kKeyLimit
  TiledOccupancyMap a(params);
  TiledOccupancyMap b(params);
  insert_point_cloud(a, o, clean, params);
  const InsertStats stats = insert_point_cloud(b, o, dirty, params);
  EXPECT_EQ(stats.points, clean.size() + 4);
  EXPECT_EQ(stats.non_finite, 3u);
  EXPECT_EQ(stats.out_of_range, 1u);
  expect_same_map(a, b);
  // A non-finite origin skips the cloud.
  const InsertStats none = insert_point_cloud(b, {nan, 0, 0}, clean, params);
  EXPECT_EQ(none.out_of_range, clean.size());
  expect_same_map(a, b);
}

TEST(InsertPointCloud, PointsAtTheOriginOccupyItsVoxelAndFreeNothing) {
  OccupancyParams params;
  params.resolution = 0.1;
  const Eigen::Vector3f o(0.05f, 0.05f, 0.05f);
  TiledOccupancyMap map(params);
  const std::vector<Eigen::Vector3f> cloud = {o, o, {0.06f, 0.04f, 0.05f}};
  const InsertStats stats = insert_point_cloud(map, o, cloud, params);
  EXPECT_EQ(stats.occupied_voxels, 1u);
  EXPECT_EQ(stats.free_voxels, 0u);
  EXPECT_EQ(map.get({0, 0, 0}), params.hit);
  EXPECT_EQ(map.known_voxels(), 1u);
  // With another point beyond the origin's voxel, the origin's voxel stays occupied (hit wins).
  const std::vector<Eigen::Vector3f> more = {o, {0.55f, 0.05f, 0.05f}};
  insert_point_cloud(map, o, more, params);
  EXPECT_EQ(map.get({0, 0, 0}), params.hit + params.hit);
}

TEST(InsertPointCloud, ResolutionMustBeTheMaps) {
  OccupancyParams params;
  TiledOccupancyMap map(params);
  OccupancyParams other = params;
  other.resolution = 0.05;
  const std::vector<Eigen::Vector3f> cloud = {{1, 1, 1}};
  EXPECT_THROW(insert_point_cloud(map, {0, 0, 0}, cloud, other), std::invalid_argument);
}

TEST(TiledOccupancyMap, NegativeAndFarApartKeysAndTheKeyLimit) {
  OccupancyParams params;
  TiledOccupancyMap map(params);
  const std::int32_t l = kKeyLimit - 1;
  const std::vector<VoxelKey> keys = {{0, 0, 0},  {-1, -1, -1}, {l, l, l},     {-l, -l, -l},
                                      {l, -l, 0}, {-8, 7, -9},  {-65, 64, 63}, {1000000, -3, 5}};
  for (const VoxelKey& k : keys) map.update(k, params.hit);
  EXPECT_EQ(map.known_voxels(), keys.size());
  for (const VoxelKey& k : keys) EXPECT_EQ(map.get(k), params.hit);
  std::vector<VoxelKey> seen;
  map.for_each_known([&](const VoxelKey& k, float) { seen.push_back(k); });
  std::vector<VoxelKey> sorted = keys;
  std::ranges::sort(sorted);
  std::ranges::sort(seen);
  EXPECT_EQ(seen, sorted);
  const TiledOccupancyMap copy = map;  // deep: the same voxels, its own bricks
  map.update(keys.front(), params.hit);
  EXPECT_EQ(copy.get(keys.front()), params.hit);
  EXPECT_EQ(copy.known_voxels(), keys.size());
  EXPECT_EQ(map.get({kKeyLimit, 0, 0}), std::nullopt);
  EXPECT_THROW(map.update({0, kKeyLimit + 8, 0}, 1.0f), std::out_of_range);
  DenseVoxelGrid dense(params, {0, 0, 0}, {4, 4, 4});
  EXPECT_THROW(dense.update({4, 0, 0}, 1.0f), std::out_of_range);
}

TEST(TiledOccupancyMap, MemoryPerKnownVoxelOnATunnelScan) {
  // The tunnel (a 3 m radius, 20 m long cylinder, the sensor on its axis): a wall of occupied
  // voxels around a tube of free ones. Memory counts every heap block (the root table, the inner
  // nodes, the brick pool at its capacity).
  const auto cloud = test::tunnel_cloud();
  for (const double res : {0.05, 0.1}) {
    OccupancyParams params;
    params.resolution = res;
    TiledOccupancyMap map(params);
    insert_point_cloud(map, test::tunnel_origin(), cloud, params);
    const double per_voxel =
        static_cast<double>(map.memory_bytes()) / static_cast<double>(map.known_voxels());
    std::printf(
        "tunnel at %.2f m: %zu known voxels, %zu bricks, %zu inner nodes, %zu bytes: "
        "%.2f bytes a known voxel\n",
        res, map.known_voxels(), map.brick_count(), map.inner_count(), map.memory_bytes(),
        per_voxel);
    RecordProperty(res < 0.07 ? "bytes_per_voxel_5cm" : "bytes_per_voxel_10cm",
                   std::to_string(per_voxel));
    // The bricks are 4 B a voxel when full; the tube's bricks are partly known (the rays fan out
    // from the axis), the inner nodes and the pool's last chunk add some: 5.7 B at 5 cm, 7.2 B
    // at 10 cm (OctoMap's own memoryUsage() says 5.8 and 7.3 for the same map).
    EXPECT_LT(per_voxel, 8.0);
    EXPECT_GT(per_voxel, 4.0);
  }
}

TEST(VoxelKey, RoundsAsOctoMapDoes) {
  // The key is floor(c * (1 / r)), OctoMap's coordToKey; for floats within 4 ulp of the voxel
  // boundaries of the usual resolutions it is also floor(c / r).
  for (const double res : {0.05, 0.075, 0.1, 0.15, 0.3}) {
    for (int i = -3000; i <= 3000; ++i) {
      float c = static_cast<float>(i * res);
      for (int s = 0; s < 8; ++s, c = std::nextafter(c, 1e9f)) {
        const double by_inverse = std::floor((1.0 / res) * static_cast<double>(c));
        ASSERT_EQ(*coordinate_key(c, 1.0 / res), static_cast<std::int32_t>(by_inverse));
        ASSERT_EQ(by_inverse, std::floor(static_cast<double>(c) / res)) << c << " at " << res;
      }
    }
  }
}

}  // namespace
}  // namespace burrow::map3d
