#include "burrow/map/quadtree.h"

#include <gtest/gtest.h>
#include <malloc.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "burrow/map/checksum.h"
#include "burrow/map/dense_grid.h"
#include "cell_test_util.h"

namespace burrow::map {
namespace {

using test_util::random_measurement;
using test_util::same_bits;

using Node = Quadtree::Node;

// glibc may hand a 48-byte request a slightly larger chunk (a split remainder too small to keep),
// so a node costs between sizeof(Node) + 8 and a few granules more.
constexpr std::size_t kMinNodeBytes = sizeof(Node) + 8;
constexpr std::size_t kMaxNodeBytes = sizeof(Node) + 8 + 32;

template <class S>
std::vector<std::tuple<CellIndex, std::uint32_t, std::uint32_t>> all_cells(const S& s) {
  std::vector<std::tuple<CellIndex, std::uint32_t, std::uint32_t>> out;
  s.for_each_known([&](CellIndex c, const Cell& v) {
    out.emplace_back(c, std::bit_cast<std::uint32_t>(v.height),
                     std::bit_cast<std::uint32_t>(v.variance));
  });
  std::sort(out.begin(), out.end());
  return out;
}

// The tight box of a set of cells, from scratch.
std::optional<CellBox> brute_bounds(const std::vector<CellIndex>& cells) {
  if (cells.empty()) return std::nullopt;
  CellBox b = CellBox::single(cells.front());
  for (CellIndex c : cells) b = b.united(CellBox::single(c));
  return b;
}

TEST(Quadtree, EmptyMapKnowsNothing) {
  const Quadtree t;
  EXPECT_EQ(t.known_cells(), 0u);
  EXPECT_FALSE(t.known_bounds().has_value());
  EXPECT_FALSE(t.find({0, 0}).has_value());
  EXPECT_FALSE(t.is_known({INT32_MIN, INT32_MAX}));
  EXPECT_EQ(t.find_leaf({3, -4}), nullptr);
  EXPECT_EQ(t.node_count(), 0u);
  EXPECT_EQ(t.memory().bytes, sizeof(Quadtree));
  EXPECT_TRUE(t.window().empty());
}

TEST(Quadtree, FirstCellIsALoneRootLeaf) {
  Quadtree t;
  t.set({-7, 12}, {1.5f, 0.25f});
  EXPECT_EQ(t.node_count(), 1u);
  EXPECT_EQ(t.depth(), 0);
  ASSERT_TRUE(t.find({-7, 12}).has_value());
  EXPECT_EQ(*t.find({-7, 12}), (Cell{1.5f, 0.25f}));
  EXPECT_FALSE(t.is_known({-7, 13}));
  EXPECT_FALSE(t.is_known({-6, 12}));
  EXPECT_EQ(t.known_bounds(), CellBox::single({-7, 12}));
}

TEST(Quadtree, GrowsInEveryDirection) {
  for (const std::int32_t distance : {1, 3, 64, 5000, 1 << 20, 1 << 30}) {
    Quadtree t;
    std::vector<CellIndex> cells = {{0, 0}};
    t.set({0, 0}, {0.0f, 1.0f});
    float h = 1.0f;
    for (int di = -1; di <= 1; ++di) {
      for (int dj = -1; dj <= 1; ++dj) {
        if (di == 0 && dj == 0) continue;
        const CellIndex c{di * distance, dj * distance};
        t.set(c, {h, 0.5f});
        cells.push_back(c);
        h += 1.0f;
      }
    }
    EXPECT_EQ(t.known_cells(), cells.size());
    EXPECT_EQ(t.known_bounds(), brute_bounds(cells));
    h = 1.0f;
    for (std::size_t k = 1; k < cells.size(); ++k, h += 1.0f) {
      ASSERT_TRUE(t.find(cells[k]).has_value()) << distance;
      EXPECT_EQ(t.find(cells[k])->height, h);
      // Neighbours that were never written stay unknown: no node was made for them.
      for (const CellIndex nb :
           {CellIndex{cells[k].i + 1, cells[k].j}, CellIndex{cells[k].i, cells[k].j - 1}}) {
        const bool written = std::find(cells.begin(), cells.end(), nb) != cells.end();
        EXPECT_EQ(t.is_known(nb), written) << distance;
      }
    }
    EXPECT_LE(t.depth(), Quadtree::kMaxDepth);
  }
}

TEST(Quadtree, CoversTheWhole32BitRange) {
  const std::vector<std::int32_t> values = {INT32_MIN, INT32_MIN + 1, -1,       0,
                                            1,         INT32_MAX - 1, INT32_MAX};
  std::vector<CellIndex> cells;
  for (std::int32_t i : values) {
    for (std::int32_t j : values) cells.push_back({i, j});
  }
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    std::mt19937_64 rng(seed);
    std::shuffle(cells.begin(), cells.end(), rng);
    Quadtree t;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      t.set(cells[k], {static_cast<float>(k), 1.0f});
    }
    EXPECT_LE(t.depth(), Quadtree::kMaxDepth);
    EXPECT_EQ(t.known_cells(), cells.size());
    for (std::size_t k = 0; k < cells.size(); ++k) {
      ASSERT_TRUE(t.find(cells[k]).has_value()) << cells[k].i << "," << cells[k].j;
      EXPECT_EQ(t.find(cells[k])->height, static_cast<float>(k));
    }
    EXPECT_FALSE(t.is_known({INT32_MIN + 2, INT32_MIN}));
    EXPECT_FALSE(t.is_known({INT32_MAX, INT32_MAX - 2}));
    EXPECT_FALSE(t.is_known({2, -2}));
    std::vector<CellIndex> seen;
    t.for_each_known([&](CellIndex c, const Cell&) { seen.push_back(c); });
    std::sort(seen.begin(), seen.end());
    std::vector<CellIndex> expected = cells;
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(seen, expected);
    // INT32_MAX + 1 is not representable: the half-open box saturates.
    const CellBox full{{INT32_MIN, INT32_MIN}, {INT32_MAX, INT32_MAX}};
    EXPECT_EQ(t.known_bounds(), full);
  }
}

