// Traversability, distance transform, growing, cost map and frontiers against brute force on
// many random small maps with unknown cells.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

#include "burrow/terrain/distance_transform.h"
#include "burrow/terrain/frontiers.h"
#include "burrow/terrain/obstacles.h"
#include "burrow/terrain/traversability.h"
#include "reference.h"

namespace burrow::terrain {
namespace {

using map::CellBox;
using map::CellIndex;
using testing::random_scene;

TerrainConfig random_config(std::mt19937_64& rng) {
  TerrainConfig c;
  c.resolution = 0.075;
  const double gmax[] = {0.0, 0.05, 0.1, 0.12, 0.3, 10.0};
  const double radius[] = {0.0, 0.075, 0.1, 0.15, 0.3, 0.33};
  c.g_max = gmax[rng() % 6];
  c.robot_radius = radius[rng() % 6];
  c.cost_weight = (rng() % 4 == 0) ? 0.0 : 2.5;
  c.influence_distance = (rng() % 2 == 0) ? 0.5 : 1.0;
  return c;
}

TEST(Traversability, MatchesEquation3OnRandomMaps) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 300; ++trial) {
    const auto s = random_scene(rng);
    const TerrainConfig c = random_config(rng);
    TerrainLayers L;
    assess_traversability(s.grid.view(s.box), c, L);
    ASSERT_EQ(L.box, s.box);
    ASSERT_EQ(L.traversable, testing::reference_traversable(s.grid, s.box, c.g_max))
        << "trial " << trial;
  }
}

TEST(Traversability, HandMadeCases) {
  map::DenseGrid g{map::MapGeometry(0.1)};
  // A lone known cell has g_h = 0; a 0.2 m step next to it makes both sides untraversable.
  g.set({0, 0}, {5.0f, 1e-4f});
  g.set({2, 0}, {0.0f, 1e-4f});
  g.set({2, 1}, {0.2f, 1e-4f});
  g.set({2, 2}, {0.25f, 1e-4f});
  TerrainConfig c;
  c.g_max = 0.1;
  TerrainLayers L;
  const CellBox box{{0, 0}, {3, 3}};
  assess_traversability(g.view(box), c, L);
  const std::vector<std::uint8_t> expect = {kTraversable,   kUnknown,       kUnknown,
                                            kUnknown,       kUnknown,       kUnknown,
                                            kUntraversable, kUntraversable, kTraversable};
  EXPECT_EQ(L.traversable, expect);
}

TEST(DistanceTransform, ExactAgainstAllPairsOnRandomGrids) {
  std::mt19937_64 rng(2);
  DistanceTransform edt;
  for (int trial = 0; trial < 400; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 30), cols = 1 + static_cast<int>(rng() % 30);
    const double p = std::uniform_real_distribution<double>(0.0, 0.3)(rng);
    std::vector<std::uint8_t> codes(static_cast<std::size_t>(rows * cols));
    for (auto& c : codes) {
      c = std::uniform_real_distribution<double>(0, 1)(rng) < p ? kUntraversable : kTraversable;
    }
    edt.compute(codes.data(), kUntraversable, rows, cols);
    const auto ref = testing::reference_squared_distance(codes, rows, cols);
    for (std::size_t k = 0; k < codes.size(); ++k) {
      if (ref[k] < 0) {
        ASSERT_TRUE(std::isinf(edt.squared()[k])) << trial << " " << k;
      } else {
        ASSERT_EQ(edt.squared()[k], static_cast<double>(ref[k])) << trial << " " << k;
      }
    }
  }
}

// Work per cell stays bounded whatever the size and pattern: at most one push, pop and
// envelope step per sample and pass (a quadratic transform would blow through the bound).
TEST(DistanceTransform, WorkIsLinearInTheNumberOfCells) {
  std::mt19937_64 rng(3);
  DistanceTransform edt;
  for (const int side : {8, 40, 200, 600}) {
    for (int pattern = 0; pattern < 5; ++pattern) {
      std::vector<std::uint8_t> codes(static_cast<std::size_t>(side) * side, kTraversable);
      for (int i = 0; i < side; ++i) {
        for (int j = 0; j < side; ++j) {
          bool src = false;
          switch (pattern) {
            case 0:
              src = false;
              break;  // no source at all
            case 1:
              src = true;
              break;  // every cell a source
            case 2:
              src = (i + j) % 2 == 0;
              break;  // checkerboard
            case 3:
              src = i == side / 2 && j == side / 3;
              break;  // one source
            default:
              src = rng() % 7 == 0;
              break;  // random
          }
          if (src) codes[i * side + j] = kUntraversable;
        }
      }
      DistanceTransformStats st;
      edt.compute(codes.data(), kUntraversable, side, side, &st);
      const auto cells = static_cast<std::int64_t>(side) * side;
      EXPECT_EQ(st.samples, 2 * cells);
      EXPECT_LE(st.pushes, 2 * cells);
      EXPECT_LE(st.pops, st.pushes);
      EXPECT_LE(st.total(), 8 * cells) << side << " pattern " << pattern;
    }
  }
}

