// Gap bridging (gap_bridging.h, inside assess_traversability) against a brute-force reference on
// random maps, and the step shadow it is for: bridged for planning, still unexplored for frontier
// detection.

#include "burrow/terrain/gap_bridging.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>

#include "burrow/terrain/pipeline.h"
#include "burrow/terrain/traversability.h"
#include "reference.h"

namespace burrow::terrain {
namespace {

using map::CellBox;
using map::CellIndex;
using testing::random_scene;

// The rule read literally, cell by cell: an unknown cell is bridged when, along its row or its
// column inside the box, the nearest known cells on both sides exist, are traversable by
// equation (3), are at most max_gap unknown cells apart and differ in height by at most
// min(rise, g_max * (gap + 1)).
std::vector<std::uint8_t> reference_bridged(const map::DenseGrid& g, const CellBox& box,
                                            const TerrainConfig& c) {
  std::vector<std::uint8_t> codes = testing::reference_traversable(g, box, c.g_max);
  const auto cols = static_cast<int>(box.cols());
  auto code = [&](CellIndex n) {
    return codes[static_cast<std::size_t>((n.i - box.min.i) * cols + (n.j - box.min.j))];
  };
  auto known = [&](CellIndex n) { return testing::known_in_box(g, box, n); };
  // Walks from c in direction (di, dj) to the first known cell in the box.
  auto nearest = [&](CellIndex c0, int di, int dj) -> std::optional<CellIndex> {
    for (CellIndex n{c0.i + di, c0.j + dj}; box.contains(n); n = {n.i + di, n.j + dj}) {
      if (known(n)) return n;
    }
    return std::nullopt;
  };
  auto bridged_along = [&](CellIndex c0, int di, int dj) {
    const auto a = nearest(c0, -di, -dj);
    const auto b = nearest(c0, di, dj);
    if (!a || !b) return false;
    const int gap = std::abs((b->i - a->i) + (b->j - a->j)) - 1;
    if (gap > c.bridge_max_gap_cells) return false;
    if (code(*a) != kTraversable || code(*b) != kTraversable) return false;
    const double rise = std::abs(double{g.find(*a)->height} - double{g.find(*b)->height});
    return rise <= c.bridge_max_rise && rise <= c.g_max * (gap + 1);
  };
  std::vector<std::uint8_t> out = codes;
  for (int i = box.min.i; i < box.max.i; ++i) {
    for (int j = box.min.j; j < box.max.j; ++j) {
      const CellIndex c0{i, j};
      if (known(c0)) continue;
      if (bridged_along(c0, 0, 1) || bridged_along(c0, 1, 0)) {
        out[static_cast<std::size_t>((i - box.min.i) * cols + (j - box.min.j))] = kBridged;
      }
    }
  }
  return out;
}

// Rows of runs of known and unknown cells, 1 to 20 long (the bridging kernels take eight cells
// at a time where a run allows), over a box up to 90 cells wide; heights as random_scene's.
testing::RandomScene runs_scene(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> side(1, 90), run(1, 20), origin(-5, 5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int rows = side(rng), cols = side(rng);
  const CellIndex o{origin(rng), origin(rng)};
  testing::RandomScene s{map::DenseGrid{map::MapGeometry(0.075)}, {o, {o.i + rows, o.j + cols}}};
  for (int i = o.i - 1; i <= o.i + rows; ++i) {
    bool known = u(rng) < 0.5;
    for (int j = o.j - 1; j <= o.j + cols;) {
      const int len = run(rng);
      for (int k = 0; k < len && j <= o.j + cols; ++k, ++j) {
        if (!known) continue;
        double h = 0.01 * i + 0.005 * j + 0.05 * std::floor(u(rng) * 3.0);
        if (u(rng) < 0.05) h += 0.5;
        s.grid.set({i, j}, {static_cast<float>(h), 1e-4f});
      }
      known = !known;
    }
  }
  return s;
}

TEST(GapBridging, MatchesTheRuleOnRandomMaps) {
  std::mt19937_64 rng(11);
  const double gmax[] = {0.0, 0.05, 0.1, 0.3};
  const int gaps[] = {1, 2, 3, 6};
  const double rises[] = {0.0, 0.1, 0.25, 10.0};
  int bridged_cells = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const auto s = trial % 3 == 2 ? runs_scene(rng) : random_scene(rng);
    TerrainConfig c;
    c.resolution = 0.075;
    c.g_max = gmax[rng() % 4];
    c.bridge_max_gap_cells = gaps[rng() % 4];
    c.bridge_max_rise = rises[rng() % 4];
    TerrainLayers L;
    const auto view = s.grid.view(s.box);
    assess_traversability(view, c, L);
    const auto expect = reference_bridged(s.grid, s.box, c);
    ASSERT_EQ(L.traversable, expect) << "trial " << trial;
    for (const auto v : expect) bridged_cells += v == kBridged;
  }
  EXPECT_GT(bridged_cells, 1000);  // the random maps do exercise the rule
}

TEST(GapBridging, OffByDefaultAsInThePaper) {
  std::mt19937_64 rng(12);
  const TerrainConfig c;
  EXPECT_EQ(c.bridge_max_gap_cells, 0);
  for (int trial = 0; trial < 50; ++trial) {
    const auto s = random_scene(rng);
    TerrainLayers L;
    const auto view = s.grid.view(s.box);
    assess_traversability(view, c, L);
    ASSERT_EQ(L.traversable, testing::reference_traversable(s.grid, s.box, c.g_max));
  }
}

// A corridor 5 cells wide along j: floor at 0 up to j = 9, a step down to -0.12 m whose foot
// (j = 10..13) the sensor did not see, lower floor from j = 14 on.
map::DenseGrid step_down(double lower = -0.12, int shadow_end = 13) {
  map::DenseGrid g{map::MapGeometry(0.075)};
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 30; ++j) {
      if (j >= 10 && j <= shadow_end) continue;
      g.set({i, j}, {j < 10 ? 0.0f : static_cast<float>(lower), 1e-4f});
    }
  }
  return g;
}