// Random growth orders mixing the ends of the range with arbitrary cells: the depth bound holds
// whatever the order (extending a free axis upwards near the full range would need 34 levels).
TEST(Quadtree, DepthStaysBoundedForAnyGrowthOrder) {
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<std::int32_t> any(INT32_MIN, INT32_MAX);
  std::uniform_int_distribution<int> kind(0, 5);
  auto value = [&]() -> std::int32_t {
    switch (kind(rng)) {
      case 0:
        return INT32_MIN;
      case 1:
        return INT32_MAX;
      case 2:
        return 0;
      case 3:
        return -1;
      default:
        return any(rng);
    }
  };
  for (int trial = 0; trial < 3000; ++trial) {
    Quadtree t;
    std::vector<CellIndex> cells;
    for (int k = 0; k < 6; ++k) {
      cells.push_back({value(), value()});
      t.set(cells.back(), {static_cast<float>(k), 1.0f});
    }
    ASSERT_LE(t.depth(), Quadtree::kMaxDepth) << trial;
    for (CellIndex c : cells) ASSERT_TRUE(t.is_known(c));
  }
}

TEST(Quadtree, LeafPointersStayStableWhileTheTreeGrows) {
  Quadtree t;
  t.set({5, 5}, {1.0f, 1.0f});
  Node* leaf = t.find_leaf({5, 5});
  ASSERT_NE(leaf, nullptr);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int32_t> any(INT32_MIN, INT32_MAX);
  for (int k = 0; k < 2000; ++k) t.set({any(rng), any(rng)}, {0.0f, 1.0f});
  EXPECT_EQ(t.find_leaf({5, 5}), leaf);
  EXPECT_EQ(leaf->height, 1.0f);
  EXPECT_TRUE(leaf->known);
}

