// Segment traversal, node search and path shortening against brute force.

#include "burrow/explore/layer_queries.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "burrow/terrain/planner.h"

namespace burrow::explore {
namespace {

using map::CellBox;
using map::CellIndex;
using map::Point2;

// Layers over `box` with the given planning nodes (grown traversable), cost 0 on nodes.
terrain::TerrainLayers make_layers(const CellBox& box, const std::vector<std::uint8_t>& node) {
  terrain::TerrainLayers L;
  L.box = box;
  L.traversable.assign(L.cells(), terrain::kTraversable);
  L.grown.resize(L.cells());
  L.cost.resize(L.cells());
  L.distance.assign(L.cells(), 1.0f);
  L.frontier.assign(L.cells(), 0);
  for (std::size_t k = 0; k < L.cells(); ++k) {
    L.grown[k] = node[k] ? terrain::kTraversable : terrain::kUntraversable;
    L.cost[k] = node[k] ? 0.0f : std::nanf("");
  }
  return L;
}

std::vector<CellIndex> cells_on(const map::MapGeometry& g, Point2 a, Point2 b) {
  std::vector<CellIndex> out;
  for_each_cell_on_segment(g, a, b, [&](CellIndex c) {
    out.push_back(c);
    return true;
  });
  return out;
}

TEST(SegmentCells, CoversEverySampledPointInOrder) {
  const map::MapGeometry g(0.1);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 300; ++trial) {
    const Point2 a{u(rng), u(rng)};
    const Point2 b = trial % 3 == 0 ? Point2{a.x + 0.03, a.y - 0.02} : Point2{u(rng), u(rng)};
    const std::vector<CellIndex> cells = cells_on(g, a, b);
    ASSERT_FALSE(cells.empty());
    EXPECT_EQ(cells.front(), g.index_of(a));
    EXPECT_EQ(cells.back(), g.index_of(b));
    const std::set<CellIndex> visited(cells.begin(), cells.end());
    for (int s = 0; s <= 4000; ++s) {
      const double t = s / 4000.0;
      EXPECT_TRUE(visited.count(g.index_of(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y))))
          << trial << " " << t;
    }
    for (std::size_t k = 1; k < cells.size(); ++k) {
      EXPECT_LE(std::abs(cells[k].i - cells[k - 1].i), 1);
      EXPECT_LE(std::abs(cells[k].j - cells[k - 1].j), 1);
    }
    // No cell far from the segment: at most one more than a 4-connected walk needs.
    const CellIndex s0 = g.index_of(a), s1 = g.index_of(b);
    EXPECT_LE(cells.size(),
              static_cast<std::size_t>(std::abs(s1.i - s0.i) + std::abs(s1.j - s0.j) + 2));
  }
}

TEST(SegmentCells, ThroughCornersVisitsBothSideCells) {
  const map::MapGeometry g(0.1);
  const std::vector<CellIndex> cells = cells_on(g, g.centre_of({0, 0}), g.centre_of({3, 3}));
  const std::vector<CellIndex> expected = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {2, 1},
                                           {1, 2}, {2, 2}, {3, 2}, {2, 3}, {3, 3}};
  EXPECT_EQ(cells, expected);
  int calls = 0;
  EXPECT_FALSE(for_each_cell_on_segment(g, g.centre_of({0, 0}), g.centre_of({5, 0}),
                                        [&](CellIndex) { return ++calls < 3; }));
  EXPECT_EQ(calls, 3);
}

TEST(NearestPlanningNode, MatchesBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const CellBox box{{-10, -7}, {15, 20}};
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::uint8_t> node(static_cast<std::size_t>(box.cells()));
    for (auto& n : node) n = u(rng) < 0.05 ? 1 : 0;
    const terrain::TerrainLayers L = make_layers(box, node);
    const CellIndex q{static_cast<int>(u(rng) * 30) - 12, static_cast<int>(u(rng) * 30) - 8};
    const int radius = static_cast<int>(u(rng) * 8);
    std::optional<CellIndex> want;
    std::int64_t best = -1;
    for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
      for (std::int32_t j = box.min.j; j < box.max.j; ++j) {
        if (!node[L.offset({i, j})]) continue;
        const std::int64_t d2 =
            std::int64_t{i - q.i} * (i - q.i) + std::int64_t{j - q.j} * (j - q.j);
        if (d2 > std::int64_t{radius} * radius) continue;
        if (best < 0 || d2 < best) {
          best = d2;
          want = CellIndex{i, j};
        }
      }
    }
    EXPECT_EQ(nearest_planning_node(L, q, radius), want) << trial;
  }
}

