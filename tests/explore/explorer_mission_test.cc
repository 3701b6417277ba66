// Whole missions in a hand-made T-shaped tunnel: the goals the explorer chooses are frontier
// representatives and the cheapest ones, a dead end sends it back along the route graph to a
// frontier far outside the window, the mission ends with no reachable goal exactly when no
// frontier is left, and every storage gives the same decisions.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <queue>
#include <vector>

#include "burrow/map/cached_quadtree.h"
#include "burrow/map/checksum.h"
#include "burrow/map/dense_grid.h"
#include "burrow/map/quadtree.h"
#include "burrow/map/tiled_tree.h"
#include "mission.h"

namespace burrow::explore::testing {
namespace {

// Cheapest path costs from `start` over the layers, by a plain Dijkstra written from the
// planner's contract: nodes are cells whose grown code is traversable, 8 moves without corner
// cutting, a step into n costs its length plus cost[n].
std::vector<double> reference_costs(const terrain::TerrainLayers& L, CellIndex start,
                                    double resolution) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(L.cells(), inf);
  auto node = [&](CellIndex c) {
    return L.contains(c) && L.grown[L.offset(c)] == terrain::kTraversable;
  };
  if (!node(start)) return dist;
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  dist[L.offset(start)] = 0.0;
  open.push({0.0, L.offset(start)});
  while (!open.empty()) {
    const auto [d, k] = open.top();
    open.pop();
    if (d > dist[k]) continue;
    const CellIndex c = L.cell_at(k);
    for (int a = -1; a <= 1; ++a) {
      for (int b = -1; b <= 1; ++b) {
        const CellIndex n{c.i + a, c.j + b};
        if ((a == 0 && b == 0) || !node(n)) continue;
        if (a != 0 && b != 0 && !(node({c.i + a, c.j}) && node({c.i, c.j + b}))) continue;
        const double step = (a != 0 && b != 0 ? std::sqrt(2.0) : 1.0) * resolution;
        const double nd = d + step + static_cast<double>(L.cost[L.offset(n)]);
        if (nd < dist[L.offset(n)]) {
          dist[L.offset(n)] = nd;
          open.push({nd, L.offset(n)});
        }
      }
    }
  }
  return dist;
}

// Checks every decision against the explorer's state at that moment.
struct DecisionChecker {
  const ExplorerConfig& config;
  int local_goals = 0;
  int travels_beyond_window = 0;
  int decisions_with_reachable_frontier = 0;
  int goal_decisions = 0;

