// The soak's scripted tour on a real world's ground truth: targets reachable and the same for the
// same seed, paths on reachable cells (checked against the truth, not the tour's own index),
// shortest paths equal to an independent Dijkstra, waypoint segments on reachable floor.

#include "burrow/sim/tour.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "burrow/sim/builtin_worlds.h"
#include "burrow/sim/ground_truth.h"

namespace burrow::sim {
namespace {

using map::CellIndex;

// demo_tunnel with the wheeled robot's terrain limits, as a mission builds it.
const GroundTruth& truth() {
  static const GroundTruth gt = [] {
    const World world = make_builtin_world("demo_tunnel", 1);
    GroundTruthConfig c;
    c.resolution = 0.075;
    c.g_max = 0.08;
    c.robot_radius = 0.5;
    c.max_step = 0.1;
    c.min_headroom = 1.5;
    return compute_ground_truth(world, c);
  }();
  return gt;
}

std::uint64_t key(CellIndex c) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.i)) << 32) |
         static_cast<std::uint32_t>(c.j);
}

// Plain Dijkstra over the truth's reachable cells (8-neighbourhood, a diagonal step only beside
// two reachable cells), step lengths r and r sqrt 2: the shortest path length.
double reference_shortest(const GroundTruth& gt, CellIndex from, CellIndex to) {
  const double r = gt.geometry().resolution();
  std::unordered_map<std::uint64_t, double> dist;
  using Entry = std::pair<double, CellIndex>;
  auto later = [](const Entry& a, const Entry& b) { return a.first > b.first; };
  std::priority_queue<Entry, std::vector<Entry>, decltype(later)> open(later);
  dist[key(from)] = 0.0;
  open.push({0.0, from});
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > dist[key(c)]) continue;
    if (c == to) return d;
    for (int di = -1; di <= 1; ++di) {
      for (int dj = -1; dj <= 1; ++dj) {
        if (di == 0 && dj == 0) continue;
        const CellIndex n{c.i + di, c.j + dj};
        if (!gt.is_reachable(n)) continue;
        if (di != 0 && dj != 0 &&
            (!gt.is_reachable({c.i + di, c.j}) || !gt.is_reachable({c.i, c.j + dj}))) {
          continue;
        }
        const double nd = d + ((di != 0 && dj != 0) ? std::sqrt(2.0) * r : r);
        const auto it = dist.find(key(n));
        if (it == dist.end() || nd < it->second) {
          dist[key(n)] = nd;
          open.push({nd, n});
        }
      }
    }
  }
  return std::numeric_limits<double>::infinity();
}

TEST(Tour, TargetsAreReachableAndFollowFromTheSeed) {
  TourConfig config;
  config.seed = 7;
  Tour a(truth(), config), b(truth(), config);
  config.seed = 8;
  Tour other(truth(), config);
  EXPECT_EQ(a.cells(), static_cast<std::size_t>(truth().reachable_cells()));
  const map::Point2 start = truth().geometry().centre_of(truth().start_cell());
  map::Point2 from = start;
  int differ = 0;
  for (int k = 0; k < 20; ++k) {
    const CellIndex ta = a.next_target(from);
    const CellIndex tb = b.next_target(from);
    const CellIndex to = other.next_target(from);
    EXPECT_TRUE(truth().is_reachable(ta)) << k;
    EXPECT_TRUE(truth().is_reachable(to)) << k;
    EXPECT_EQ(ta, tb) << k;
    if (!(ta == to)) ++differ;
    from = truth().geometry().centre_of(ta);
  }
  EXPECT_GT(differ, 10);
}

