// On the robot window the terrain processes see nothing beyond the box; the explorer keeps only
// frontiers in the interior where the layers equal a run over the whole map. No false frontiers
// along the window border, and no true frontier inside the interior lost.

#include "burrow/explore/border_frontiers.h"

#include <gtest/gtest.h>

#include <random>

#include "burrow/explore/exploration_core.h"
#include "burrow/map/dense_grid.h"
#include "burrow/terrain/frontiers.h"
#include "mission.h"

namespace burrow::explore::testing {
namespace {

std::size_t count_frontiers(const terrain::TerrainLayers& L) {
  std::size_t n = 0;
  for (const std::uint8_t f : L.frontier) n += f;
  return n;
}

// Runs the core once over the window of a grid centred on `robot`.
void run_once(ExplorationCore& core, map::DenseGrid& grid, CellIndex robot) {
  grid.update_window(robot);
  const map::Point2 p = grid.geometry().centre_of(robot);
  core.process(grid.view(grid.window()), control::Pose2{p.x, p.y, 0.0}, 0.0);
}

TEST(BorderFrontiers, MarginCoversGrowingAndEquationThree) {
  terrain::TerrainConfig c;
  c.resolution = 0.1;
  c.robot_radius = 0.2;  // 2 cells
  EXPECT_EQ(unreliable_border_cells(c), 3);
  c.robot_radius = 0.25;  // 2.5 cells: still 2 whole cells of growing
  EXPECT_EQ(unreliable_border_cells(c), 3);
  c.robot_radius = 0.0;
  EXPECT_EQ(unreliable_border_cells(c), 1);
  const CellBox box{{0, 0}, {10, 8}};
  EXPECT_EQ(interior_of(box, 3), (CellBox{{3, 3}, {7, 5}}));
  EXPECT_TRUE(interior_of(box, 4).empty());
}

TEST(BorderFrontiers, FloorLargerThanTheWindowHasNoFrontier) {
  const ExplorerConfig config = test_config();
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  for (int i = -150; i < 150; ++i) {
    for (int j = -150; j < 150; ++j) grid.set({i, j}, {0.0f, 1e-4f});
  }
  ExplorationCore core(config, grid.geometry());
  run_once(core, grid, {0, 0});
  EXPECT_EQ(count_frontiers(core.layers()), 0u);
  EXPECT_TRUE(core.clusters().empty());
  // The processes alone would put a frontier on every cell of the border ring.
  EXPECT_EQ(core.border_frontiers_dropped(), 4 * (core.layers().box.rows() - 1));
}

TEST(BorderFrontiers, WallTopAcrossTheBorderIsNoFrontier) {
  // A corridor along x (rows j < 12) with a one-cell rock face at j = 12 and nothing known
  // behind it, and a walled branch going up from it. With the robot up the branch, the window's
  // bottom row is the rock face: inside the box the rock looks flat (its floor neighbour is
  // outside) and has unknown cells behind it, so the processes alone make it a frontier. A
  // whole-map run knows it is a wall.
  const ExplorerConfig config = test_config();
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  for (int i = -60; i <= 60; ++i) {
    for (int j = -20; j <= 12; ++j) grid.set({i, j}, {j == 12 ? 1.0f : 0.0f, 1e-4f});
  }
  for (int i = -7; i <= 7; ++i) {
    for (int j = 12; j < 100; ++j) {
      grid.set({i, j}, {std::abs(i) == 7 ? 1.0f : 0.0f, 1e-4f});
    }
  }
  ExplorationCore core(config, grid.geometry());
  const std::int32_t half = grid.geometry().cells_for(config.window.half_extent_m);
  run_once(core, grid, {0, 12 + half});
  ASSERT_EQ(core.layers().box.min.j, 12);
  EXPECT_EQ(count_frontiers(core.layers()), 0u);
  EXPECT_TRUE(core.clusters().empty());
  EXPECT_GT(core.border_frontiers_dropped(), 0);
  const MapFrontiers ref =
      brute_force_frontiers(grid, config.terrain.g_max, config.terrain.robot_radius, {0, 0}, 1.0);
  // (The corridor's far ends are real frontiers, but none lies in the window.)
  for (const CellIndex f : ref.frontiers) EXPECT_FALSE(core.layers().box.contains(f));
}

// Random maps: floor with steps, rock blobs and unknown holes, larger than the window. The
// explorer's frontier layer must equal the whole-map brute force inside the interior and be
// empty outside it; its grown layer must agree with the brute force over the interior.
TEST(BorderFrontiers, InteriorMatchesTheWholeMapReference) {
  const ExplorerConfig config = test_config();
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 12; ++trial) {
    SCOPED_TRACE(trial);
    map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
    struct Disc {
      double i, j, r;
      int kind;  // 0 unknown hole, 1 rock, 2 raised floor step (traversable or not)
      float h;
    };
    std::vector<Disc> discs;
    const int n = 10 + static_cast<int>(u(rng) * 30);
    for (int k = 0; k < n; ++k) {
      discs.push_back({u(rng) * 130 - 65, u(rng) * 130 - 65, 1 + u(rng) * 8,
                       static_cast<int>(u(rng) * 3), static_cast<float>(u(rng) * 0.3)});
    }
    // Some trials end the known map inside the window, some beyond it.
    const int extent = 30 + static_cast<int>(u(rng) * 35);
    for (int i = -extent; i <= extent; ++i) {
      for (int j = -extent; j <= extent; ++j) {
        float h = static_cast<float>(0.01 * std::sin(0.3 * i) * std::cos(0.2 * j));
        bool known = true;
        for (const Disc& d : discs) {
          if ((i - d.i) * (i - d.i) + (j - d.j) * (j - d.j) > d.r * d.r) continue;
          if (d.kind == 0) known = false;
          if (d.kind == 1) h = 1.0f;
          if (d.kind == 2) h += d.h;
        }
        if (known) grid.set({i, j}, {h, 1e-4f});
      }
    }
    ExplorationCore core(config, grid.geometry());
    const CellIndex robot{static_cast<int>(u(rng) * 20 - 10), static_cast<int>(u(rng) * 20 - 10)};
    run_once(core, grid, robot);
    const MapFrontiers ref =
        brute_force_frontiers(grid, config.terrain.g_max, config.terrain.robot_radius, robot, 1.0);
    const terrain::TerrainLayers& L = core.layers();
    const CellBox interior = core.interior();
    ASSERT_FALSE(interior.empty());
    std::size_t expected = 0, mismatches = 0;
    for (std::int32_t i = L.box.min.i; i < L.box.max.i; ++i) {
      for (std::int32_t j = L.box.min.j; j < L.box.max.j; ++j) {
        const CellIndex c{i, j};
        const bool inside = interior.contains(c);
        const bool want = inside && ref.is_frontier(c);
        expected += want ? 1 : 0;
        if ((L.frontier[L.offset(c)] != 0) != want) ++mismatches;
        if (inside && (L.grown[L.offset(c)] == terrain::kTraversable) != ref.is_node(c)) {
          ++mismatches;
        }
      }
    }
    EXPECT_EQ(mismatches, 0u);
    EXPECT_EQ(count_frontiers(L), expected);
    // Every cluster member is an interior frontier.
    for (const terrain::FrontierCluster& cl : core.clusters()) {
      for (const CellIndex c : cl.cells) EXPECT_TRUE(interior.contains(c));
    }
  }
}

}  // namespace
}  // namespace burrow::explore::testing