TEST(Quadtree, LeafForWriteCreatesOnlyOnce) {
  Quadtree t;
  auto [a, created_a] = t.leaf_for_write({-3, 9}, {2.0f, 0.5f});
  EXPECT_TRUE(created_a);
  EXPECT_EQ(a->height, 2.0f);
  auto [b, created_b] = t.leaf_for_write({-3, 9}, {7.0f, 0.1f});
  EXPECT_FALSE(created_b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(b->height, 2.0f);  // an existing leaf is not overwritten
  EXPECT_EQ(t.known_cells(), 1u);
  EXPECT_EQ(t.find_leaf({-3, 9}), a);
}

TEST(Quadtree, FuseFollowsTheKalmanEquations) {
  Quadtree t;
  t.fuse({1, 1}, {2.0f, 0.5f});
  EXPECT_EQ(*t.find({1, 1}), (Cell{2.0f, 0.5f}));  // the first measurement sets
  t.fuse({1, 1}, {4.0f, 0.5f});
  // Equal variances: the mean of the heights, half the variance.
  EXPECT_FLOAT_EQ(t.find({1, 1})->height, 3.0f);
  EXPECT_FLOAT_EQ(t.find({1, 1})->variance, 0.25f);
}

// A long random mix of writes and reads, compared bit for bit against the reference storage.
TEST(Quadtree, MatchesDenseGridOnRandomOperations) {
  std::mt19937_64 rng(20240611);
  DenseGrid grid;
  Quadtree tree;
  std::uniform_int_distribution<int> op(0, 99);
  std::uniform_int_distribution<std::int32_t> step(-3, 3);
  std::uniform_int_distribution<std::int32_t> near(-25, 25);
  std::uniform_int_distribution<std::int32_t> far(-700, 700);
  std::uniform_int_distribution<int> batch_size(0, 64);
  CellIndex robot{0, 0};
  auto pick = [&] {
    if (op(rng) < 80) return CellIndex{robot.i + near(rng), robot.j + near(rng)};
    return CellIndex{far(rng), far(rng)};
  };
  std::vector<CellMeasurement> batch;
  for (int k = 0; k < 60000; ++k) {
    robot = {std::clamp(robot.i + step(rng), -600, 600),
             std::clamp(robot.j + step(rng), -600, 600)};
    const int o = op(rng);
    if (o < 25) {
      const CellIndex c = pick();
      const HeightMeasurement m = random_measurement(rng);
      grid.set(c, {m.height, m.variance});
      tree.set(c, {m.height, m.variance});
    } else if (o < 60) {
      const CellIndex c = pick();
      const HeightMeasurement m = random_measurement(rng);
      grid.fuse(c, m);
      tree.fuse(c, m);
    } else if (o < 70) {
      batch.clear();
      const int n = batch_size(rng);
      // Few distinct cells, so a batch often fuses the same cell twice (order matters).
      for (int b = 0; b < n; ++b) {
        batch.push_back(
            {{robot.i + near(rng) / 5, robot.j + near(rng) / 5}, random_measurement(rng)});
      }
      grid.fuse_all(batch);
      tree.fuse_all(batch);
    } else {
      const CellIndex c = pick();
      ASSERT_TRUE(same_bits(grid.find(c), tree.find(c))) << k;
      ASSERT_EQ(grid.is_known(c), tree.is_known(c));
    }
  }
  EXPECT_EQ(tree.known_cells(), grid.known_cells());
  EXPECT_EQ(tree.known_bounds(), grid.known_bounds());
  EXPECT_EQ(content_checksum(tree), content_checksum(grid));
  EXPECT_EQ(all_cells(tree), all_cells(grid));
  const CellBox all = *grid.known_bounds();
  for (std::int32_t i = all.min.i; i < all.max.i; i += 7) {
    for (std::int32_t j = all.min.j; j < all.max.j; ++j) {
      ASSERT_TRUE(same_bits(grid.find({i, j}), tree.find({i, j})));
    }
  }
}

TEST(Quadtree, ViewMatchesDenseGridView) {
  std::mt19937_64 rng(99);
  DenseGrid grid;
  Quadtree tree;
  std::normal_distribution<double> spread(0.0, 60.0);
  for (int k = 0; k < 20000; ++k) {
    const CellIndex c{static_cast<std::int32_t>(spread(rng)),
                      static_cast<std::int32_t>(spread(rng))};
    const HeightMeasurement m = random_measurement(rng);
    grid.fuse(c, m);
    tree.fuse(c, m);
  }
  std::uniform_int_distribution<std::int32_t> corner(-300, 300);
  std::uniform_int_distribution<std::int32_t> extent(1, 90);
  std::vector<float> hg, ht;
  std::vector<std::uint8_t> kg, kt;
  for (int b = 0; b < 200; ++b) {
    const CellIndex lo{corner(rng), corner(rng)};
    const CellBox box{lo, {lo.i + extent(rng), lo.j + extent(rng)}};
    const auto vg = grid.view(box);
    const auto vt = tree.view(box);
    ASSERT_EQ(vt.box(), box);
    const auto n = static_cast<std::int32_t>(box.cols());
    hg.assign(n, -1.0f), ht.assign(n, -2.0f), kg.assign(n, 7), kt.assign(n, 9);
    for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
      vg.read_row(i, box.min.j, n, hg.data(), kg.data());
      vt.read_row(i, box.min.j, n, ht.data(), kt.data());
      ASSERT_EQ(kg, kt);
      for (std::int32_t t = 0; t < n; ++t) {
        ASSERT_EQ(std::bit_cast<std::uint32_t>(hg[t]), std::bit_cast<std::uint32_t>(ht[t]));
        const CellSample sg = vg.sample({i, box.min.j + t});
        const CellSample st = vt.sample({i, box.min.j + t});
        ASSERT_EQ(sg.known, st.known);
        ASSERT_EQ(sg.height, st.height);
        ASSERT_EQ(sg.variance, st.variance);
      }
    }
  }
}

