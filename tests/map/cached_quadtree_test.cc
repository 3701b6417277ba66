#include "burrow/map/cached_quadtree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "burrow/map/checksum.h"
#include "burrow/map/dense_grid.h"
#include "cell_test_util.h"

namespace burrow::map {
namespace {

using test_util::random_measurement;
using test_util::same_bits;

// Every row of `box` and a sample of every cell, read through both views, bit for bit.
template <class A, class B>
::testing::AssertionResult views_agree(const A& a, const B& b, const CellBox& box) {
  const auto va = a.view(box);
  const auto vb = b.view(box);
  const auto n = static_cast<std::int32_t>(box.cols());
  std::vector<float> ha(n, -1.0f), hb(n, -2.0f);
  std::vector<std::uint8_t> ka(n, 7), kb(n, 9);
  for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
    va.read_row(i, box.min.j, n, ha.data(), ka.data());
    vb.read_row(i, box.min.j, n, hb.data(), kb.data());
    for (std::int32_t t = 0; t < n; ++t) {
      const CellSample sa = va.sample({i, box.min.j + t});
      const CellSample sb = vb.sample({i, box.min.j + t});
      if (ka[t] != kb[t] ||
          std::bit_cast<std::uint32_t>(ha[t]) != std::bit_cast<std::uint32_t>(hb[t]) ||
          sa.known != sb.known ||
          std::bit_cast<std::uint32_t>(sa.height) != std::bit_cast<std::uint32_t>(sb.height) ||
          std::bit_cast<std::uint32_t>(sa.variance) != std::bit_cast<std::uint32_t>(sb.variance)) {
        return ::testing::AssertionFailure() << "cell (" << i << ", " << box.min.j + t << ")";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// 0.1 m cells and a 2 m half extent: a 41 x 41 window, small enough for brute-force checks.
const MapGeometry kGeometry(0.1);
const WindowConfig kSmallWindow{2.0};
constexpr std::int32_t kHalf = 20;

TEST(CachedQuadtree, BeforeTheFirstWindowEverythingGoesToTheTree) {
  CachedQuadtree map(kGeometry, kSmallWindow);
  EXPECT_TRUE(map.window().empty());
  EXPECT_TRUE(map.cache_consistent());
  map.set({3, 4}, {1.0f, 0.5f});
  map.fuse({3, 4}, {3.0f, 0.5f});
  EXPECT_EQ(map.tree().find({3, 4}), map.find({3, 4}));
  EXPECT_FLOAT_EQ(map.find({3, 4})->height, 2.0f);
  EXPECT_EQ(map.memory().bytes,
            map.tree().memory().bytes - sizeof(Quadtree) + sizeof(CachedQuadtree));
}

TEST(CachedQuadtree, WindowIsTheSquareAroundTheRobot) {
  CachedQuadtree map(kGeometry, kSmallWindow);
  DenseGrid grid(kGeometry, kSmallWindow);
  map.update_window({-100, 55});
  grid.update_window({-100, 55});
  EXPECT_EQ(map.window(), CellBox::around({-100, 55}, kHalf));
  EXPECT_EQ(map.window(), grid.window());
  EXPECT_EQ(map.tree().window(), map.window());
  EXPECT_TRUE(map.cache_consistent());
}

TEST(CachedQuadtree, WritesInsideTheWindowCreateTreeLeaves) {
  CachedQuadtree map(kGeometry, kSmallWindow);
  map.update_window({0, 0});
  map.fuse({5, -5}, {1.0f, 1.0f});  // cache miss: the leaf is made through the tree
  const Quadtree::Node* leaf = map.tree().find_leaf({5, -5});
  ASSERT_NE(leaf, nullptr);
  EXPECT_EQ(map.find_leaf({5, -5}), leaf);
  map.fuse({5, -5}, {3.0f, 1.0f});  // cache hit: the same leaf is written
  EXPECT_EQ(map.tree().find_leaf({5, -5}), leaf);
  EXPECT_FLOAT_EQ(leaf->height, 2.0f);
  map.set({kHalf + 1, 0}, {4.0f, 1.0f});  // outside the window: straight to the tree
  EXPECT_EQ(map.tree().find({kHalf + 1, 0})->height, 4.0f);
  EXPECT_EQ(map.known_cells(), 2u);
  EXPECT_TRUE(map.cache_consistent());
  // Walking over the cell written outside picks it up in the grid.
  map.update_window({1, 0});
  EXPECT_EQ(map.find_leaf({kHalf + 1, 0}), map.tree().find_leaf({kHalf + 1, 0}));
  EXPECT_TRUE(map.cache_consistent());
}

// The central test: random robot motion (stays, small steps, medium steps, jumps without
// overlap) interleaved with writes inside and outside the window, checked after every move
// against the tree (every window cell) and against DenseGrid (contents and views).
TEST(CachedQuadtree, StaysConsistentUnderRandomMotionAndMatchesDenseGrid) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    CachedQuadtree map(kGeometry, kSmallWindow);
    DenseGrid grid(kGeometry, kSmallWindow);
    std::uniform_int_distribution<int> percent(0, 99);
    std::uniform_int_distribution<std::int32_t> small(-2, 2);
    std::uniform_int_distribution<std::int32_t> medium(-2 * kHalf, 2 * kHalf);
    std::uniform_int_distribution<std::int32_t> inside(-kHalf, kHalf);
    std::uniform_int_distribution<std::int32_t> anywhere(-400, 400);
    std::uniform_int_distribution<int> batch_size(0, 80);
    CellIndex robot{0, 0};
    std::vector<CellMeasurement> batch;
    for (int step = 0; step < 700; ++step) {
      const int motion = percent(rng);
      if (motion < 10) {
        // stay: update_window must be a no-op
      } else if (motion < 60) {
        robot = {robot.i + small(rng), robot.j + small(rng)};
      } else if (motion < 85) {
        robot = {robot.i + medium(rng), robot.j + medium(rng)};
      } else {
        robot = {anywhere(rng), anywhere(rng)};  // often no overlap at all
      }
      robot = {std::clamp(robot.i, -350, 350), std::clamp(robot.j, -350, 350)};
      map.update_window(robot);
      grid.update_window(robot);
      ASSERT_EQ(map.window(), grid.window());
      ASSERT_TRUE(map.cache_consistent()) << "seed " << seed << " step " << step;

      const int writes = percent(rng) / 4;
      for (int w = 0; w < writes; ++w) {
        const bool in_window = percent(rng) < 75;
        const CellIndex c = in_window ? CellIndex{robot.i + inside(rng), robot.j + inside(rng)}
                                      : CellIndex{anywhere(rng), anywhere(rng)};
        const HeightMeasurement m = random_measurement(rng);
        const int kind = percent(rng);
        if (kind < 30) {
          map.set(c, {m.height, m.variance});
          grid.set(c, {m.height, m.variance});
        } else if (kind < 85) {
          map.fuse(c, m);
          grid.fuse(c, m);
        } else {
          // A cloud: mostly around the robot, some cells beyond the window, repeats included.
          batch.clear();
          const int n = batch_size(rng);
          for (int b = 0; b < n; ++b) {
            const std::int32_t reach = percent(rng) < 80 ? kHalf / 4 : 2 * kHalf;
            std::uniform_int_distribution<std::int32_t> off(-reach, reach);
            batch.push_back({{robot.i + off(rng), robot.j + off(rng)}, random_measurement(rng)});
          }
          map.fuse_all(batch);
          grid.fuse_all(batch);
        }
      }
      ASSERT_TRUE(map.cache_consistent()) << "seed " << seed << " step " << step;

      if (step % 10 == 0) {
        const CellBox win = map.window();
        std::uniform_int_distribution<std::int32_t> extent(1, 3 * kHalf);
        const CellIndex a{robot.i + inside(rng) / 2, robot.j + inside(rng) / 2};
        const CellIndex far{anywhere(rng), anywhere(rng)};
        const CellIndex b{robot.i + medium(rng), robot.j + medium(rng)};
        const CellBox boxes[] = {
            win,  // exactly the window
            {a, {std::min(a.i + extent(rng), win.max.i), std::min(a.j + extent(rng), win.max.j)}},
            {b, {b.i + extent(rng), b.j + extent(rng)}},                       // overlapping or not
            {far, {far.i + extent(rng), far.j + extent(rng)}},                 // usually outside
            {{win.min.i - 3, win.min.j - 5}, {win.max.i + 4, win.max.j + 2}},  // around it
        };
        for (const CellBox& box : boxes) {
          ASSERT_TRUE(views_agree(grid, map, box)) << "seed " << seed << " step " << step;
        }
      }
    }
    EXPECT_EQ(map.known_cells(), grid.known_cells());
    EXPECT_EQ(map.known_bounds(), grid.known_bounds());
    EXPECT_EQ(content_checksum(map), content_checksum(grid));
    const CellBox all = *grid.known_bounds();
    for (std::int32_t i = all.min.i; i < all.max.i; ++i) {
      for (std::int32_t j = all.min.j; j < all.max.j; ++j) {
        ASSERT_TRUE(same_bits(map.find({i, j}), grid.find({i, j})));
        ASSERT_TRUE(same_bits(map.tree().find({i, j}), grid.find({i, j})));
      }
    }
  }
}

TEST(CachedQuadtree, DefaultWindowFollowsALongTraverse) {
  CachedQuadtree map;  // 7.5 cm cells, 12 m: a 321 x 321 window
  DenseGrid grid;
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::int32_t> off(-130, 130);
  CellIndex robot{0, 0};
  for (int scan = 0; scan < 40; ++scan) {
    robot = {robot.i + 9, robot.j + (scan % 3) - 1};
    map.update_window(robot);
    grid.update_window(robot);
    std::vector<CellMeasurement> cloud;
    for (int k = 0; k < 2000; ++k) {
      cloud.push_back({{robot.i + off(rng), robot.j + off(rng) / 8}, random_measurement(rng)});
    }
    map.fuse_all(cloud);
    grid.fuse_all(cloud);
  }
  EXPECT_EQ(map.window(), CellBox::around(robot, 160));
  EXPECT_TRUE(map.cache_consistent());
  EXPECT_EQ(content_checksum(map), content_checksum(grid));
  EXPECT_TRUE(views_agree(grid, map, map.window()));
  // One reference and one known flag per window cell.
  const std::size_t grid_refs = std::size_t{321} * 321 * (sizeof(Quadtree::Node*) + 1);
  EXPECT_EQ(map.memory().bytes,
            map.tree().memory().bytes - sizeof(Quadtree) + sizeof(CachedQuadtree) + grid_refs);
  EXPECT_EQ(map.memory().known_cells, grid.known_cells());
}

TEST(CachedQuadtree, ClearForgetsCellsButKeepsTheWindow) {
  CachedQuadtree map(kGeometry, kSmallWindow);
  map.update_window({10, 10});
  for (std::int32_t k = -30; k < 30; ++k) map.fuse({10 + k, 10 - k}, {1.0f, 1.0f});
  map.clear();
  EXPECT_EQ(map.known_cells(), 0u);
  EXPECT_EQ(map.tree().node_count(), 0u);
  EXPECT_EQ(map.window(), CellBox::around({10, 10}, kHalf));
  EXPECT_TRUE(map.cache_consistent());
  EXPECT_FALSE(map.is_known({10, 10}));
  map.set({10, 10}, {5.0f, 1.0f});
  EXPECT_EQ(map.find_leaf({10, 10}), map.tree().find_leaf({10, 10}));
  EXPECT_TRUE(map.cache_consistent());
}

TEST(CachedQuadtree, CopyRebuildsTheGridForTheCopiedTree) {
  CachedQuadtree a(kGeometry, kSmallWindow);
  a.update_window({0, 0});
  for (std::int32_t k = -25; k < 25; ++k) a.set({k, k / 2}, {static_cast<float>(k), 1.0f});
  a.update_window({7, -3});  // a shifted torus, so the copy must keep the offsets too
  CachedQuadtree b = a;
  EXPECT_TRUE(b.cache_consistent());
  EXPECT_EQ(content_checksum(a), content_checksum(b));
  EXPECT_NE(a.find_leaf({0, 0}), b.find_leaf({0, 0}));
  b.set({0, 0}, {99.0f, 1.0f});
  EXPECT_EQ(a.find({0, 0})->height, 0.0f);
  EXPECT_EQ(b.find({0, 0})->height, 99.0f);
  CachedQuadtree c = std::move(b);
  EXPECT_TRUE(c.cache_consistent());
  EXPECT_EQ(c.find({0, 0})->height, 99.0f);
  EXPECT_TRUE(b.cache_consistent());  // NOLINT(bugprone-use-after-move): defined empty
  EXPECT_EQ(b.known_cells(), 0u);
  a = c;
  EXPECT_TRUE(a.cache_consistent());
  EXPECT_EQ(a.find({0, 0})->height, 99.0f);
  c.update_window({100, 100});
  a = std::move(c);
  EXPECT_TRUE(a.cache_consistent());
  EXPECT_EQ(a.window(), CellBox::around({100, 100}, kHalf));
}

TEST(CachedQuadtree, WindowAtTheEndsOfTheIndexRange) {
  CachedQuadtree map(kGeometry, kSmallWindow);
  const CellIndex corners[] = {{INT32_MAX, INT32_MAX},
                               {INT32_MIN, INT32_MAX},
                               {INT32_MIN, INT32_MIN},
                               {INT32_MAX - 5, INT32_MIN + 3}};
  for (CellIndex corner : corners) {
    map.update_window(corner);
    const CellBox w = map.window();
    EXPECT_EQ(w.rows(), 2 * kHalf + 1);
    EXPECT_EQ(w.cols(), 2 * kHalf + 1);
    map.fuse(w.min, {1.0f, 1.0f});
    map.fuse({w.max.i - 1, w.max.j - 1}, {2.0f, 1.0f});
    map.fuse({corner.i, corner.j}, {3.0f, 1.0f});  // outside the clamped window at INT32_MAX
    EXPECT_TRUE(map.cache_consistent());
  }
  map.update_window({0, 0});
  EXPECT_TRUE(map.cache_consistent());
  for (CellIndex corner : corners) EXPECT_TRUE(map.is_known(corner));
}

TEST(CachedQuadtree, RejectsUnusableWindows) {
  EXPECT_THROW(CachedQuadtree(kGeometry, WindowConfig{-1.0}), std::invalid_argument);
  EXPECT_THROW(CachedQuadtree(kGeometry, WindowConfig{NAN}), std::invalid_argument);
  EXPECT_THROW(CachedQuadtree(kGeometry, WindowConfig{1e6}), std::invalid_argument);
  CachedQuadtree one(kGeometry, WindowConfig{0.0});  // a 1 x 1 window is legal
  one.update_window({4, 4});
  one.fuse({4, 4}, {1.0f, 1.0f});
  one.update_window({5, 4});
  EXPECT_TRUE(one.cache_consistent());
  EXPECT_TRUE(one.is_known({4, 4}));
}

}  // namespace
}  // namespace burrow::map