TEST(Tour, TargetsAreFarAway) {
  // The farthest of several random cells: on average much farther than one random cell.
  TourConfig one;
  one.candidates = 1;
  TourConfig eight;
  eight.candidates = 8;
  Tour a(truth(), one), b(truth(), eight);
  const map::Point2 start = truth().geometry().centre_of(truth().start_cell());
  double sum_one = 0.0, sum_eight = 0.0;
  for (int k = 0; k < 50; ++k) {
    const map::Point2 p = truth().geometry().centre_of(a.next_target(start));
    const map::Point2 q = truth().geometry().centre_of(b.next_target(start));
    sum_one += std::hypot(p.x - start.x, p.y - start.y);
    sum_eight += std::hypot(q.x - start.x, q.y - start.y);
  }
  EXPECT_GT(sum_eight, 1.3 * sum_one);
}

TEST(Tour, PathsRunOnReachableCellsFromStartToGoal) {
  Tour tour(truth(), {});
  const map::MapGeometry& g = truth().geometry();
  CellIndex here = truth().start_cell();
  const double r = g.resolution();
  for (int leg = 0; leg < 6; ++leg) {
    const CellIndex goal = tour.next_target(g.centre_of(here));
    const Tour::Path path = tour.plan(here, goal);
    ASSERT_TRUE(path.found) << leg;
    ASSERT_FALSE(path.cells.empty());
    EXPECT_EQ(path.cells.front(), here);
    EXPECT_EQ(path.cells.back(), goal);
    double length = 0.0;
    for (std::size_t k = 0; k < path.cells.size(); ++k) {
      const CellIndex c = path.cells[k];
      ASSERT_TRUE(truth().is_reachable(c)) << leg << " " << k;
      if (k == 0) continue;
      const CellIndex p = path.cells[k - 1];
      const int di = c.i - p.i, dj = c.j - p.j;
      ASSERT_TRUE(std::abs(di) <= 1 && std::abs(dj) <= 1 && (di != 0 || dj != 0));
      if (di != 0 && dj != 0) {  // no corner cutting
        EXPECT_TRUE(truth().is_reachable({p.i + di, p.j}));
        EXPECT_TRUE(truth().is_reachable({p.i, p.j + dj}));
      }
      length += (di != 0 && dj != 0) ? std::sqrt(2.0) * r : r;
    }
    EXPECT_NEAR(path.length_m, length, 1e-9);
    EXPECT_GE(path.cost, path.length_m - 1e-9);  // the wall penalty only adds
    // The waypoints: straight segments from the start over reachable floor, ending at the goal.
    if (path.cells.size() > 1) {
      ASSERT_FALSE(path.waypoints.empty());
      EXPECT_NEAR(path.waypoints.back().x, g.centre_of(goal).x, 1e-12);
      EXPECT_NEAR(path.waypoints.back().y, g.centre_of(goal).y, 1e-12);
      map::Point2 a = g.centre_of(here);
      for (const map::Point2 b : path.waypoints) {
        const double len = std::hypot(b.x - a.x, b.y - a.y);
        const int n = static_cast<int>(std::ceil(len / (r / 8.0)));
        for (int s = 0; s <= n; ++s) {
          const double f = n == 0 ? 0.0 : static_cast<double>(s) / n;
          EXPECT_TRUE(
              truth().is_reachable(g.index_of(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y))))
              << "leg " << leg;
        }
        a = b;
      }
      EXPECT_LT(path.waypoints.size(), path.cells.size());
    }
    here = goal;
  }
}

TEST(Tour, WithoutWallPenaltyThePathIsTheShortest) {
  TourConfig config;
  config.wall_penalty = 0.0;
  Tour tour(truth(), config);
  const map::MapGeometry& g = truth().geometry();
  CellIndex here = truth().start_cell();
  for (int leg = 0; leg < 3; ++leg) {
    const CellIndex goal = tour.next_target(g.centre_of(here));
    const Tour::Path path = tour.plan(here, goal);
    ASSERT_TRUE(path.found);
    const double reference = reference_shortest(truth(), here, goal);
    EXPECT_NEAR(path.length_m, reference, 1e-9) << leg;
    EXPECT_NEAR(path.cost, reference, 1e-9) << leg;
    here = goal;
  }
}