TerrainConfig step_config() {
  TerrainConfig c;
  c.resolution = 0.075;
  c.g_max = 0.08;
  c.robot_radius = 0.0;
  c.bridge_max_gap_cells = 6;
  c.bridge_max_rise = 0.2;
  return c;
}

TEST(GapBridging, APlannerGoesDownAStepWhoseFootIsInShadow) {
  const map::DenseGrid g = step_down();
  const CellBox box{{0, 0}, {5, 30}};
  TerrainPipeline off([] {
    TerrainConfig c = step_config();
    c.bridge_max_gap_cells = 0;
    return c;
  }());
  off.run(g.view(box));
  EXPECT_FALSE(off.planner().plan(off.layers(), {2, 2}, {2, 25}, 0).found);

  TerrainPipeline on(step_config());
  on.run(g.view(box));
  const TerrainLayers& L = on.layers();
  for (int i = 0; i < 5; ++i) {
    for (int j = 10; j <= 13; ++j) EXPECT_EQ(L.traversable[L.offset({i, j})], kBridged);
  }
  const PathResult p = on.planner().plan(L, {2, 2}, {2, 25}, 0);
  ASSERT_TRUE(p.found);
  // The strip is still unexplored: the cells on both sides of it stay frontiers, and no bridged
  // cell is one.
  EXPECT_EQ(L.frontier[L.offset({2, 9})], 1);
  EXPECT_EQ(L.frontier[L.offset({2, 14})], 1);
  for (int j = 10; j <= 13; ++j) EXPECT_EQ(L.frontier[L.offset({2, j})], 0);
}

TEST(GapBridging, LeavesDropsTooHighOrStripsTooWide) {
  const CellBox box{{0, 0}, {5, 30}};
  const TerrainConfig c = step_config();
  auto bridged = [&](const map::DenseGrid& g, TerrainConfig cfg) {
    TerrainLayers L;
    assess_traversability(g.view(box), cfg, L);
    return L.traversable[L.offset({2, 11})] == kBridged;
  };
  EXPECT_TRUE(bridged(step_down(-0.19), c));       // below the rise limit (0.2 m)
  EXPECT_FALSE(bridged(step_down(-0.21), c));      // above it: maybe a ledge, not a step
  EXPECT_TRUE(bridged(step_down(-0.12, 15), c));   // 6 unknown cells
  EXPECT_FALSE(bridged(step_down(-0.12, 16), c));  // 7
  TerrainConfig one = c;
  one.bridge_max_gap_cells = 3;
  EXPECT_FALSE(bridged(step_down(), one));  // the strip is 4 cells wide
  // Two cells apart (one unknown between): at most g_max * 2 = 0.16 m, whatever the rise limit.
  map::DenseGrid narrow = step_down(-0.17, 10);
  TerrainConfig high = c;
  high.bridge_max_rise = 1.0;
  TerrainLayers L;
  assess_traversability(narrow.view(box), high, L);
  EXPECT_EQ(L.traversable[L.offset({2, 10})], kUnknown);
}

TEST(GapBridging, NeedsTraversableCellsOnBothSidesInsideTheBox) {
  const TerrainConfig c = step_config();
  map::DenseGrid g = step_down();
  // A rock on the lower side of row 2: it and its three known neighbours are steep, so rows
  // 1-3 end on an untraversable cell there and their strips stay unknown; rows 0 and 4 do not.
  g.set({2, 14}, {0.5f, 1e-4f});
  TerrainLayers L;
  const CellBox box{{0, 0}, {5, 30}};
  assess_traversability(g.view(box), c, L);
  for (int i = 1; i <= 3; ++i) EXPECT_EQ(L.traversable[L.offset({i, 13})], kUnknown) << i;
  EXPECT_EQ(L.traversable[L.offset({0, 13})], kBridged);
  EXPECT_EQ(L.traversable[L.offset({4, 13})], kBridged);
  // The box ends inside the strip: nothing on the far side, nothing bridged.
  TerrainLayers cut;
  const CellBox short_box{{0, 0}, {5, 12}};
  assess_traversability(g.view(short_box), c, cut);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(cut.traversable[cut.offset({i, 11})], kUnknown);
}

TEST(GapBridging, ConfigIsValidated) {
  TerrainConfig c;
  c.bridge_max_gap_cells = -1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.bridge_max_gap_cells = 4;
  c.bridge_max_rise = -0.1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.bridge_max_rise = std::nan("");
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.bridge_max_rise = 0.2;
  EXPECT_NO_THROW(validate(c));
}

}  // namespace
}  // namespace burrow::terrain