double distance_to_segment(Point2 p, Point2 a, Point2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double t =
      std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
  return std::hypot(p.x - a.x - t * dx, p.y - a.y - t * dy);
}

TEST(SimplifyPath, KeepsEndsStaysCloseAndOnNodes) {
  const map::MapGeometry g(0.1);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const CellBox box{{0, 0}, {60, 60}};
  int simplified = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<std::uint8_t> node(static_cast<std::size_t>(box.cells()), 1);
    // Rectangular obstacles.
    for (int r = 0; r < 8; ++r) {
      const int i0 = static_cast<int>(u(rng) * 55), j0 = static_cast<int>(u(rng) * 55);
      const int h = 1 + static_cast<int>(u(rng) * 12), w = 1 + static_cast<int>(u(rng) * 12);
      for (int i = i0; i < std::min(60, i0 + h); ++i) {
        for (int j = j0; j < std::min(60, j0 + w); ++j) node[i * 60 + j] = 0;
      }
    }
    terrain::TerrainConfig tc;
    tc.resolution = 0.1;
    const terrain::TerrainLayers L = make_layers(box, node);
    terrain::PathPlanner planner(tc);
    const CellIndex s{static_cast<int>(u(rng) * 60), static_cast<int>(u(rng) * 60)};
    const CellIndex t{static_cast<int>(u(rng) * 60), static_cast<int>(u(rng) * 60)};
    const terrain::PathResult p = planner.plan(L, s, t, 0);
    if (!p.found || p.path.size() < 3) continue;
    const double tol = trial % 2 ? 0.04 : 0.12;
    const std::vector<Point2> w = simplify_path(L, g, p.path, tol);
    ASSERT_GE(w.size(), 2u);
    simplified += w.size() < p.path.size() ? 1 : 0;
    // Kept points are path cells, in order, ends included.
    std::size_t k = 0;
    std::vector<std::size_t> kept;
    for (const Point2& q : w) {
      while (k < p.path.size() && !(g.index_of(q) == p.path[k])) ++k;
      ASSERT_LT(k, p.path.size());
      kept.push_back(k);
    }
    EXPECT_EQ(kept.front(), 0u);
    EXPECT_EQ(kept.back(), p.path.size() - 1);
    for (std::size_t m = 1; m < kept.size(); ++m) {
      const Point2 a = g.centre_of(p.path[kept[m - 1]]), b = g.centre_of(p.path[kept[m]]);
      for (std::size_t q = kept[m - 1] + 1; q < kept[m]; ++q) {
        EXPECT_LE(distance_to_segment(g.centre_of(p.path[q]), a, b), tol + 1e-12);
      }
      // Dense samples of the straight line stay on nodes.
      for (int s2 = 0; s2 <= 200; ++s2) {
        const double f = s2 / 200.0;
        const CellIndex c = g.index_of(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y));
        EXPECT_TRUE(L.contains(c) && node[L.offset(c)]) << trial;
      }
    }
  }
  EXPECT_GT(simplified, 10);
}

TEST(SimplifyPath, StaircaseOnOpenFloorBecomesOneSegmentAndZeroToleranceKeepsAll) {
  const map::MapGeometry g(0.1);
  const CellBox box{{0, 0}, {40, 40}};
  const terrain::TerrainLayers L =
      make_layers(box, std::vector<std::uint8_t>(static_cast<std::size_t>(box.cells()), 1));
  std::vector<CellIndex> path;
  CellIndex c{2, 2};
  for (int k = 0; k < 30; ++k) {
    path.push_back(c);
    c = k % 3 == 0 ? CellIndex{c.i + 1, c.j + 1} : CellIndex{c.i + 1, c.j};
  }
  EXPECT_EQ(simplify_path(L, g, path, 0.08).size(), 2u);
  EXPECT_EQ(simplify_path(L, g, path, 0.0).size(), path.size());
}