  void operator()(const Explorer& ex, const Decision& d) {
    const map::MapGeometry& g = ex.map().geometry();
    if (d.kind == DecisionKind::kLocalGoal || d.kind == DecisionKind::kTravel) {
      ++goal_decisions;
      // Not before: a frontier the robot can reach still exists somewhere in the map.
      const MapFrontiers mf =
          brute_force_frontiers(to_grid(ex.map()), config.terrain.g_max,
                                config.terrain.robot_radius, d.start, config.start_search_radius_m);
      if (mf.reachable > 0) ++decisions_with_reachable_frontier;
    }
    if (d.kind == DecisionKind::kTravel && d.kept_path) {
      // A travel going on: its path was planned when its target was chosen (checked then).
      EXPECT_NE(d.frontier_id, -1);
      return;
    }
    if (d.kind == DecisionKind::kTravel) {
      if (!ex.layers().box.contains(d.goal_cell)) ++travels_beyond_window;
      const RememberedFrontier* f = ex.memory().find(d.frontier_id);
      ASSERT_NE(f, nullptr);
      EXPECT_EQ(f->cell, d.goal_cell);
      // A frontier in the window is travelled to only when no path through the window reaches it.
      if (f->live) {
        const terrain::TerrainLayers& L = ex.layers();
        ASSERT_TRUE(L.contains(d.goal_cell));
        EXPECT_FALSE(
            std::isfinite(reference_costs(L, d.start, g.resolution())[L.offset(d.goal_cell)]));
      }
    }
    if (d.kind != DecisionKind::kLocalGoal) return;
    ++local_goals;
    const terrain::TerrainLayers& L = ex.layers();
    // The goal is a frontier representative, in the reliable interior of the window.
    ASSERT_GE(d.cluster, 0);
    ASSERT_LT(static_cast<std::size_t>(d.cluster), ex.clusters().size());
    EXPECT_EQ(ex.clusters()[d.cluster].representative, d.goal_cell);
    ASSERT_TRUE(L.contains(d.goal_cell));
    EXPECT_EQ(L.frontier[L.offset(d.goal_cell)], 1);
    EXPECT_TRUE(ex.core().interior().contains(d.goal_cell));
    // The cheapest: no other eligible representative has a cheaper path.
    const std::vector<double> ref = reference_costs(L, d.start, g.resolution());
    EXPECT_NEAR(ref[L.offset(d.goal_cell)], d.cost, 1e-9 * std::max(1.0, d.cost));
    for (const terrain::FrontierCluster& c : ex.clusters()) {
      const map::Point2 p = g.centre_of(c.representative);
      if (ex.core().goal_visits().count_near(p) >= config.max_goal_visits) continue;
      EXPECT_GE(ref[L.offset(c.representative)], d.cost * (1.0 - 1e-9)) << "cluster " << c.id;
    }
    // The path starts at the robot (or the cell planning started from) and ends at the goal.
    ASSERT_FALSE(ex.path().empty());
    const map::Point2 end = ex.path().back();
    EXPECT_EQ(g.index_of(end), d.goal_cell);
  }
};

void expect_fully_explored(const map::ElevationMap& map, const GridWorld& world,
                           const ExplorerConfig& c, CellIndex robot) {
  const map::DenseGrid g = to_grid(map);
  const MapFrontiers mf =
      brute_force_frontiers(g, c.terrain.g_max, c.terrain.robot_radius, robot, 1.0);
  EXPECT_EQ(mf.frontiers.size(), 0u);
  std::size_t floor = 0, known = 0;
  for (std::int32_t i = world.box().min.i; i < world.box().max.i; ++i) {
    for (std::int32_t j = world.box().min.j; j < world.box().max.j; ++j) {
      if (!world.is_floor({i, j})) continue;
      ++floor;
      known += g.is_known({i, j}) ? 1 : 0;
    }
  }
  EXPECT_EQ(known, floor);
}

TEST(ExplorerMission, ExploresBothBranchesAndEndsOnlyWhenNoFrontierIsLeft) {
  const ExplorerConfig config = test_config();
  const GridWorld world = t_junction_world();
  Explorer ex(config, map::StorageKind::kGrid);
  DecisionChecker check{config};
  const MissionLog log = run_mission(ex, world, t_junction_start(), MissionOptions{}, check);

  ASSERT_TRUE(log.finished);
  ASSERT_FALSE(log.decisions.empty());
  EXPECT_EQ(log.decisions.back().kind, DecisionKind::kNoReachableGoal);
  for (std::size_t k = 0; k + 1 < log.decisions.size(); ++k) {
    EXPECT_NE(log.decisions[k].kind, DecisionKind::kNoReachableGoal);
  }
  // Not before: at every decision that chose a goal, a reachable frontier still existed ...
  EXPECT_GT(check.goal_decisions, 0);
  EXPECT_EQ(check.decisions_with_reachable_frontier, check.goal_decisions);
  // ... and at the end none is left anywhere, and every floor cell is mapped.
  const control::Pose2 end = log.trajectory.back();
  expect_fully_explored(ex.map(), world, config, ex.map().geometry().index_of(end.x, end.y));
  // A dead end sent the robot back to a remembered frontier beyond the window.
  EXPECT_GE(check.travels_beyond_window, 1);
  EXPECT_GE(check.local_goals, 5);
  EXPECT_GE(log.min_clearance_m, MissionOptions{}.min_clearance_m);
  EXPECT_EQ(ex.local_budget_hits(), 0);  // the 81 x 81 window has fewer cells than the budget
  EXPECT_EQ(ex.decision_count(), static_cast<std::int64_t>(log.decisions.size()));
  EXPECT_GT(ex.route_graph().nodes().size(), 10u);
  // Every step was timed once per cloud, planning once per decision.
  const std::size_t clouds = ex.core().terrain_runs();
  EXPECT_EQ(ex.timings().insert.count(), clouds);
  EXPECT_EQ(ex.timings().clustering.count(), clouds);
  EXPECT_EQ(ex.timings().planning.count(), log.decisions.size());
}

TEST(ExplorerMission, PaperRuleAloneStopsAtTheFirstDeadEnd) {
  // Without the global memory the limited horizon ends the mission while frontiers remain:
  // the reason the memory exists (and proof the test above can fail).
  ExplorerConfig config = test_config();
  config.memory.enabled = false;
  const GridWorld world = t_junction_world();
  Explorer ex(config, map::StorageKind::kGrid);
  const MissionLog log = run_mission(ex, world, t_junction_start(), MissionOptions{});
  ASSERT_TRUE(log.finished);
  for (const Decision& d : log.decisions) EXPECT_NE(d.kind, DecisionKind::kTravel);
  const control::Pose2 end = log.trajectory.back();
  const MapFrontiers mf =
      brute_force_frontiers(to_grid(ex.map()), config.terrain.g_max, config.terrain.robot_radius,
                            ex.map().geometry().index_of(end.x, end.y), 1.0);
  EXPECT_GT(mf.reachable, 0u);
}

TEST(ExplorerMission, RobotDrivenByTheFollowersCommands) {
  const ExplorerConfig config = test_config();
  const GridWorld world = t_junction_world();
  Explorer ex(config, map::StorageKind::kGrid);
  MissionOptions o;
  o.unicycle = true;
  o.max_time_s = 1500.0;
  const MissionLog log = run_mission(ex, world, t_junction_start(), o);
  ASSERT_TRUE(log.finished);
  EXPECT_EQ(log.decisions.back().kind, DecisionKind::kNoReachableGoal);
  const control::Pose2 end = log.trajectory.back();
  expect_fully_explored(ex.map(), world, config, ex.map().geometry().index_of(end.x, end.y));
  EXPECT_GE(log.min_clearance_m, 0.1);
}

TEST(ExplorerMission, TinyBudgetIsCountedAndLiftedInsideTheWindow) {
  ExplorerConfig config = test_config();
  config.terrain.max_expansions = 30;
  const GridWorld world = t_junction_world();
  Explorer ex(config, map::StorageKind::kGrid);
  const MissionLog log = run_mission(ex, world, t_junction_start(), MissionOptions{});
  ASSERT_TRUE(log.finished);
  EXPECT_GT(ex.local_budget_hits(), 0);
  bool extended = false;
  for (const Decision& d : log.decisions) extended = extended || d.extended_budget;
  EXPECT_TRUE(extended);
  const control::Pose2 end = log.trajectory.back();
  expect_fully_explored(ex.map(), world, config, ex.map().geometry().index_of(end.x, end.y));
}

// What must agree between storages: every decision, bit for bit, and the map.
struct Trace {
  std::vector<Decision> decisions;
  std::vector<control::Pose2> trajectory;
  std::uint64_t checksum = 0;
  std::int64_t hits = 0;
};

template <class Storage>
Trace trace_mission(Storage storage) {
  const ExplorerConfig config = test_config();
  Explorer ex(config, map::ElevationMap(std::move(storage)));
  const MissionLog log = run_mission(ex, t_junction_world(), t_junction_start(), MissionOptions{});
  return {log.decisions, log.trajectory, map::content_checksum(ex.map()), ex.local_budget_hits()};
}

void expect_same(const Trace& a, const Trace& b, const char* name) {
  SCOPED_TRACE(name);
  EXPECT_EQ(a.checksum, b.checksum);
  EXPECT_EQ(a.hits, b.hits);
  ASSERT_EQ(a.decisions.size(), b.decisions.size());
  for (std::size_t k = 0; k < a.decisions.size(); ++k) {
    const Decision& x = a.decisions[k];
    const Decision& y = b.decisions[k];
    EXPECT_EQ(x.kind, y.kind) << k;
    EXPECT_EQ(x.time_s, y.time_s) << k;
    EXPECT_EQ(x.start, y.start) << k;
    EXPECT_EQ(x.goal_cell, y.goal_cell) << k;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(x.cost), std::bit_cast<std::uint64_t>(y.cost)) << k;
    EXPECT_EQ(x.cluster, y.cluster) << k;
    EXPECT_EQ(x.frontier_id, y.frontier_id) << k;
  }
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t k = 0; k < a.trajectory.size(); ++k) {
    ASSERT_EQ(a.trajectory[k].x, b.trajectory[k].x) << k;
    ASSERT_EQ(a.trajectory[k].y, b.trajectory[k].y) << k;
  }
}

