// group_missed_cells against a brute-force grouping (every pair of cells compared) and a
// closed-form case.

#include "burrow/mission/missed_regions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <numeric>
#include <random>
#include <vector>

namespace burrow::mission {
namespace {

// Union-find over all pairs: two cells are joined when they are 8-neighbours.
std::vector<std::vector<map::CellIndex>> brute_force_groups(std::vector<map::CellIndex> cells) {
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  std::vector<std::size_t> parent(cells.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](std::size_t a) {
    while (parent[a] != a) a = parent[a];
    return a;
  };
  for (std::size_t a = 0; a < cells.size(); ++a) {
    for (std::size_t b = a + 1; b < cells.size(); ++b) {
      if (std::abs(cells[a].i - cells[b].i) <= 1 && std::abs(cells[a].j - cells[b].j) <= 1) {
        parent[root(a)] = root(b);
      }
    }
  }
  std::vector<std::vector<map::CellIndex>> groups;
  std::vector<long> slot(cells.size(), -1);
  for (std::size_t a = 0; a < cells.size(); ++a) {
    const std::size_t r = root(a);
    if (slot[r] < 0) {
      slot[r] = static_cast<long>(groups.size());
      groups.emplace_back();
    }
    groups[static_cast<std::size_t>(slot[r])].push_back(cells[a]);  // sorted within a group
  }
  std::sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
  return groups;
}

TEST(MissedRegions, MatchesBruteForceOnRandomCells) {
  const map::MapGeometry geometry(0.1);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    std::bernoulli_distribution keep(0.05 + 0.01 * trial);
    std::vector<map::CellIndex> cells;
    for (std::int32_t i = -12; i < 13; ++i) {
      for (std::int32_t j = -9; j < 14; ++j) {
        if (keep(rng)) cells.push_back({i, j});
      }
    }
    if (!cells.empty()) cells.push_back(cells.front());  // a duplicate counts once
    std::shuffle(cells.begin(), cells.end(), rng);
    const auto expected = brute_force_groups(cells);
    const auto got = group_missed_cells(cells, geometry);
    ASSERT_EQ(got.size(), expected.size()) << "trial " << trial;
    for (std::size_t g = 0; g < got.size(); ++g) {
      const auto& e = expected[g];
      EXPECT_EQ(got[g].cells, static_cast<std::int64_t>(e.size()));
      EXPECT_DOUBLE_EQ(got[g].area_m2, 0.01 * static_cast<double>(e.size()));
      double sx = 0.0, sy = 0.0;
      map::CellIndex lo = e.front(), hi = e.front();
      for (const map::CellIndex c : e) {
        sx += geometry.centre_of(c).x;
        sy += geometry.centre_of(c).y;
        lo = {std::min(lo.i, c.i), std::min(lo.j, c.j)};
        hi = {std::max(hi.i, c.i), std::max(hi.j, c.j)};
      }
      EXPECT_NEAR(got[g].centroid.x, sx / static_cast<double>(e.size()), 1e-9);
      EXPECT_NEAR(got[g].centroid.y, sy / static_cast<double>(e.size()), 1e-9);
      EXPECT_EQ(got[g].min, lo);
      EXPECT_EQ(got[g].max, hi);
    }
    const auto top = group_missed_cells(cells, geometry, 3);
    ASSERT_EQ(top.size(), std::min<std::size_t>(3, expected.size()));
    for (std::size_t g = 0; g < top.size(); ++g) EXPECT_EQ(top[g].cells, got[g].cells);

    // The cells the sensor measured, counted per region: a checkerboard of rows.
    auto observed = [](map::CellIndex c) { return ((c.i + 100) / 2 + c.j) % 3 == 0; };
    const auto split = group_missed_cells(cells, geometry, 0, observed);
    ASSERT_EQ(split.size(), expected.size());
    for (std::size_t g = 0; g < split.size(); ++g) {
      const auto n = std::count_if(expected[g].begin(), expected[g].end(), observed);
      EXPECT_EQ(split[g].cells, got[g].cells);
      EXPECT_EQ(split[g].observed_cells, n) << "trial " << trial << " region " << g;
      EXPECT_DOUBLE_EQ(split[g].observed_area_m2, 0.01 * static_cast<double>(n));
      EXPECT_EQ(got[g].observed_cells, 0);  // no predicate: nothing counts as observed
    }
  }
}

TEST(MissedRegions, TwoSquaresTouchingAtACornerAreOneRegionApartTwo) {
  const map::MapGeometry geometry(0.5);
  std::vector<map::CellIndex> cells;
  auto square = [&](std::int32_t i0, std::int32_t j0, std::int32_t n) {
    for (std::int32_t i = i0; i < i0 + n; ++i) {
      for (std::int32_t j = j0; j < j0 + n; ++j) cells.push_back({i, j});
    }
  };
  square(0, 0, 4);   // cells 0..3
  square(4, 4, 2);   // touches (3, 3) diagonally
  square(10, 0, 3);  // apart
  const auto regions = group_missed_cells(cells, geometry);
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_EQ(regions[0].cells, 20);
  EXPECT_DOUBLE_EQ(regions[0].area_m2, 5.0);
  EXPECT_EQ(regions[0].min, (map::CellIndex{0, 0}));
  EXPECT_EQ(regions[0].max, (map::CellIndex{5, 5}));
  EXPECT_EQ(regions[1].cells, 9);
  // Centre of cells 10..12 at 0.5 m: x = 11.5 * 0.5, y = 1.5 * 0.5.
  EXPECT_DOUBLE_EQ(regions[1].centroid.x, 5.75);
  EXPECT_DOUBLE_EQ(regions[1].centroid.y, 0.75);
  EXPECT_TRUE(group_missed_cells({}, geometry).empty());
}

}  // namespace
}  // namespace burrow::mission