TEST(Quadtree, ForEachLeafInVisitsExactlyTheBox) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<std::int32_t> coord(-100, 100);
  std::uniform_int_distribution<std::int32_t> extent(0, 60);
  // From a lone-leaf root to a nearly full tree.
  for (const int cells : {1, 2, 5, 300, 5000}) {
    Quadtree tree;
    for (int k = 0; k < cells; ++k) tree.set({coord(rng), coord(rng)}, {1.0f, 1.0f});
    for (int b = 0; b < 100; ++b) {
      const CellIndex lo{coord(rng), coord(rng)};
      const CellBox box{lo, {lo.i + extent(rng), lo.j + extent(rng)}};
      std::set<CellIndex> visited;
      tree.for_each_leaf_in(box, [&](CellIndex c, Node* leaf) {
        EXPECT_EQ(leaf, tree.find_leaf(c));
        EXPECT_TRUE(visited.insert(c).second);
      });
      std::set<CellIndex> expected;
      for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
        for (std::int32_t j = box.min.j; j < box.max.j; ++j) {
          if (tree.is_known({i, j})) expected.insert({i, j});
        }
      }
      ASSERT_EQ(visited, expected) << cells << " cells, box " << b;
    }
  }
}

TEST(Quadtree, MemoryCountsEveryNodeAtItsChunkSize) {
  Quadtree tree;
  tree.set({4, -4}, {0.0f, 1.0f});
  // A lone leaf: exactly its chunk as the allocator reports it, plus the 8-byte header.
  EXPECT_EQ(tree.memory().bytes,
            sizeof(Quadtree) + malloc_usable_size(tree.find_leaf({4, -4})) + 8);
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int32_t> coord(-5000, 5000);
  std::size_t previous = tree.memory().bytes;
  for (int k = 0; k < 3000; ++k) {
    const std::size_t nodes_before = tree.node_count();
    tree.set({coord(rng), coord(rng)}, {0.0f, 1.0f});
    const MemoryUsage m = tree.memory();
    const std::size_t heap = m.bytes - sizeof(Quadtree);
    ASSERT_GE(heap, tree.node_count() * kMinNodeBytes);
    ASSERT_LE(heap, tree.node_count() * kMaxNodeBytes);
    // Bytes grow exactly when nodes are made.
    ASSERT_EQ(m.bytes > previous, tree.node_count() > nodes_before);
    ASSERT_GE(m.bytes, previous);
    previous = m.bytes;
  }
  EXPECT_EQ(tree.memory().known_cells, tree.known_cells());
}

