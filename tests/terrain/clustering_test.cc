#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "terrain/frontiers.h"

namespace burrow::terrain {
namespace {

using map::CellBox;
using map::CellIndex;

// Layers with a random frontier layer (frontier cells traversable after growing, as the
// contract makes them).
TerrainLayers random_frontiers(std::mt19937_64& rng, int rows, int cols, double p) {
  TerrainLayers L;
  L.box = {{-3, 7}, {rows - 3, cols + 7}};
  L.grown.assign(L.cells(), kUntraversable);
  L.frontier.assign(L.cells(), 0);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t k = 0; k < L.cells(); ++k) {
    if (u(rng) < p) {
      L.frontier[k] = 1;
      L.grown[k] = kTraversable;
    } else if (u(rng) < 0.5) {
      L.grown[k] = kTraversable;
    }
  }
  return L;
}

bool adjacent8(CellIndex a, CellIndex b) {
  return std::abs(a.i - b.i) <= 1 && std::abs(a.j - b.j) <= 1 && !(a == b);
}

// Cells are one 8-connected set.
bool connected(const std::vector<CellIndex>& cells) {
  std::vector<bool> seen(cells.size(), false);
  std::vector<std::size_t> stack{0};
  seen[0] = true;
  std::size_t count = 1;
  while (!stack.empty()) {
    const std::size_t a = stack.back();
    stack.pop_back();
    for (std::size_t b = 0; b < cells.size(); ++b) {
      if (!seen[b] && adjacent8(cells[a], cells[b])) {
        seen[b] = true;
        ++count;
        stack.push_back(b);
      }
    }
  }
  return count == cells.size();
}

TEST(Clustering, PartitionsFrontierIntoConnectedBoundedClusters) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 40), cols = 1 + static_cast<int>(rng() % 40);
    const TerrainLayers L =
        random_frontiers(rng, rows, cols, 0.05 + 0.5 * static_cast<double>(rng() % 100) / 100.0);
    TerrainConfig c;
    c.cluster_max_size = 1 + static_cast<int>(rng() % 30);
    const auto clusters = cluster_frontiers(L, c);

    std::map<CellIndex, int> owner;
    for (std::size_t id = 0; id < clusters.size(); ++id) {
      const FrontierCluster& cl = clusters[id];
      ASSERT_EQ(cl.id, static_cast<int>(id));
      ASSERT_FALSE(cl.cells.empty());
      ASSERT_LE(cl.cells.size(), static_cast<std::size_t>(c.cluster_max_size));
      ASSERT_TRUE(std::is_sorted(cl.cells.begin(), cl.cells.end()));
      ASSERT_TRUE(connected(cl.cells)) << trial;
      for (const CellIndex x : cl.cells) {
        ASSERT_TRUE(L.contains(x));
        ASSERT_EQ(L.frontier[L.offset(x)], 1);
        ASSERT_TRUE(owner.emplace(x, cl.id).second) << "cell in two clusters";
      }
      // Representative: a member the robot can stand on, nearest to the centroid.
      const auto& rep = cl.representative;
      ASSERT_TRUE(std::binary_search(cl.cells.begin(), cl.cells.end(), rep));
      ASSERT_EQ(L.grown[L.offset(rep)], kTraversable);
      double ci = 0, cj = 0;
      for (const CellIndex x : cl.cells) {
        ci += x.i;
        cj += x.j;
      }
      ci /= static_cast<double>(cl.cells.size());
      cj /= static_cast<double>(cl.cells.size());
      auto d2 = [&](CellIndex x) { return (x.i - ci) * (x.i - ci) + (x.j - cj) * (x.j - cj); };
      for (const CellIndex x : cl.cells) ASSERT_LE(d2(rep), d2(x) + 1e-9);
      if (id > 0) {
        ASSERT_LT(clusters[id - 1].cells.front(), cl.cells.front());
      }
    }
    std::size_t frontier_cells = 0;
    for (const auto f : L.frontier) frontier_cells += f;
    ASSERT_EQ(owner.size(), frontier_cells) << "every frontier cell in exactly one cluster";
  }
}

TEST(Clustering, SmallComponentsAreKeptWhole) {
  std::mt19937_64 rng(12);
  const TerrainLayers L = random_frontiers(rng, 30, 30, 0.15);
  TerrainConfig c;
  c.cluster_max_size = 1000000;  // no splitting: clusters are the 8-connected components
  const auto clusters = cluster_frontiers(L, c);
  for (const auto& a : clusters) {
    for (const auto& b : clusters) {
      if (a.id == b.id) continue;
      for (const CellIndex x : a.cells) {
        for (const CellIndex y : b.cells) ASSERT_FALSE(adjacent8(x, y));
      }
    }
  }
}

TEST(Clustering, LongFrontierIsCutIntoSimilarSizes) {
  TerrainLayers L;
  L.box = {{0, 0}, {3, 100}};
  L.grown.assign(L.cells(), kTraversable);
  L.frontier.assign(L.cells(), 0);
  for (int j = 0; j < 100; ++j) L.frontier[L.offset({1, j})] = 1;
  TerrainConfig c;
  c.cluster_max_size = 20;
  const auto clusters = cluster_frontiers(L, c);
  ASSERT_EQ(clusters.size(), 8u);  // 100 -> 50 -> 25 -> 12 + 13
  for (const auto& cl : clusters) {
    EXPECT_GE(cl.cells.size(), 12u);
    EXPECT_LE(cl.cells.size(), 13u);
  }
}

TEST(Clustering, RepresentativeOfAnLShapeIsAMemberNotTheCentroid) {
  TerrainLayers L;
  L.box = {{0, 0}, {10, 10}};
  L.grown.assign(L.cells(), kTraversable);
  L.frontier.assign(L.cells(), 0);
  for (int k = 0; k < 10; ++k) {
    L.frontier[L.offset({k, 0})] = 1;
    L.frontier[L.offset({9, k})] = 1;
  }
  TerrainConfig c;
  c.cluster_max_size = 100;
  const auto clusters = cluster_frontiers(L, c);
  ASSERT_EQ(clusters.size(), 1u);
  const CellIndex rep = clusters[0].representative;
  EXPECT_EQ(L.frontier[L.offset(rep)], 1);
}

TEST(Clustering, RejectsNonPositiveMaxSize) {
  TerrainLayers L;
  L.box = {{0, 0}, {1, 1}};
  L.grown.assign(1, kTraversable);
  L.frontier.assign(1, 1);
  TerrainConfig c;
  c.cluster_max_size = 0;
  EXPECT_THROW(cluster_frontiers(L, c), std::invalid_argument);
}

}  // namespace
}  // namespace burrow::terrain