TEST(Segments, PassableAllowsUnknownOnNodesDoesNot) {
  const map::MapGeometry g(0.1);
  const CellBox box{{0, 0}, {20, 20}};
  std::vector<std::uint8_t> node(static_cast<std::size_t>(box.cells()), 1);
  terrain::TerrainLayers L = make_layers(box, node);
  L.grown[L.offset({5, 5})] = terrain::kUnknown;
  const Point2 a = g.centre_of({5, 0}), b = g.centre_of({5, 15});
  EXPECT_TRUE(segment_passable(L, g, a, b));
  EXPECT_FALSE(segment_on_nodes(L, g, a, b));
  L.grown[L.offset({5, 7})] = terrain::kUntraversable;
  EXPECT_FALSE(segment_passable(L, g, a, b));
  // Outside the box: passable (the ground the robot just drove), not on nodes.
  EXPECT_TRUE(segment_passable(L, g, g.centre_of({1, 1}), g.centre_of({1, -5})));
  EXPECT_FALSE(segment_on_nodes(L, g, g.centre_of({1, 1}), g.centre_of({1, -5})));
}

}  // namespace
}  // namespace burrow::explore

namespace burrow::explore {
namespace {

// The joining point against brute force: the polyline sampled every millimetre over its first
// max_arc metres, the sample nearest to the robot.
TEST(JoinPath, JoinsAtTheNearestPointOfThePathsStartAgainstSampling) {
  const map::MapGeometry g(0.1);
  const CellBox box{{-100, -100}, {100, 100}};
  terrain::TerrainLayers L = make_layers(box, std::vector<std::uint8_t>(40000, 1));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  int joined = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Point2> w;
    for (int k = 0; k < 5; ++k) w.push_back({u(rng), u(rng)});
    const Point2 robot{u(rng), u(rng)};
    const double max_arc = 4.0;
    // Reference.
    double best = std::hypot(w[0].x - robot.x, w[0].y - robot.y);
    Point2 best_p = w[0];
    double arc = 0.0;
    for (std::size_t k = 0; k + 1 < w.size(); ++k) {
      const double len = std::hypot(w[k + 1].x - w[k].x, w[k + 1].y - w[k].y);
      for (double s = 0.0; s <= len && arc + s <= max_arc; s += 0.001) {
        const Point2 p{w[k].x + s / len * (w[k + 1].x - w[k].x),
                       w[k].y + s / len * (w[k + 1].y - w[k].y)};
        const double d = std::hypot(p.x - robot.x, p.y - robot.y);
        if (d < best) {
          best = d;
          best_p = p;
        }
      }
      arc += len;
    }
    const std::vector<Point2> out = join_path(L, g, w, robot, max_arc);
    ASSERT_FALSE(out.empty());
    EXPECT_NEAR(std::hypot(out[0].x - robot.x, out[0].y - robot.y), best, 2e-3) << trial;
    EXPECT_NEAR(out[0].x, best_p.x, 0.05) << trial;
    EXPECT_NEAR(out[0].y, best_p.y, 0.05) << trial;
    // The rest of the path is kept as it was: its last waypoints are the input's.
    ASSERT_LE(out.size(), w.size());
    for (std::size_t k = 1; k < out.size(); ++k) {
      EXPECT_EQ(out[k].x, w[w.size() - out.size() + k].x);
    }
    if (out.size() < w.size() || out[0].x != w[0].x) ++joined;
  }
  EXPECT_GT(joined, 100);
}

TEST(JoinPath, PlanningStartBehindTheRobotIsSkippedUnlessTheWayIsBlocked) {
  const map::MapGeometry g(0.1);
  const CellBox box{{-50, -50}, {50, 50}};
  std::vector<std::uint8_t> nodes(10000, 1);
  terrain::TerrainLayers L = make_layers(box, nodes);
  // Planned from 1 m behind the robot (at the origin, heading +x) on to 5 m ahead.
  const std::vector<Point2> w{{-1.0, 0.05}, {5.0, 0.05}};
  const std::vector<Point2> out = join_path(L, g, w, {0.0, 0.0}, 3.0);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].x, 0.0, 1e-12);
  EXPECT_NEAR(out[0].y, 0.05, 1e-12);
  EXPECT_EQ(out[1].x, 5.0);
  // Known untraversable ground between the robot and that point: the path stays as planned.
  L.grown[L.offset(g.index_of(0.0, 0.02))] = terrain::kUntraversable;
  L.grown[L.offset(g.index_of(0.0, 0.0))] = terrain::kUntraversable;
  const std::vector<Point2> kept = join_path(L, g, w, {0.0, -0.3}, 3.0);
  EXPECT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].x, -1.0);
}

}  // namespace
}  // namespace burrow::explore

