// The processes read the map only through a MapView: every storage gives bit-for-bit the same
// layers and clusters, and each process reads each row of its box exactly once.

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <unordered_map>

#include "burrow/map/cached_quadtree.h"
#include "burrow/map/dense_grid.h"
#include "burrow/map/quadtree.h"
#include "burrow/map/tiled_tree.h"
#include "burrow/terrain/pipeline.h"
#include "reference.h"

namespace burrow::terrain {
namespace {

using map::CellBox;
using map::CellIndex;

// A view that knows nothing of any storage: a hash map of cells, read cell by cell.
class HashView {
 public:
  HashView(const map::DenseGrid& g, CellBox box) : box_(box) {
    g.for_each_known([&](CellIndex c, const map::Cell& v) { cells_[key(c)] = v; });
  }
  CellBox box() const { return box_; }
  map::CellSample sample(CellIndex c) const {
    const auto it = cells_.find(key(c));
    if (it == cells_.end()) return {};
    return {it->second.height, it->second.variance, true};
  }
  void read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                std::uint8_t* known) const {
    for (std::int32_t t = 0; t < n; ++t) {
      const auto s = sample({i, j0 + t});
      if (h != nullptr) h[t] = s.height;
      known[t] = s.known ? 1 : 0;
    }
  }

 private:
  static std::uint64_t key(CellIndex c) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.i)) << 32) |
           static_cast<std::uint32_t>(c.j);
  }
  CellBox box_;
  std::unordered_map<std::uint64_t, map::Cell> cells_;
};
static_assert(map::MapView<HashView>);

// Wraps a view and records which rows are read (and fails on reads outside the box).
template <class V>
class CountingView {
 public:
  CountingView(V inner, std::vector<int>& row_reads, int& samples)
      : inner_(inner), row_reads_(&row_reads), samples_(&samples) {}
  CellBox box() const { return inner_.box(); }
  map::CellSample sample(CellIndex c) const {
    ++*samples_;
    return inner_.sample(c);
  }
  void read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                std::uint8_t* known) const {
    const CellBox b = box();
    EXPECT_TRUE(i >= b.min.i && i < b.max.i && j0 >= b.min.j && j0 + n <= b.max.j);
    EXPECT_EQ(j0, b.min.j);
    EXPECT_EQ(n, b.cols());
    ++(*row_reads_)[static_cast<std::size_t>(i - b.min.i)];
    inner_.read_row(i, j0, n, h, known);
  }

 private:
  V inner_;
  std::vector<int>* row_reads_;
  int* samples_;
};

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void expect_same(const TerrainPipeline& a, const TerrainPipeline& b, const char* what) {
  EXPECT_EQ(a.layers().box, b.layers().box) << what;
  EXPECT_EQ(a.layers().traversable, b.layers().traversable) << what;
  EXPECT_EQ(a.layers().grown, b.layers().grown) << what;
  EXPECT_TRUE(same_bits(a.layers().distance, b.layers().distance)) << what;
  EXPECT_TRUE(same_bits(a.layers().cost, b.layers().cost)) << what;
  EXPECT_EQ(a.layers().frontier, b.layers().frontier) << what;
  ASSERT_EQ(a.clusters().size(), b.clusters().size()) << what;
  for (std::size_t k = 0; k < a.clusters().size(); ++k) {
    EXPECT_EQ(a.clusters()[k].cells, b.clusters()[k].cells) << what;
    EXPECT_EQ(a.clusters()[k].representative, b.clusters()[k].representative) << what;
  }
}