TEST(Growing, DistanceAndGrownMatchBruteForce) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 300; ++trial) {
    const auto s = random_scene(rng);
    const TerrainConfig c = random_config(rng);
    TerrainLayers L;
    const auto view = s.grid.view(s.box);
    assess_traversability(view, c, L);
    grow_obstacles(view, c, L);
    const int rows = L.rows(), cols = L.cols();
    const auto d2 = testing::reference_squared_distance(L.traversable, rows, cols);
    for (std::size_t k = 0; k < L.cells(); ++k) {
      if (d2[k] < 0) {
        ASSERT_TRUE(std::isinf(L.distance[k]) && L.distance[k] > 0) << trial;
      } else {
        const double metres = std::sqrt(static_cast<double>(d2[k])) * c.resolution;
        ASSERT_NEAR(L.distance[k], metres, 1e-6) << trial << " cell " << k;
      }
    }
    ASSERT_EQ(L.grown,
              testing::reference_grown(L.traversable, rows, cols, c.resolution, c.robot_radius))
        << "trial " << trial << " radius " << c.robot_radius;
  }
}

// The cost map skips its divisions in blocks of cells beyond the influence distance: it must
// still give exactly the bits of the plain formula, as the distances must. Large boxes with few
// obstacles, so that many blocks lie beyond the influence distance.
TEST(Growing, DistanceAndCostAreThePlainFormulasBitForBit) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::int64_t zero_cost = 0, positive_cost = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int rows = 60 + static_cast<int>(rng() % 140), cols = 60 + static_cast<int>(rng() % 140);
    map::DenseGrid g{map::MapGeometry(0.075)};
    const double bump_p = u(rng) * 0.002;
    const double unknown_p = u(rng) * 0.3;
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        if (u(rng) < unknown_p) continue;
        g.set({i, j}, {static_cast<float>(u(rng) < bump_p ? 1.0 : 0.01 * (i % 3)), 1e-4f});
      }
    }
    TerrainConfig c = random_config(rng);
    c.g_max = 0.1;
    const CellBox box{{0, 0}, {rows, cols}};
    TerrainLayers L;
    DistanceTransform edt;
    assess_traversability(g.view(box), c, L);
    grow_obstacles(g.view(box), c, L, edt);
    build_cost_map(g.view(box), c, L);
    for (std::size_t k = 0; k < L.cells(); ++k) {
      const double s2 = edt.squared()[k];
      const auto want = static_cast<float>(std::sqrt(s2) * c.resolution);
      ASSERT_EQ(std::bit_cast<std::uint32_t>(L.distance[k]), std::bit_cast<std::uint32_t>(want))
          << trial << " cell " << k << " squared " << s2;
      if (L.grown[k] != kTraversable) {
        ASSERT_TRUE(std::isnan(L.cost[k])) << trial << " cell " << k;
        continue;
      }
      const auto cost = static_cast<float>(obstacle_cost(L.distance[k], c));
      ASSERT_EQ(std::bit_cast<std::uint32_t>(L.cost[k]), std::bit_cast<std::uint32_t>(cost))
          << trial << " cell " << k << " distance " << L.distance[k];
      (cost > 0.0f ? positive_cost : zero_cost) += 1;
    }
  }
  EXPECT_GT(zero_cost, 0);
  EXPECT_GT(positive_cost, 0);
}

