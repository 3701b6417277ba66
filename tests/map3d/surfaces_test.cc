// find_surfaces against a voxel-by-voxel reference (every occupied voxel with the clearance of
// known free voxels above it, read one voxel at a time with get()), on random maps, and the
// multi-level cases it is for.

#include "burrow/map3d/surfaces.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <vector>

namespace burrow::map3d {
namespace {

std::vector<std::int32_t> reference(const TiledOccupancyMap& map, std::int32_t x, std::int32_t y,
                                    std::int32_t z0, std::int32_t z1, int clearance) {
  std::vector<std::int32_t> out;
  for (std::int32_t z = z0; z <= z1; ++z) {
    const auto v = map.get({x, y, z});
    if (!v || !map.params().is_occupied(*v)) continue;
    bool room = true;
    for (int k = 1; k <= clearance && room; ++k) {
      const auto above = map.get({x, y, z + k});
      room = above && !map.params().is_occupied(*above);
    }
    if (room) out.push_back(z);
  }
  return out;
}

void expect_reference(const TiledOccupancyMap& map, const VoxelKey& lo, const VoxelKey& hi,
                      int clearance) {
  const SurfaceColumns s = find_surfaces(map, lo, hi, clearance);
  ASSERT_EQ(s.cols(), hi.x - lo.x + 1);
  ASSERT_EQ(s.rows(), hi.y - lo.y + 1);
  std::size_t total = 0;
  for (std::int32_t y = lo.y; y <= hi.y; ++y) {
    for (std::int32_t x = lo.x; x <= hi.x; ++x) {
      const auto got = s.at(x, y);
      const std::vector<std::int32_t> want = reference(map, x, y, lo.z, hi.z, clearance);
      ASSERT_EQ(std::vector<std::int32_t>(got.begin(), got.end()), want) << x << " " << y;
      total += want.size();
    }
  }
  EXPECT_EQ(s.size(), total);
}

// Floors at several heights with holes, ceilings, noise voxels of every state and unknown gaps,
// on both sides of zero on every axis.
TiledOccupancyMap random_levels(std::uint64_t seed) {
  TiledOccupancyMap map;
  const OccupancyParams& p = map.params();
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> coin(0, 99);
  for (std::int32_t y = -20; y < 21; ++y) {
    for (std::int32_t x = -19; x < 22; ++x) {
      for (const std::int32_t floor : {-13, -2, 9}) {
        if (coin(rng) < 15) continue;  // a hole
        const std::int32_t f = floor + coin(rng) % 2;
        map.update({x, y, f}, p.hit);
        const int free_above = 3 + coin(rng) % 7;  // sometimes less than the clearance
        for (int k = 1; k <= free_above; ++k) {
          if (coin(rng) < 3) continue;  // an unknown voxel in the room above
          map.update({x, y, f + k}, p.miss);
        }
      }
      if (coin(rng) < 10) map.update({x, y, coin(rng) % 30 - 15}, coin(rng) < 50 ? p.hit : p.miss);
    }
  }
  return map;
}

TEST(FindSurfaces, AgreesWithTheVoxelByVoxelReference) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const TiledOccupancyMap map = random_levels(seed);
    for (const int clearance : {1, 4, 6, 9}) {
      expect_reference(map, {-19, -20, -16}, {21, 20, 12}, clearance);
      // A box not aligned to bricks, cutting floors off at its top and bottom.
      expect_reference(map, {-7, -3, -12}, {13, 9, 9}, clearance);
      expect_reference(map, {5, 5, -2}, {5, 5, -1}, clearance);  // one column, one floor
    }
  }
}

TEST(FindSurfaces, ARampOverADriftGivesTwoSurfacesInOneColumn) {
  OccupancyParams p;
  p.resolution = 0.1;
  TiledOccupancyMap map(p);
  const int clearance = clearance_voxels(1.0, p.resolution);
  ASSERT_EQ(clearance, 10);
  // A drift floor at z = 0 under 15 voxels of free space, a ramp deck at z = 16 above it with
  // 12 free voxels, in columns x 0..9; beyond x 9 the drift's roof is low (6 free voxels).
  for (std::int32_t x = 0; x < 14; ++x) {
    map.update({x, 0, 0}, p.hit);
    const int room = x < 10 ? 15 : 6;
    for (int k = 1; k <= room; ++k) map.update({x, 0, k}, p.miss);
    map.update({x, 0, room + 1}, p.hit);  // the deck's underside, or the low roof
    for (int k = room + 2; k <= room + 13; ++k) map.update({x, 0, k}, p.miss);
  }
  const SurfaceColumns s = find_surfaces(map, {0, 0, -5}, {13, 0, 40}, clearance);
  for (std::int32_t x = 0; x < 14; ++x) {
    const auto got = s.at(x, 0);
    if (x < 10) {
      EXPECT_EQ(std::vector<std::int32_t>(got.begin(), got.end()),
                (std::vector<std::int32_t>{0, 16}))
          << x;
    } else {
      // Under the low roof no room to stand; on the roof, 12 free voxels: room.
      EXPECT_EQ(std::vector<std::int32_t>(got.begin(), got.end()), (std::vector<std::int32_t>{7}))
          << x;
    }
  }
  EXPECT_TRUE(s.at(14, 0).empty());  // outside the box
  EXPECT_TRUE(s.at(0, 1).empty());
}

TEST(FindSurfaces, TheRoomAboveTheBoxIsReadFromTheMap) {
  OccupancyParams p;
  TiledOccupancyMap map(p);
  map.update({3, 4, 7}, p.hit);  // the box's top voxel; its room lies above the box
  for (int k = 1; k <= 5; ++k) map.update({3, 4, 7 + k}, p.miss);
  EXPECT_EQ(find_surfaces(map, {0, 0, 0}, {7, 7, 7}, 5).size(), 1u);
  EXPECT_EQ(find_surfaces(map, {0, 0, 0}, {7, 7, 7}, 6).size(), 0u);
  EXPECT_EQ(find_surfaces(map, {0, 0, 0}, {7, 7, 6}, 5).size(), 0u);  // the voxel is above the box
}

TEST(FindSurfaces, BadArgumentsAreRefused) {
  const TiledOccupancyMap map;
  EXPECT_THROW((void)find_surfaces(map, {0, 0, 0}, {1, 1, 1}, 0), std::invalid_argument);
  EXPECT_THROW((void)find_surfaces(map, {2, 0, 0}, {1, 1, 1}, 3), std::invalid_argument);
  EXPECT_THROW((void)find_surfaces(map, {0, 0, 0}, {1, 1, kKeyLimit - 2}, 3),
               std::invalid_argument);
  EXPECT_THROW((void)clearance_voxels(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW((void)clearance_voxels(1.0, -0.1), std::invalid_argument);
  EXPECT_EQ(clearance_voxels(1.5, 0.075), 20);
  EXPECT_EQ(clearance_voxels(1.51, 0.075), 21);
  EXPECT_EQ(clearance_voxels(0.01, 0.1), 1);
}

}  // namespace
}  // namespace burrow::map3d