namespace burrow::explore {
namespace {

double largest_bend(const std::vector<map::Point2>& p) {
  double worst = 0.0;
  for (std::size_t k = 1; k + 1 < p.size(); ++k) {
    const double in = std::atan2(p[k].y - p[k - 1].y, p[k].x - p[k - 1].x);
    const double out = std::atan2(p[k + 1].y - p[k].y, p[k + 1].x - p[k].x);
    worst = std::max(worst, std::fabs(std::remainder(out - in, 2.0 * 3.14159265358979323846)));
  }
  return worst;
}

TEST(RoundCorners, OpenFloorCornerBecomesSmallBendsOnNodes) {
  const map::MapGeometry g(0.1);
  const map::CellBox box{{-10, -10}, {40, 40}};
  const terrain::TerrainLayers L =
      make_layers(box, std::vector<std::uint8_t>(static_cast<std::size_t>(50 * 50), 1));
  const std::vector<map::Point2> corner{{0.05, 0.05}, {2.05, 0.05}, {2.05, 2.05}};
  const std::vector<map::Point2> round = round_corners(L, g, corner, 0.5, 2, 0.1);
  ASSERT_EQ(round.size(), 6u);  // 1 corner -> 2 points -> 4 points, plus the ends
  EXPECT_EQ(round.front(), corner.front());
  EXPECT_EQ(round.back(), corner.back());
  // 90 degrees in four bends of 22.5 degrees.
  EXPECT_NEAR(largest_bend(round), 3.14159265358979323846 / 8.0, 1e-9);
  for (std::size_t k = 0; k + 1 < round.size(); ++k) {
    EXPECT_TRUE(segment_on_nodes(L, g, round[k], round[k + 1])) << k;
  }
  // The first cut is a quarter of the shorter segment, at most max_cut_m.
  EXPECT_NEAR(distance(round_corners(L, g, corner, 0.3, 1, 0.1)[1], corner[1]), 0.3, 1e-12);
  // Zero rounds, or a straight path, change nothing.
  EXPECT_EQ(round_corners(L, g, corner, 0.5, 0, 0.1), corner);
  const std::vector<map::Point2> straight{{0.05, 0.05}, {1.05, 0.05}, {2.05, 0.05}};
  EXPECT_EQ(round_corners(L, g, straight, 0.5, 2, 0.1), straight);
}

TEST(RoundCorners, ACornerWhoseCutLeavesTheNodesStays) {
  const map::MapGeometry g(0.1);
  const map::CellBox box{{-10, -10}, {40, 40}};
  // Rock inside the corner: everything north-west of the corner's diagonal is a wall, except
  // the path's own two legs.
  std::vector<std::uint8_t> node(static_cast<std::size_t>(50 * 50), 1);
  for (std::int32_t i = 0; i < 20; ++i) {
    for (std::int32_t j = 1; j < 20; ++j) {
      node[static_cast<std::size_t>((i + 10) * 50 + (j + 10))] = 0;
    }
  }
  const terrain::TerrainLayers L = make_layers(box, node);
  const std::vector<map::Point2> corner{{0.05, 0.05}, {2.05, 0.05}, {2.05, 2.05}};
  EXPECT_EQ(round_corners(L, g, corner, 0.5, 2, 0.1), corner);
}

}  // namespace
}  // namespace burrow::explore