// A 256 x 256 block anchored at the origin fills a complete tree of depth 8: 4^8 leaves and
// (4^8 - 1) / 3 inner nodes, 64-ish bytes each (the paper's 64 B a cell plus the inner levels).
TEST(Quadtree, DenseBlockHasTheClosedFormNodeCount) {
  Quadtree tree;
  for (std::int32_t i = 0; i < 256; ++i) {
    for (std::int32_t j = 0; j < 256; ++j) tree.set({i, j}, {0.0f, 1.0f});
  }
  const std::size_t leaves = 65536;
  const std::size_t nodes = leaves + (leaves - 1) / 3;
  EXPECT_EQ(tree.depth(), 8);
  EXPECT_EQ(tree.node_count(), nodes);
  EXPECT_EQ(tree.known_cells(), leaves);
  const std::size_t heap = tree.memory().bytes - sizeof(Quadtree);
  EXPECT_GE(heap, nodes * kMinNodeBytes);
  EXPECT_LE(heap, nodes * kMaxNodeBytes);
  // Leaves alone: the paper's 64 B a cell (glibc release builds), within the allocator's slack.
  std::size_t leaf_bytes = 0;
  tree.for_each_known(
      [&](CellIndex c, const Cell&) { leaf_bytes += malloc_usable_size(tree.find_leaf(c)) + 8; });
  EXPECT_GE(leaf_bytes, leaves * kMinNodeBytes);
  EXPECT_LE(leaf_bytes, leaves * 72);
  EXPECT_LT(leaf_bytes, heap);
}

TEST(Quadtree, ClearFreesEverything) {
  Quadtree tree;
  for (std::int32_t k = -500; k < 500; ++k) tree.fuse({k, 3 * k}, {1.0f, 1.0f});
  EXPECT_GT(tree.memory().bytes, 1000u * 64u);
  tree.update_window({1, 2});
  tree.clear();
  EXPECT_EQ(tree.node_count(), 0u);
  EXPECT_EQ(tree.memory().bytes, sizeof(Quadtree));
  EXPECT_EQ(tree.known_cells(), 0u);
  EXPECT_FALSE(tree.known_bounds().has_value());
  EXPECT_FALSE(tree.is_known({0, 0}));
  tree.set({-9, -9}, {2.0f, 1.0f});  // usable again
  EXPECT_EQ(tree.known_bounds(), CellBox::single({-9, -9}));
  EXPECT_EQ(tree.node_count(), 1u);
}

TEST(Quadtree, CopyIsDeepAndMoveTransfers) {
  Quadtree a;
  for (std::int32_t k = 0; k < 300; ++k)
    a.set({k * 17 - 2000, k * k}, {static_cast<float>(k), 1.0f});
  Quadtree b = a;
  EXPECT_EQ(content_checksum(a), content_checksum(b));
  EXPECT_EQ(a.memory().bytes, b.memory().bytes);
  EXPECT_NE(a.find_leaf({-2000, 0}), b.find_leaf({-2000, 0}));
  b.set({-2000, 0}, {42.0f, 1.0f});
  EXPECT_EQ(a.find({-2000, 0})->height, 0.0f);
  const std::uint64_t sum_b = content_checksum(b);
  Node* leaf = b.find_leaf({-2000, 0});
  Quadtree c = std::move(b);
  EXPECT_EQ(content_checksum(c), sum_b);
  EXPECT_EQ(c.find_leaf({-2000, 0}), leaf);  // moving keeps the leaves where they are
  EXPECT_EQ(b.known_cells(), 0u);            // NOLINT(bugprone-use-after-move): defined empty
  EXPECT_EQ(b.memory().bytes, sizeof(Quadtree));
  a = c;
  EXPECT_EQ(content_checksum(a), sum_b);
  a = std::move(c);
  EXPECT_EQ(content_checksum(a), sum_b);
  EXPECT_EQ(a.known_bounds(), brute_bounds([&] {
              std::vector<CellIndex> v;
              a.for_each_known([&](CellIndex x, const Cell&) { v.push_back(x); });
              return v;
            }()));
}

TEST(Quadtree, UpdateWindowOnlyRecordsTheWindow) {
  const MapGeometry geometry(0.1);
  const WindowConfig config{2.05};
  Quadtree tree(geometry, config);
  DenseGrid grid(geometry, config);
  tree.update_window({-40, 17});
  grid.update_window({-40, 17});
  EXPECT_EQ(tree.window(), grid.window());
  EXPECT_EQ(tree.window(), CellBox::around({-40, 17}, 21));
  EXPECT_EQ(tree.node_count(), 0u);
  EXPECT_EQ(tree.window_config().half_extent_m, 2.05);
  // At the ends of the index range the centre is clamped so the box stays representable.
  tree.update_window({INT32_MAX, INT32_MIN});
  EXPECT_EQ(tree.window(), (CellBox{{INT32_MAX - 43, INT32_MIN}, {INT32_MAX, INT32_MIN + 43}}));
}

}  // namespace
}  // namespace burrow::map