namespace burrow::explore::testing {
namespace {

TEST(RememberedFrontiers, ForgottenOnceMappedFromAfarKeptWhileStillOpen) {
  const ExplorerConfig config = test_config();
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  // A known square with frontiers all round it, then a second patch far away.
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) grid.set({i, j}, {0.0f, 1e-4f});
  }
  for (int i = 180; i <= 220; ++i) {
    for (int j = -5; j <= 5; ++j) grid.set({i, j}, {0.0f, 1e-4f});
  }
  ExplorationCore core(config, grid.geometry());
  run_once(core, grid, {0, 0});
  const std::size_t seen = core.memory().frontiers().size();
  ASSERT_GT(seen, 4u);
  run_once(core, grid, {200, 0});  // the square is left behind
  std::size_t left_side = 0;
  for (const RememberedFrontier& f : core.memory().frontiers()) {
    if (!f.live && f.cell.i == -20) ++left_side;
  }
  ASSERT_GT(left_side, 0u);
  // Nothing changed in the map: nothing is forgotten.
  const auto is_known = [&](CellIndex c) { return grid.is_known(c); };
  EXPECT_EQ(core.forget_closed_frontiers(is_known), 0u);
  // The strip beyond the square's west edge gets mapped (a long-range sensor): the frontiers
  // along that edge are closed, those elsewhere stay.
  for (int i = -30; i < -20; ++i) {
    for (int j = -30; j <= 30; ++j) grid.set({i, j}, {0.0f, 1e-4f});
  }
  EXPECT_GT(core.forget_closed_frontiers(is_known), 0u);
  std::size_t old_left = 0, old_other = 0;
  for (const RememberedFrontier& f : core.memory().frontiers()) {
    if (f.live) continue;
    bool west_only = true;
    for (const CellIndex c : f.cells) west_only = west_only && c.i == -20 && std::abs(c.j) < 20;
    (west_only ? old_left : old_other) += 1;
  }
  EXPECT_EQ(old_left, 0u);
  EXPECT_GT(old_other, 0u);
}

}  // namespace
}  // namespace burrow::explore::testing

