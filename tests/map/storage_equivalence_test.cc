// All four storages must hold bit-for-bit the same map for the same inputs, and their views
// must read the same cells, whatever the window does in between.

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "burrow/map/cached_quadtree.h"
#include "burrow/map/checksum.h"
#include "burrow/map/dense_grid.h"
#include "burrow/map/quadtree.h"
#include "burrow/map/tiled_tree.h"

namespace burrow::map {
namespace {

struct AllStorages {
  explicit AllStorages(WindowConfig w)
      : grid(MapGeometry{}, w),
        tree(MapGeometry{}, w),
        cached(MapGeometry{}, w),
        tiled(MapGeometry{}, w) {}
  DenseGrid grid;
  Quadtree tree;
  CachedQuadtree cached;
  TiledTree tiled;

  template <class F>
  void each(F&& f) {
    f(grid);
    f(tree);
    f(cached);
    f(tiled);
  }
};

// A random "cloud": a blob of measurements around a robot position, as one scan would give.
std::vector<CellMeasurement> random_cloud(std::mt19937_64& rng, CellIndex centre, int radius) {
  std::uniform_int_distribution<int> off(-radius, radius);
  std::uniform_real_distribution<float> h(-3.0f, 3.0f), v(1e-5f, 1e-1f);
  std::vector<CellMeasurement> cloud;
  const int n = std::uniform_int_distribution<int>(1, 400)(rng);
  for (int k = 0; k < n; ++k) {
    cloud.push_back({{centre.i + off(rng), centre.j + off(rng)}, {h(rng), v(rng)}});
  }
  return cloud;
}

template <class A, class B>
void expect_same_view(const A& a, const B& b, const CellBox& box, const char* what) {
  const auto va = a.view(box);
  const auto vb = b.view(box);
  const auto n = static_cast<std::int32_t>(box.cols());
  std::vector<float> ha(n), hb(n);
  std::vector<std::uint8_t> ka(n), kb(n);
  for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
    va.read_row(i, box.min.j, n, ha.data(), ka.data());
    vb.read_row(i, box.min.j, n, hb.data(), kb.data());
    // Known flags only (no heights) give the same flags.
    std::vector<std::uint8_t> kk(n, 7);
    vb.read_row(i, box.min.j, n, nullptr, kk.data());
    ASSERT_EQ(kk, kb) << what << " known-only row " << i;
    for (std::int32_t c = 0; c < n; ++c) {
      ASSERT_EQ(ka[c], kb[c]) << what << " row " << i << " col " << box.min.j + c;
      ASSERT_EQ(ha[c], hb[c]) << what << " row " << i << " col " << box.min.j + c;
      const CellSample sa = va.sample({i, box.min.j + c});
      const CellSample sb = vb.sample({i, box.min.j + c});
      ASSERT_EQ(sa.known, sb.known);
      ASSERT_EQ(sa.height, sb.height);
      ASSERT_EQ(sa.variance, sb.variance);
    }
  }
}

TEST(StorageEquivalence, RandomMissionGivesIdenticalMaps) {
  std::mt19937_64 rng(20261214);
  AllStorages s(WindowConfig{3.0});  // a small window (81 x 81 cells) so clouds straddle its edge
  CellIndex robot{-5, 7};
  std::uniform_int_distribution<int> step(-6, 6), jump(-400, 400), coin(0, 19);
  for (int scan = 0; scan < 400; ++scan) {
    // The robot mostly creeps, sometimes jumps (a relocalisation), in every direction.
    if (coin(rng) == 0) {
      robot = {robot.i + jump(rng), robot.j + jump(rng)};
    } else {
      robot = {robot.i + step(rng), robot.j + step(rng)};
    }
    const auto cloud = random_cloud(rng, robot, 60);
    s.each([&](auto& st) {
      st.update_window(robot);
      st.fuse_all(cloud);
    });
    if (coin(rng) < 3) {  // single-cell writes too
      const CellIndex c{robot.i + step(rng), robot.j + step(rng)};
      const Cell v{std::uniform_real_distribution<float>(-1, 1)(rng), 0.01f};
      s.each([&](auto& st) { st.set(c, v); });
    }
    if (scan % 40 == 0) {
      const CellBox box = CellBox::around(robot, 70);  // covers the window and beyond it
      expect_same_view(s.grid, s.tree, box, "quadtree");
      expect_same_view(s.grid, s.cached, box, "cached_quadtree");
      expect_same_view(s.grid, s.tiled, box, "tiled");
      ASSERT_TRUE(s.cached.cache_consistent());
    }
  }
  const std::uint64_t want = content_checksum(s.grid);
  EXPECT_EQ(content_checksum(s.tree), want);
  EXPECT_EQ(content_checksum(s.cached), want);
  EXPECT_EQ(content_checksum(s.tiled), want);
  EXPECT_EQ(s.tree.known_cells(), s.grid.known_cells());
  EXPECT_EQ(s.cached.known_cells(), s.grid.known_cells());
  EXPECT_EQ(s.tiled.known_cells(), s.grid.known_cells());
  EXPECT_EQ(s.tree.known_bounds(), s.grid.known_bounds());
  EXPECT_EQ(s.cached.known_bounds(), s.grid.known_bounds());
  EXPECT_EQ(s.tiled.known_bounds(), s.grid.known_bounds());
  // Random reads anywhere in the known box agree too.
  const CellBox b = *s.grid.known_bounds();
  std::uniform_int_distribution<int> ri(b.min.i - 5, b.max.i + 5), rj(b.min.j - 5, b.max.j + 5);
  for (int k = 0; k < 20000; ++k) {
    const CellIndex c{ri(rng), rj(rng)};
    const auto want_cell = s.grid.find(c);
    ASSERT_EQ(s.tree.find(c), want_cell);
    ASSERT_EQ(s.cached.find(c), want_cell);
    ASSERT_EQ(s.tiled.find(c), want_cell);
  }
}

TEST(StorageEquivalence, FusionMatchesClosedForm) {
  // Equations (1) and (2) applied k times to the same cell with measurements z_1..z_k give the
  // inverse-variance weighted mean and 1 / sum(1 / var).
  AllStorages s(WindowConfig{});
  const CellIndex c{-123456, 98765};
  const float z[] = {1.0f, 1.5f, 0.8f, 1.2f};
  const float v[] = {0.04f, 0.01f, 0.02f, 0.05f};
  double wsum = 0.0, zsum = 0.0;
  for (int k = 0; k < 4; ++k) {
    s.each([&](auto& st) { st.fuse(c, HeightMeasurement{z[k], v[k]}); });
    wsum += 1.0 / v[k];
    zsum += z[k] / v[k];
  }
  s.each([&](auto& st) {
    const auto cell = st.find(c);
    ASSERT_TRUE(cell.has_value());
    EXPECT_NEAR(cell->height, zsum / wsum, 1e-6);
    EXPECT_NEAR(cell->variance, 1.0 / wsum, 1e-8);
  });
}

}  // namespace
}  // namespace burrow::map