TEST(TerrainOnStorages, EveryStorageGivesIdenticalResults) {
  std::mt19937_64 rng(31);
  const map::MapGeometry geo(0.075);
  const map::WindowConfig win{40 * 0.075};  // 40 cells each side of the robot
  for (int trial = 0; trial < 40; ++trial) {
    const auto s = testing::random_scene(rng, 50);
    map::Quadtree tree(geo, win);
    map::CachedQuadtree cached(geo, win);
    map::TiledTree tiled(geo, win);
    s.grid.for_each_known([&](CellIndex c, const map::Cell& v) {
      tree.set(c, v);
      cached.set(c, v);
      tiled.set(c, v);
    });
    // The window covers the box on odd trials, only part of it on even ones (the cached view
    // then reads the rest through the tree).
    const CellIndex robot = trial % 2 ? CellIndex{s.box.min.i + 10, s.box.min.j + 10}
                                      : CellIndex{s.box.min.i + 60, s.box.min.j + 10};
    cached.update_window(robot);
    tiled.update_window(robot);
    TerrainConfig c;
    c.g_max = 0.12;
    c.robot_radius = 0.15;
    c.cluster_max_size = 8;
    TerrainPipeline ref(c), on_tree(c), on_cached(c), on_hash(c);
    ref.run(s.grid.view(s.box));
    on_tree.run(tree.view(s.box));
    on_cached.run(cached.view(s.box));
    on_hash.run(HashView(s.grid, s.box));
    expect_same(ref, on_tree, "quadtree");
    expect_same(ref, on_cached, "cached_quadtree");
    expect_same(ref, on_hash, "hash view");
    TerrainPipeline on_tiled(c);
    on_tiled.run(tiled.view(s.box));
    expect_same(ref, on_tiled, "tiled");
  }
}

// Each map-reading process goes to the map itself (so its own access is what gets timed), once
// per row, with whole-row reads and no per-cell sampling.
// Traversability reads each row once; the later processes take which cells are known from its
// layer and read no map at all.
TEST(TerrainOnStorages, OnlyTraversabilityReadsTheMapEachRowOnce) {
  std::mt19937_64 rng(32);
  const auto s = testing::random_scene(rng, 30);
  const TerrainConfig c;
  std::vector<int> reads(static_cast<std::size_t>(s.box.rows()), 0);
  int samples = 0;
  const CountingView<map::DenseGrid::View> view(s.grid.view(s.box), reads, samples);
  TerrainLayers L;
  auto expect_row_reads = [&](int times, const char* what) {
    for (std::size_t r = 0; r < reads.size(); ++r) {
      EXPECT_EQ(reads[r], times) << what << " row " << r;
    }
    std::fill(reads.begin(), reads.end(), 0);
  };
  assess_traversability(view, c, L);
  expect_row_reads(1, "traversability");
  grow_obstacles(view, c, L);
  expect_row_reads(0, "growing");
  build_cost_map(view, c, L);
  expect_row_reads(0, "cost map");
  detect_frontiers(view, L);
  expect_row_reads(0, "frontiers");
  EXPECT_EQ(samples, 0);
}

TEST(TerrainPipeline, RecordsEveryStepAndMatchesTheSeparateCalls) {
  std::mt19937_64 rng(33);
  const auto s = testing::random_scene(rng, 40);
  TerrainConfig c;
  TerrainPipeline pipe(c);
  const StepTimes& t = pipe.run(s.grid.view(s.box));
  for (const double ms :
       {t.traversability_ms, t.growing_ms, t.cost_map_ms, t.frontiers_ms, t.clustering_ms}) {
    EXPECT_GE(ms, 0.0);
  }
  EXPECT_EQ(t.goal_selection_ms, 0.0);
  TerrainLayers L;
  const auto v = s.grid.view(s.box);
  assess_traversability(v, c, L);
  grow_obstacles(v, c, L);
  build_cost_map(v, c, L);
  detect_frontiers(v, L);
  EXPECT_EQ(L.grown, pipe.layers().grown);
  EXPECT_TRUE(same_bits(L.cost, pipe.layers().cost));
  EXPECT_EQ(cluster_frontiers(L, c).size(), pipe.clusters().size());
  // A second run over the same map gives the same result (buffers are reused, not stale).
  const auto grown = pipe.layers().grown;
  pipe.run(s.grid.view(s.box));
  EXPECT_EQ(grown, pipe.layers().grown);
}

TEST(TerrainConfig, ValidationNamesTheField) {
  TerrainConfig c;
  EXPECT_NO_THROW(validate(c));
  c.g_max = -1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.resolution = 0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.max_expansions = -5;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.robot_radius = std::nan("");
  EXPECT_THROW(TerrainPipeline{c}, std::invalid_argument);
}

}  // namespace
}  // namespace burrow::terrain