namespace burrow::explore::testing {
namespace {

// forget_closed_frontiers told which cells changed forgets exactly what a check of every
// remembered frontier forgets: two cores see the same runs and the same map, one is given the
// box of each change, the other checks everything. The map gains random patches between runs,
// some next to frontiers left far behind, some covering a frontier's neighbours only partly, and
// the robot moves on so frontiers keep leaving the window.
TEST(RememberedFrontiers, ForgettingOnlyNearChangedCellsMatchesCheckingEveryFrontier) {
  const ExplorerConfig config = test_config();
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  std::mt19937_64 rng(21);
  std::uniform_int_distribution<int> where(-400, 400), size(1, 25);
  auto patch = [&](int i0, int j0, int h, int w) {
    for (int i = i0; i < i0 + h; ++i) {
      for (int j = j0; j < j0 + w; ++j) grid.set({i, j}, {0.0f, 1e-4f});
    }
    return map::CellBox{{i0, j0}, {i0 + h, j0 + w}};
  };
  for (int k = 0; k < 60; ++k) patch(where(rng), where(rng), size(rng), size(rng));
  ExplorationCore pruned(config, grid.geometry()), full(config, grid.geometry());
  const auto is_known = [&](CellIndex c) { return grid.is_known(c); };
  std::size_t forgotten = 0;
  double t = 0.0;
  for (int step = 0; step < 40; ++step) {
    const CellIndex robot{where(rng), where(rng)};
    patch(robot.i - 10, robot.j - 10, 21, 21);  // the robot stands on known ground
    grid.update_window(robot);
    const map::Point2 p = grid.geometry().centre_of(robot);
    t += 0.2;
    for (ExplorationCore* core : {&pruned, &full}) {
      core->process(grid.view(grid.window()), control::Pose2{p.x, p.y, 0.0}, t);
    }
    // A change: near a remembered frontier outside the window, or anywhere.
    map::CellBox changed{};
    const auto& remembered = full.memory().frontiers();
    for (int c = 0; c < 3; ++c) {
      if (!remembered.empty() && c < 2) {
        const RememberedFrontier& f =
            remembered[std::uniform_int_distribution<std::size_t>(0, remembered.size() - 1)(rng)];
        const CellIndex at = f.cells[f.cells.size() / 2];
        changed =
            changed.united(patch(at.i - size(rng) / 2, at.j - size(rng) / 2, size(rng), size(rng)));
      } else {
        changed = changed.united(patch(where(rng), where(rng), size(rng), size(rng)));
      }
    }
    const std::size_t a = pruned.forget_closed_frontiers(is_known, changed);
    const std::size_t b = full.forget_closed_frontiers(is_known);
    ASSERT_EQ(a, b) << "step " << step;
    ASSERT_TRUE(pruned.memory().frontiers() == full.memory().frontiers()) << "step " << step;
    forgotten += b;
  }
  EXPECT_GT(forgotten, 5u);
  EXPECT_GT(full.memory().frontiers().size(), 5u);
}

}  // namespace
}  // namespace burrow::explore::testing
