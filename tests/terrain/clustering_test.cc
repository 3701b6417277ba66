#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "burrow/terrain/frontiers.h"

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

// The clustering rule written plainly: components by flood fill over a std::set, an oversize
// one cut at the median of its cells ordered along the longer side of its bounding box (rows
// on a tie; ties along that axis broken row-major), each half split again.
void reference_split(std::vector<CellIndex> cells, std::size_t max_size,
                     std::vector<std::vector<CellIndex>>& out) {
  std::set<CellIndex> left(cells.begin(), cells.end());
  while (!left.empty()) {
    std::vector<CellIndex> part{*left.begin()};
    left.erase(left.begin());
    for (std::size_t q = 0; q < part.size(); ++q) {
      for (int di = -1; di <= 1; ++di) {
        for (int dj = -1; dj <= 1; ++dj) {
          const auto it = left.find(CellIndex{part[q].i + di, part[q].j + dj});
          if (it == left.end()) continue;
          part.push_back(*it);
          left.erase(it);
        }
      }
    }
    std::sort(part.begin(), part.end());
    if (part.size() <= max_size) {
      out.push_back(part);
      continue;
    }
    int i0 = part.front().i, i1 = i0, j0 = part.front().j, j1 = j0;
    for (const CellIndex c : part) {
      i0 = std::min(i0, c.i);
      i1 = std::max(i1, c.i);
      j0 = std::min(j0, c.j);
      j1 = std::max(j1, c.j);
    }
    if (j1 - j0 > i1 - i0) {
      std::sort(part.begin(), part.end(),
                [](CellIndex a, CellIndex b) { return a.j != b.j ? a.j < b.j : a.i < b.i; });
    }
    const auto half = static_cast<std::ptrdiff_t>(part.size() / 2);
    reference_split({part.begin(), part.begin() + half}, max_size, out);
    reference_split({part.begin() + half, part.end()}, max_size, out);
  }
}

TEST(Clustering, MatchesThePlainRuleWithScratchReusedAcrossLayers) {
  std::mt19937_64 rng(13);
  FrontierClusterer clusterer;  // one for every trial: stale marks or lists would show
  for (int trial = 0; trial < 150; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 70), cols = 1 + static_cast<int>(rng() % 70);
    const TerrainLayers L =
        random_frontiers(rng, rows, cols, 0.05 + 0.6 * static_cast<double>(rng() % 100) / 100.0);
    TerrainConfig c;
    c.cluster_max_size = 1 + static_cast<int>(rng() % 40);
    std::vector<CellIndex> cells;
    for (std::size_t k = 0; k < L.cells(); ++k) {
      if (L.frontier[k]) cells.push_back(L.cell_at(k));
    }
    std::vector<std::vector<CellIndex>> want;
    reference_split(cells, static_cast<std::size_t>(c.cluster_max_size), want);
    std::sort(want.begin(), want.end(),
              [](const auto& a, const auto& b) { return a.front() < b.front(); });
    const auto got = clusterer.cluster(L, c);
    ASSERT_EQ(got.size(), want.size()) << trial;
    for (std::size_t k = 0; k < got.size(); ++k) ASSERT_EQ(got[k].cells, want[k]) << trial;
    const auto fresh = cluster_frontiers(L, c);
    ASSERT_EQ(fresh.size(), got.size());
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(fresh[k].representative, got[k].representative);
    }
  }
}

// The size of each frontier cell's 8-connected component, by brute force.
std::map<CellIndex, std::size_t> component_sizes(const TerrainLayers& L) {
  std::set<CellIndex> left;
  for (std::size_t k = 0; k < L.cells(); ++k) {
    if (L.frontier[k]) left.insert(L.cell_at(k));
  }
  std::map<CellIndex, std::size_t> size;
  while (!left.empty()) {
    std::vector<CellIndex> component{*left.begin()};
    left.erase(left.begin());
    for (std::size_t q = 0; q < component.size(); ++q) {
      for (int di = -1; di <= 1; ++di) {
        for (int dj = -1; dj <= 1; ++dj) {
          const auto it = left.find({component[q].i + di, component[q].j + dj});
          if (it == left.end()) continue;
          component.push_back(*it);
          left.erase(it);
        }
      }
    }
    for (const CellIndex c : component) size[c] = component.size();
  }
  return size;
}

TEST(Clustering, ComponentsBelowTheMinimumAreDroppedAndPartsOfLargerOnesKept) {
  std::mt19937_64 rng(17);
  FrontierClusterer clusterer;
  std::size_t dropped = 0, small_parts_kept = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 60), cols = 1 + static_cast<int>(rng() % 60);
    const TerrainLayers L =
        random_frontiers(rng, rows, cols, 0.02 + 0.4 * static_cast<double>(rng() % 100) / 100.0);
    TerrainConfig c;
    c.cluster_max_size = 1 + static_cast<int>(rng() % 12);
    const auto all = cluster_frontiers(L, c);
    const auto size = component_sizes(L);
    c.frontier_min_cells = 1 + static_cast<int>(rng() % 8);
    std::vector<std::vector<CellIndex>> want;
    for (const auto& cl : all) {
      if (size.at(cl.cells.front()) >= static_cast<std::size_t>(c.frontier_min_cells)) {
        want.push_back(cl.cells);
        if (cl.cells.size() < static_cast<std::size_t>(c.frontier_min_cells)) ++small_parts_kept;
      } else {
        ++dropped;
      }
    }
    const auto got = clusterer.cluster(L, c);
    ASSERT_EQ(got.size(), want.size()) << trial;
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].id, static_cast<int>(k)) << trial;
      ASSERT_EQ(got[k].cells, want[k]) << trial;
    }
  }
  EXPECT_GT(dropped, 100u);           // the trials had small components to drop
  EXPECT_GT(small_parts_kept, 100u);  // and large ones cut into parts below the minimum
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
  c.cluster_max_size = 20;
  c.frontier_min_cells = 0;
  EXPECT_THROW(cluster_frontiers(L, c), std::invalid_argument);
}

}  // namespace
}  // namespace burrow::terrain