TEST(ExplorerMission, EveryStorageMakesTheSameDecisions) {
  const ExplorerConfig c = test_config();
  const map::MapGeometry g(c.terrain.resolution);
  const Trace grid = trace_mission(map::DenseGrid(g, c.window));
  ASSERT_GT(grid.decisions.size(), 5u);
  expect_same(grid, trace_mission(map::Quadtree(g, c.window)), "quadtree");
  expect_same(grid, trace_mission(map::CachedQuadtree(g, c.window)), "cached_quadtree");
  expect_same(grid, trace_mission(map::TiledTree(g, c.window)), "tiled");
}

TEST(ExplorerMission, TheStorageIsChosenAtRunTime) {
  const ExplorerConfig c = test_config();
  Explorer ex(c, map::StorageKind::kCachedQuadtree);
  EXPECT_EQ(ex.map().kind(), map::StorageKind::kCachedQuadtree);
  const MissionLog log = run_mission(ex, t_junction_world(), t_junction_start(), MissionOptions{});
  EXPECT_TRUE(log.finished);
  EXPECT_GT(ex.map().known_cells(), 4000u);
  EXPECT_THROW(Explorer(c, static_cast<map::StorageKind>(9)), std::invalid_argument);
}

}  // namespace
}  // namespace burrow::explore::testing