TEST(Growing, RadiusThatIsAWholeNumberOfCellsIncludesTheCircle) {
  // 0.3 m at 7.5 cm is exactly 4 cells: the cell 4 away is grown, (3, 3) (4.24 cells) is not.
  map::DenseGrid g{map::MapGeometry(0.075)};
  for (int i = 0; i < 11; ++i) {
    for (int j = 0; j < 11; ++j) g.set({i, j}, {0.0f, 1e-4f});
  }
  g.set({5, 5}, {1.0f, 1e-4f});  // its 4-neighbours see the step too
  TerrainConfig c;
  c.robot_radius = 0.3;
  TerrainLayers L;
  const CellBox box{{0, 0}, {11, 11}};
  assess_traversability(g.view(box), c, L);
  grow_obstacles(g.view(box), c, L);
  EXPECT_EQ(L.grown[L.offset({5, 10})], kUntraversable);  // 4 from (5, 6)
  EXPECT_EQ(L.grown[L.offset({0, 5})], kUntraversable);   // 4 from (4, 5)
  EXPECT_EQ(L.grown[L.offset({1, 1})], kTraversable);     // nearest (4, 5): sqrt(9 + 16) = 5
  EXPECT_EQ(L.grown[L.offset({1, 8})], kTraversable);     // nearest (4, 5) or (5, 6): 4.24
  EXPECT_FLOAT_EQ(L.distance[L.offset({5, 10})], 0.3f);
}

TEST(CostMap, FollowsTheDocumentedFormula) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const auto s = random_scene(rng);
    const TerrainConfig c = random_config(rng);
    TerrainLayers L;
    const auto view = s.grid.view(s.box);
    assess_traversability(view, c, L);
    grow_obstacles(view, c, L);
    build_cost_map(view, c, L);
    for (std::size_t k = 0; k < L.cells(); ++k) {
      if (L.grown[k] != kTraversable) {
        ASSERT_TRUE(std::isnan(L.cost[k]));
        continue;
      }
      const double d = L.distance[k];
      double expect = 0.0;
      if (d < c.influence_distance) {
        expect =
            c.cost_weight * (1.0 - d / c.influence_distance) * (1.0 - d / c.influence_distance);
      }
      ASSERT_NEAR(L.cost[k], expect, 1e-6) << trial;
      ASSERT_GE(L.cost[k], 0.0f);
    }
  }
}

TEST(CostFormula, NonNegativeDecreasingZeroBeyondInfluence) {
  TerrainConfig c;
  c.cost_weight = 3.0;
  c.influence_distance = 0.8;
  double prev = obstacle_cost(0.0, c);
  EXPECT_DOUBLE_EQ(prev, 3.0);
  for (double d = 0.01; d < 2.0; d += 0.01) {
    const double v = obstacle_cost(d, c);
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, prev);
    if (d >= 0.8) {
      EXPECT_EQ(v, 0.0);
    }
    prev = v;
  }
  EXPECT_EQ(obstacle_cost(std::numeric_limits<double>::infinity(), c), 0.0);
  c.cost_weight = 0.0;
  EXPECT_EQ(obstacle_cost(0.0, c), 0.0);
}

TEST(Frontiers, MatchDirectScan) {
  std::mt19937_64 rng(6);
  for (int trial = 0; trial < 300; ++trial) {
    const auto s = random_scene(rng);
    const TerrainConfig c = random_config(rng);
    TerrainLayers L;
    const auto view = s.grid.view(s.box);
    assess_traversability(view, c, L);
    grow_obstacles(view, c, L);
    detect_frontiers(view, L);
    ASSERT_EQ(L.frontier, testing::reference_frontiers(s.grid, s.box, L.grown)) << trial;
  }
}

TEST(Processes, RefuseLayersOfAnotherBox) {
  map::DenseGrid g;
  g.set({0, 0}, {0.0f, 1e-4f});
  TerrainLayers L;
  TerrainConfig c;
  EXPECT_THROW(grow_obstacles(g.view({{0, 0}, {2, 2}}), c, L), std::logic_error);
  assess_traversability(g.view({{0, 0}, {2, 2}}), c, L);
  EXPECT_THROW(grow_obstacles(g.view({{0, 0}, {3, 3}}), c, L), std::logic_error);
  EXPECT_THROW(build_cost_map(g.view({{0, 0}, {2, 2}}), c, L), std::logic_error);
}

TEST(Processes, EmptyBoxGivesEmptyLayers) {
  map::DenseGrid g;
  TerrainLayers L;
  TerrainConfig c;
  const auto v = g.view({{3, 3}, {3, 8}});
  assess_traversability(v, c, L);
  grow_obstacles(v, c, L);
  build_cost_map(v, c, L);
  detect_frontiers(v, L);
  EXPECT_EQ(L.cells(), 0u);
  EXPECT_TRUE(cluster_frontiers(L, c).empty());
}

}  // namespace
}  // namespace burrow::terrain