TEST(Tour, WallPenaltyKeepsPathsOffTheWalls) {
  TourConfig plain;
  plain.wall_penalty = 0.0;
  Tour shortest(truth(), plain), centred(truth(), {});
  const map::MapGeometry& g = truth().geometry();
  const CellIndex here = truth().start_cell();
  const CellIndex goal = shortest.next_target(g.centre_of(here));
  const Tour::Path a = shortest.plan(here, goal);
  const Tour::Path b = centred.plan(here, goal);
  ASSERT_TRUE(a.found && b.found);
  auto mean_clearance = [&](const Tour::Path& p) {
    double sum = 0.0;
    for (const CellIndex c : p.cells) sum += centred.clearance_m(c);
    return sum / static_cast<double>(p.cells.size());
  };
  EXPECT_GT(mean_clearance(b), mean_clearance(a) + 0.1);
  EXPECT_GE(b.length_m, a.length_m - 1e-9);
}

TEST(Tour, ClearanceIsTheDistanceToTheNearestCellNotReachable) {
  Tour tour(truth(), {});
  const double r = truth().geometry().resolution();
  const double cap = tour.config().clearance_m;
  const int reach = static_cast<int>(std::ceil(cap / r)) + 2;
  int checked = 0;
  truth().for_each_reachable([&](CellIndex c) {
    if ((c.i * 31 + c.j * 17) % 97 != 0) return;  // a sample of the cells
    // Brute force: the nearest cell that is not reachable, Euclidean, in cells.
    double nearest = std::numeric_limits<double>::infinity();
    for (int di = -reach; di <= reach; ++di) {
      for (int dj = -reach; dj <= reach; ++dj) {
        if (!truth().is_reachable({c.i + di, c.j + dj})) {
          nearest = std::min(nearest, std::hypot(di, dj));
        }
      }
    }
    const double got = tour.clearance_m(c) / r;
    // Chamfer steps (1, sqrt 2) measure at most 8.3 % more than the straight line, and a cell
    // with a diagonal neighbour off the floor counts one cell, not sqrt 2.
    EXPECT_LE(got, cap / r + 1e-6);
    EXPECT_GE(got, std::min(nearest, cap / r) / std::sqrt(2.0) - 1e-6) << c.i << "," << c.j;
    if (nearest < cap / r) {
      EXPECT_LE(got, 1.0824 * nearest + 1e-6) << c.i << "," << c.j;
    }
    ++checked;
  });
  EXPECT_GT(checked, 100);
  EXPECT_TRUE(std::isnan(tour.clearance_m({1 << 20, 1 << 20})));
}

TEST(Tour, NearestReachableCell) {
  Tour tour(truth(), {});
  const map::MapGeometry& g = truth().geometry();
  const CellIndex start = truth().start_cell();
  EXPECT_EQ(tour.nearest_reachable(g.centre_of(start), 0.5), start);
  // From a point off the floor (within a wall's grown band): the nearest reachable cell, within
  // the radius.
  CellIndex off = start;
  while (truth().is_reachable(off)) ++off.j;
  const map::Point2 p = g.centre_of(off);
  const auto near = tour.nearest_reachable(p, 1.0);
  ASSERT_TRUE(near);
  EXPECT_TRUE(truth().is_reachable(*near));
  const map::Point2 q = g.centre_of(*near);
  EXPECT_LE(std::hypot(q.x - p.x, q.y - p.y), g.resolution() * 1.0001);
  EXPECT_FALSE(tour.nearest_reachable({1e5, 1e5}, 1.0));
}

TEST(Tour, RejectsBadConfigs) {
  TourConfig c;
  c.candidates = 0;
  EXPECT_THROW(Tour(truth(), c), std::invalid_argument);
  c = {};
  c.clearance_m = 0.0;
  EXPECT_THROW(Tour(truth(), c), std::invalid_argument);
  c = {};
  c.wall_penalty = std::nan("");
  EXPECT_THROW(Tour(truth(), c), std::invalid_argument);
}

}  // namespace
}  // namespace burrow::sim