namespace burrow::explore::testing {
namespace {

// The nearest and tour strategies explore the whole T-junction too, and end only once no
// frontier is left (the paper's test above, without its cheapest-goal checks).
ExplorerConfig strategy_config(Strategy strategy) {
  ExplorerConfig config = test_config();
  config.strategy = strategy;
  // Looks from well inside the test sensor's 3 m range (MissionOptions).
  config.tour.min_range_m = 0.5;
  config.tour.max_range_m = 1.5;
  return config;
}

void expect_strategy_explores_everything(Strategy strategy) {
  const ExplorerConfig config = strategy_config(strategy);
  const GridWorld world = t_junction_world();
  Explorer ex(config, map::StorageKind::kGrid);
  const MissionLog log = run_mission(ex, world, t_junction_start(), MissionOptions{});
  ASSERT_TRUE(log.finished) << strategy_name(strategy);
  EXPECT_EQ(log.decisions.back().kind, DecisionKind::kNoReachableGoal);
  const control::Pose2 end = log.trajectory.back();
  expect_fully_explored(ex.map(), world, config, ex.map().geometry().index_of(end.x, end.y));
  bool travelled = false;
  for (const Decision& d : log.decisions) travelled |= d.kind == DecisionKind::kTravel;
  EXPECT_TRUE(travelled) << "a dead end sends the robot back over the route graph";
}

TEST(ExplorerStrategies, NearestExploresBothBranchesAndEnds) {
  expect_strategy_explores_everything(Strategy::kNearest);
}

TEST(ExplorerStrategies, TourExploresBothBranchesAndEnds) {
  expect_strategy_explores_everything(Strategy::kTour);
}

TEST(ExplorerStrategies, RoundedCornersStayClearOfTheWalls) {
  ExplorerConfig config = strategy_config(Strategy::kTour);
  config.corner_cut_m = 0.5;
  const GridWorld world = t_junction_world();
  Explorer ex(config, map::StorageKind::kGrid);
  const MissionLog log = run_mission(ex, world, t_junction_start(), MissionOptions{});
  ASSERT_TRUE(log.finished);
  const control::Pose2 end = log.trajectory.back();
  expect_fully_explored(ex.map(), world, config, ex.map().geometry().index_of(end.x, end.y));
  EXPECT_GE(log.min_clearance_m, MissionOptions{}.min_clearance_m);
}

TEST(ExplorerStrategies, TourIsNoLongerThanThePapersOnTheTJunction) {
  const GridWorld world = t_junction_world();
  double distance[2] = {0.0, 0.0};
  for (const Strategy s : {Strategy::kPaper, Strategy::kTour}) {
    Explorer ex(strategy_config(s), map::StorageKind::kGrid);
    const MissionLog log = run_mission(ex, world, t_junction_start(), MissionOptions{});
    ASSERT_TRUE(log.finished);
    distance[s == Strategy::kTour ? 1 : 0] = log.distance_m;
  }
  EXPECT_LE(distance[1], distance[0] * 1.05)
      << "paper " << distance[0] << " m, tour " << distance[1] << " m";
}

// Times the unicycle stood still (a step shorter than 1 mm) after having moved.
int stops(const MissionLog& log) {
  int n = 0;
  bool moving = false;
  for (std::size_t k = 1; k < log.trajectory.size(); ++k) {
    const control::Pose2& a = log.trajectory[k - 1];
    const control::Pose2& b = log.trajectory[k];
    const bool moved = std::hypot(b.x - a.x, b.y - a.y) >= 1e-3;
    if (moving && !moved) ++n;
    moving = moved;
  }
  return n;
}

TEST(ExplorerStrategies, ALocalGoalIsLeftBeforeTheRobotStopsAtIt) {
  const GridWorld world = t_junction_world();
  MissionOptions o;
  o.unicycle = true;
  int stopped[2] = {0, 0};
  double speed[2] = {0.0, 0.0};
  for (const bool early : {false, true}) {
    ExplorerConfig config = strategy_config(Strategy::kTour);
    config.early_decision_m = early ? 0.5 : 0.0;
    Explorer ex(config, map::StorageKind::kGrid);
    const MissionLog log = run_mission(ex, world, t_junction_start(), o);
    ASSERT_TRUE(log.finished) << early;
    const control::Pose2 end = log.trajectory.back();
    expect_fully_explored(ex.map(), world, config, ex.map().geometry().index_of(end.x, end.y));
    stopped[early] = stops(log);
    speed[early] = log.distance_m / log.end_time_s;
  }
  EXPECT_LT(stopped[1], stopped[0]) << "early decisions keep the robot driving";
  // The order of the two dead ends may differ (the tour is chosen from where the robot stands);
  // each metre takes less time.
  EXPECT_GT(speed[1], 1.1 * speed[0]);
}

TEST(ExplorerStrategies, EveryStorageMakesTheSameTourDecisions) {
  const ExplorerConfig config = strategy_config(Strategy::kTour);
  const GridWorld world = t_junction_world();
  Explorer dense(config, map::StorageKind::kGrid);
  Explorer tiled(config);
  const MissionLog a = run_mission(dense, world, t_junction_start(), MissionOptions{});
  const MissionLog b = run_mission(tiled, world, t_junction_start(), MissionOptions{});
  EXPECT_EQ(a.decisions, b.decisions);
  EXPECT_EQ(map::content_checksum(dense.map()), map::content_checksum(tiled.map()));
}

TEST(ExplorerStrategies, NamesParseBackAndBadConfigsAreRefused) {
  for (const Strategy s : {Strategy::kPaper, Strategy::kNearest, Strategy::kTour}) {
    EXPECT_EQ(parse_strategy(strategy_name(s)), s);
  }
  EXPECT_FALSE(parse_strategy("greedy"));
  ExplorerConfig c = test_config();
  c.strategy = static_cast<Strategy>(7);
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.strategy = Strategy::kTour;
  c.memory.enabled = false;  // the tour needs the remembered frontiers
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = test_config();
  c.tour.max_range_m = c.tour.min_range_m - 0.1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = test_config();
  c.tour.max_stops = 0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = test_config();
  c.early_decision_m = -0.5;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.early_decision_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(c), std::invalid_argument);
}

}  // namespace
}  // namespace burrow::explore::testing
