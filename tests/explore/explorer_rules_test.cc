// When decisions are made (first map, path finished, T_exp), how a frontier that cannot be
// cleared stops being chosen, and how a frontier that cannot be reached ends the mission.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "burrow/explore/exploration_core.h"
#include "burrow/explore/layer_queries.h"
#include "burrow/map/dense_grid.h"
#include "mission.h"

namespace burrow::explore::testing {
namespace {

// A known 3 m square of flat floor around the origin, unknown beyond: frontiers all round.
map::DenseGrid square_floor(const ExplorerConfig& config) {
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  for (int i = -15; i < 15; ++i) {
    for (int j = -15; j < 15; ++j) grid.set({i, j}, {0.0f, 1e-4f});
  }
  return grid;
}

void run_once(ExplorationCore& core, map::DenseGrid& grid, const control::Pose2& robot, double t) {
  grid.update_window(grid.geometry().index_of(robot.x, robot.y));
  core.process(grid.view(grid.window()), robot, t);
}

// Moves an ideal robot through every waypoint of the current path.
control::Pose2 follow_to_end(ExplorationCore& core, control::Pose2 pose) {
  for (int guard = 0; guard < 10000 && !core.follower().finished(); ++guard) {
    const map::Point2 w = core.path()[core.follower().current_waypoint()];
    pose = {w.x, w.y, pose.yaw};
    core.command(pose);
  }
  EXPECT_TRUE(core.follower().finished());
  return pose;
}

TEST(DecisionRules, FirstMapThenPathFinishedOrTExp) {
  const ExplorerConfig config = test_config();
  map::DenseGrid grid = square_floor(config);
  ExplorationCore core(config, grid.geometry());
  control::Pose2 robot{0.05, 0.05, 0.0};
  EXPECT_EQ(core.phase(), ExplorerPhase::kWaiting);
  EXPECT_EQ(core.decide(robot, 0.0).kind, DecisionKind::kWaiting);
  run_once(core, grid, robot, 0.0);
  EXPECT_EQ(core.phase(), ExplorerPhase::kDriving);
  Decision d = core.decide(robot, 0.0);
  EXPECT_EQ(d.kind, DecisionKind::kLocalGoal);
  EXPECT_EQ(d.trigger, DecisionTrigger::kFirst);
  EXPECT_EQ(core.decision_count(), 1);
  EXPECT_FALSE(core.follower().finished());
  // The path is not finished: the goal stays until T_exp has elapsed ...
  run_once(core, grid, robot, 4.0);
  d = core.decide(robot, 7.99);
  EXPECT_EQ(d.kind, DecisionKind::kKeep);
  EXPECT_EQ(d.trigger, DecisionTrigger::kNone);
  // ... then a new one is chosen even though the path is not finished.
  d = core.decide(robot, 8.0);
  EXPECT_EQ(d.kind, DecisionKind::kLocalGoal);
  EXPECT_EQ(d.trigger, DecisionTrigger::kPeriod);
  EXPECT_EQ(core.decision_count(), 2);
  // Path finished: a new goal once the map has been processed again (not before, which would
  // choose again from the same map on every tick).
  robot = follow_to_end(core, robot);
  EXPECT_EQ(core.decide(robot, 9.0).kind, DecisionKind::kKeep);
  run_once(core, grid, robot, 9.2);
  d = core.decide(robot, 9.2);
  EXPECT_EQ(d.kind, DecisionKind::kLocalGoal);
  EXPECT_EQ(d.trigger, DecisionTrigger::kPathDone);
  EXPECT_EQ(core.decision_count(), 3);
  EXPECT_EQ(core.goals().size(), 3u);
  EXPECT_EQ(core.goals().back().trigger, DecisionTrigger::kPathDone);
  EXPECT_EQ(core.timings().planning.count(), 3u);
}

TEST(DecisionRules, BlockedRobotMarksTheSpotAheadAndReplansAroundIt) {
  const ExplorerConfig config = test_config();
  map::DenseGrid grid = square_floor(config);
  ExplorationCore core(config, grid.geometry());
  const control::Pose2 robot{0.05, 0.05, 0.0};
  run_once(core, grid, robot, 0.0);
  ASSERT_EQ(core.decide(robot, 0.0).kind, DecisionKind::kLocalGoal);
  const map::Point2 first_goal = core.goals().back().goal;
  ASSERT_FALSE(core.follower().finished());

  core.report_blocked(robot, true);
  // The path is dropped at once; the mark's near edge is one cell ahead of the centre.
  EXPECT_TRUE(core.follower().finished());
  ASSERT_EQ(core.blocked_marks().size(), 1u);
  const map::Point2 mark = core.blocked_marks()[0];
  EXPECT_NEAR(mark.x, 0.05 + config.blocked_mark_radius_m + config.terrain.resolution, 1e-12);
  EXPECT_NEAR(mark.y, 0.05, 1e-12);

  // Next run: the known cells within the mark's radius are untraversable for the robot's centre
  // (the grown layer; equation (3)'s layer is what the map says), the robot's own cell is not,
  // and the next decide() replans though neither T_exp nor the map asked for it; the dropped
  // path counts as a visit to its goal (count_blocked_as_visit).
  run_once(core, grid, robot, 0.5);
  const terrain::TerrainLayers& L = core.layers();
  const map::MapGeometry& g = grid.geometry();
  int marked = 0;
  for (std::size_t k = 0; k < L.cells(); ++k) {
    const map::Point2 c = g.centre_of(L.cell_at(k));
    if (L.traversable[k] == terrain::kUnknown) continue;
    EXPECT_EQ(L.traversable[k], terrain::kTraversable);  // flat floor
    const bool inside = std::hypot(c.x - mark.x, c.y - mark.y) <= config.blocked_mark_radius_m;
    if (inside) {
      EXPECT_EQ(L.grown[k], terrain::kUntraversable);
      ++marked;
    }
  }
  EXPECT_GT(marked, 10);
  EXPECT_EQ(L.grown[L.offset(g.index_of(robot.x, robot.y))], terrain::kTraversable);
  // Blocked driving forward, it first backs straight up blocked_backup_m; decide() waits.
  const std::int64_t before = core.decision_count();
  ASSERT_TRUE(core.backing_up());
  EXPECT_EQ(core.phase(), ExplorerPhase::kBackingUp);
  EXPECT_EQ(core.decide(robot, 0.5).kind, DecisionKind::kKeep);
  EXPECT_EQ(core.decision_count(), before);
  const control::Twist back = core.command(robot);
  EXPECT_EQ(back.linear, -config.blocked_backup_speed_mps);
  EXPECT_EQ(back.angular, 0.0);
  const control::Pose2 almost{robot.x - 0.99 * config.blocked_backup_m, robot.y, robot.yaw};
  EXPECT_LT(core.command(almost).linear, 0.0);
  const control::Pose2 backed{robot.x - config.blocked_backup_m, robot.y, robot.yaw};
  EXPECT_EQ(core.command(backed).linear, 0.0);  // no path yet: it stands
  EXPECT_FALSE(core.backing_up());
  EXPECT_EQ(core.phase(), ExplorerPhase::kDriving);
  const Decision replanned = core.decide(backed, 0.5);
  ASSERT_EQ(replanned.kind, DecisionKind::kLocalGoal);
  EXPECT_EQ(replanned.trigger, DecisionTrigger::kBlocked);
  EXPECT_EQ(core.decision_count(), before + 1);
  EXPECT_EQ(core.goal_visits().count_near(first_goal), 1);
  for (const map::Point2 w : core.path()) {
    EXPECT_GT(std::hypot(w.x - mark.x, w.y - mark.y), config.blocked_mark_radius_m);
  }
  // Blocked backing up: no backing up, it plans from where it stands.
  core.report_blocked(backed, false);
  EXPECT_FALSE(core.backing_up());
  EXPECT_EQ(core.decide(backed, 0.6).kind, DecisionKind::kLocalGoal);
}

// A two-way robot (FollowerConfig::two_way) blocked while driving in reverse along a path backs
// away forward, the way it came; blocked while backing away, it stops backing away. The mark
// lies behind it, where it was driving.
TEST(DecisionRules, TwoWayRobotBlockedInReverseBacksAwayForward) {
  ExplorerConfig config = test_config();
  config.follower.two_way = true;
  map::DenseGrid grid = square_floor(config);
  ExplorationCore core(config, grid.geometry());
  const control::Pose2 robot{0.05, 0.05, 0.0};
  run_once(core, grid, robot, 0.0);
  ASSERT_EQ(core.decide(robot, 0.0).kind, DecisionKind::kLocalGoal);
  core.report_blocked(robot, false);
  ASSERT_EQ(core.blocked_marks().size(), 1u);
  EXPECT_LT(core.blocked_marks()[0].x, robot.x);
  ASSERT_TRUE(core.backing_up());
  EXPECT_EQ(core.command(robot).linear, config.blocked_backup_speed_mps);
  const control::Pose2 ahead{robot.x + 0.5 * config.blocked_backup_m, robot.y, robot.yaw};
  EXPECT_GT(core.command(ahead).linear, 0.0);
  core.report_blocked(ahead, true);  // blocked backing away forward
  EXPECT_FALSE(core.backing_up());
  EXPECT_EQ(core.command(ahead).linear, 0.0);  // path dropped: it stands and plans afresh
  // Without two-way driving, a robot blocked in reverse does not back away.
  config.follower.two_way = false;
  ExplorationCore one_way(config, grid.geometry());
  run_once(one_way, grid, robot, 0.0);
  ASSERT_EQ(one_way.decide(robot, 0.0).kind, DecisionKind::kLocalGoal);
  one_way.report_blocked(robot, false);
  EXPECT_FALSE(one_way.backing_up());
}

// A robot blocked again and again on the way to goals (where drift has shifted the map, every
// plan leads into the same obstacle) gives each goal up after max_goal_visits blocked tries and
// the mission ends, instead of being blocked for ever. With the rule off it never ends.
TEST(DecisionRules, GoalsTheRobotIsBlockedOnTheWayToAreGivenUp) {
  for (const bool rule : {true, false}) {
    ExplorerConfig config = test_config();
    config.count_blocked_as_visit = rule;
    map::DenseGrid grid = square_floor(config);
    ExplorationCore core(config, grid.geometry());
    const control::Pose2 robot{0.05, 0.05, 0.0};
    double t = 0.0;
    int blocks = 0;
    for (int step = 0; step < 400 && !core.finished(); ++step) {
      run_once(core, grid, robot, t);
      const Decision d = core.decide(robot, t);
      if (d.kind == DecisionKind::kLocalGoal || d.kind == DecisionKind::kApproach) {
        // Blocked backwards, so the marks land behind the robot and no goal is ruled out by
        // them: only the count can end this.
        core.report_blocked(robot, false);
        ++blocks;
      }
      t += 0.2;
    }
    if (!rule) {
      EXPECT_FALSE(core.finished());
      continue;
    }
    ASSERT_TRUE(core.finished());
    EXPECT_EQ(core.goals().back().kind, DecisionKind::kNoReachableGoal);
    int tried = 0;
    for (const Decision& d : core.goals()) {
      if (d.kind != DecisionKind::kLocalGoal && d.kind != DecisionKind::kApproach) continue;
      ++tried;
      EXPECT_TRUE(core.excluded_as_goal(d.goal));
      EXPECT_LE(core.goal_visits().count_near(d.goal), config.max_goal_visits + 1);
    }
    EXPECT_EQ(tried, blocks);
    EXPECT_GT(blocks, config.max_goal_visits);
  }
}

// A corridor along x ending in a wall, a gap of unknown cells, then an island of floor with
// frontiers all round: the island's frontiers cannot be reached, but the corridor's end is
// closer to them.
map::DenseGrid corridor_wall_gap_island(const ExplorerConfig& config) {
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  for (int i = -20; i < 15; ++i) {
    for (int j = -8; j < 8; ++j) {
      const bool wall = i >= 12 || i == -20 || j == -8 || j == 7;
      grid.set({i, j}, {wall ? 0.5f : 0.0f, 1e-4f});
    }
  }
  for (int i = 18; i < 26; ++i) {
    for (int j = -5; j < 5; ++j) grid.set({i, j}, {0.0f, 1e-4f});
  }
  return grid;
}

// The approach's score as the explorer documents it, from every candidate priced by its own A*:
// cells on a two-cell lattice (from the radius's edge) within the radius of a representative,
// or within the wide radius for a representative no cell within the radius serves; reachable,
// and bringing the robot at least the minimum gain closer; the lowest path cost plus straight
// line to the representative.
double reference_approach_score(const ExplorationCore& core, const map::MapGeometry& g,
                                const ExplorerConfig& config, const control::Pose2& robot) {
  const terrain::TerrainLayers& L = core.layers();
  terrain::PathPlanner planner(config.terrain);
  const map::CellIndex start = core.goals().back().start;
  const std::int32_t radius = g.cells_for(config.approach_radius_m);
  const std::int32_t wide = std::max(radius, g.cells_for(config.approach_wide_radius_m));
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : core.clusters()) {
    const map::Point2 rep = g.centre_of(c.representative);
    double near_best = std::numeric_limits<double>::infinity();
    double wide_best = std::numeric_limits<double>::infinity();
    for (std::int32_t di = -wide; di <= wide; ++di) {
      for (std::int32_t dj = -wide; dj <= wide; ++dj) {
        if ((di + radius) % 2 != 0 || (dj + radius) % 2 != 0) continue;
        if (di * di + dj * dj > wide * wide) continue;
        const map::CellIndex n{c.representative.i + di, c.representative.j + dj};
        if (!core.interior().contains(n) || !L.contains(n) ||
            L.grown[L.offset(n)] != terrain::kTraversable) {
          continue;
        }
        const map::Point2 p = g.centre_of(n);
        const double remaining = std::hypot(p.x - rep.x, p.y - rep.y);
        if (remaining > std::hypot(robot.x - rep.x, robot.y - rep.y) - config.approach_min_gain_m) {
          continue;
        }
        const terrain::PathResult r = planner.plan(L, start, n, 0);
        if (!r.found) continue;
        double& slot = di * di + dj * dj <= radius * radius ? near_best : wide_best;
        slot = std::min(slot, r.cost + remaining);
      }
    }
    best = std::min(best, std::isfinite(near_best) ? near_best : wide_best);
  }
  return best;
}

TEST(DecisionRules, UnreachableFrontiersAreApproachedThenGivenUp) {
  const ExplorerConfig config = test_config();
  map::DenseGrid grid = corridor_wall_gap_island(config);
  ExplorationCore core(config, grid.geometry());
  const map::MapGeometry& g = grid.geometry();
  control::Pose2 robot{-1.45, 0.05, 0.0};
  run_once(core, grid, robot, 0.0);
  const Decision d = core.decide(robot, 0.0);
  ASSERT_EQ(d.kind, DecisionKind::kApproach);
  // The island's representatives: none reachable, all in the unreachable list.
  const terrain::TerrainLayers& L = core.layers();
  terrain::PathPlanner planner(config.terrain);
  const map::CellIndex start = core.goals().back().start;
  for (const auto& c : core.clusters()) {
    EXPECT_FALSE(planner.plan(L, start, c.representative, 0).found);
  }
  EXPECT_NEAR(d.cost, reference_approach_score(core, g, config, robot), 1e-6);
  const map::Point2 target = g.centre_of(d.goal_cell);
  EXPECT_LE(std::hypot(target.x - d.goal.x, target.y - d.goal.y), config.approach_radius_m);
  EXPECT_LT(target.x, 1.2);  // on the corridor's side of the wall
  // There, no cell brings the robot a metre closer: no further approach, and the mission ends
  // instead of looping.
  robot = follow_to_end(core, robot);
  int approaches = 1;
  for (int step = 0; step < 200 && !core.finished(); ++step) {
    run_once(core, grid, robot, 1.0 + step);
    const Decision next = core.decide(robot, 1.0 + step);
    if (next.kind == DecisionKind::kApproach) ++approaches;
    if (!core.finished()) robot = follow_to_end(core, robot);
  }
  EXPECT_TRUE(core.finished());
  EXPECT_LE(approaches, 2);
}

// corridor_wall_gap_island with the island 4 m beyond the wall: no cell of the corridor lies
// within the default 2.5 m of the island's frontiers, its end within 6 m.
map::DenseGrid corridor_wall_far_island(const ExplorerConfig& config) {
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  // Walls one cell thick and no corner cells: a thicker wall or a corner has a top whose
  // known neighbours are all as high, which is traversable, and a frontier.
  for (int i = -20; i <= 12; ++i) {
    for (int j = -8; j < 8; ++j) {
      const int sides = (i == 12 || i == -20) + (j == -8 || j == 7);
      if (sides == 2) continue;
      grid.set({i, j}, {sides == 1 ? 0.5f : 0.0f, 1e-4f});
    }
  }
  for (int i = 52; i < 60; ++i) {
    for (int j = -5; j < 5; ++j) grid.set({i, j}, {0.0f, 1e-4f});
  }
  return grid;
}

// test_config with the window the far-island rooms need and the given approach radii.
ExplorerConfig approach_config(double radius, double wide) {
  ExplorerConfig config = test_config();
  config.window.half_extent_m = 8.0;
  config.approach_radius_m = radius;
  config.approach_wide_radius_m = wide;
  return config;
}

TEST(DecisionRules, TheApproachRadiusBoundsHowFarFromAFrontierAnApproachMayEnd) {
  // {radius, wide radius}: no corridor cell lies within 2.5 m of the island, so the wide radius
  // serves its representatives.
  const std::pair<double, double> settings[] = {{2.5, 0.0}, {6.0, 0.0}, {2.5, 6.0}, {2.5, 2.0}};
  for (const auto& [radius, wide] : settings) {
    const ExplorerConfig config = approach_config(radius, wide);
    map::DenseGrid grid = corridor_wall_far_island(config);
    ExplorationCore core(config, grid.geometry());
    const control::Pose2 robot{-1.45, 0.05, 0.0};
    run_once(core, grid, robot, 0.0);
    const Decision d = core.decide(robot, 0.0);
    const double reach_limit = std::max(radius, wide);
    if (reach_limit < 3.0) {
      EXPECT_NE(d.kind, DecisionKind::kApproach) << "radius " << radius << " wide " << wide;
      continue;
    }
    ASSERT_EQ(d.kind, DecisionKind::kApproach) << "radius " << radius << " wide " << wide;
    const map::Point2 target = grid.geometry().centre_of(d.goal_cell);
    const double reach = std::hypot(target.x - d.goal.x, target.y - d.goal.y);
    EXPECT_LE(reach, reach_limit);
    EXPECT_GT(reach, 2.5);     // beyond what the default allows
    EXPECT_LT(target.x, 1.2);  // on the corridor's side of the wall
    EXPECT_GT(d.goal.x, 5.0);  // the island's frontier
    EXPECT_LE(reach,
              std::hypot(robot.x - d.goal.x, robot.y - d.goal.y) - config.approach_min_gain_m);
  }
}

// corridor_wall_gap_island in a wider room, with an inner wall across it between the robot and
// the wall, open at one side: the cells within 2.5 m of the frontiers (the wall's far edge and
// the island) lie behind the inner wall, a detour away; cells on the robot's side, on the
// straight line to a frontier, score lower.
map::DenseGrid room_inner_wall_gap_island(const ExplorerConfig& config) {
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  for (int i = -40; i < 15; ++i) {
    for (int j = -15; j < 15; ++j) {
      const bool wall = i >= 12 || i == -40 || j == -15 || j == 14 || (i == -12 && j <= 5);
      grid.set({i, j}, {wall ? 0.5f : 0.0f, 1e-4f});
    }
  }
  for (int i = 18; i < 26; ++i) {
    for (int j = -5; j < 5; ++j) grid.set({i, j}, {0.0f, 1e-4f});
  }
  return grid;
}

// The wide radius serves only the representatives the radius does not: every representative
// has cells within 2.5 m (behind the inner wall), so the approach with a wide radius of 10 m is
// the one with 2.5 m, and the brute-force reference's; a single radius of 10 m takes a cheaper
// cell on the robot's side of the inner wall instead.
TEST(DecisionRules, TheWideApproachRadiusServesOnlyRepresentativesTheRadiusDoesNot) {
  struct Run {
    Decision d;
    double reference;
  };
  const control::Pose2 robot{-2.45, -0.95, 0.0};
  const auto decide = [&robot](double radius, double wide) {
    const ExplorerConfig config = approach_config(radius, wide);
    map::DenseGrid grid = room_inner_wall_gap_island(config);
    ExplorationCore core(config, grid.geometry());
    run_once(core, grid, robot, 0.0);
    Run run{core.decide(robot, 0.0), 0.0};
    run.reference = reference_approach_score(core, grid.geometry(), config, robot);
    return run;
  };
  const Run near = decide(2.5, 0.0);
  const Run wide = decide(2.5, 10.0);
  const Run single = decide(10.0, 0.0);
  ASSERT_EQ(near.d.kind, DecisionKind::kApproach);
  ASSERT_EQ(wide.d.kind, DecisionKind::kApproach);
  ASSERT_EQ(single.d.kind, DecisionKind::kApproach);
  EXPECT_NEAR(near.d.cost, near.reference, 1e-6);
  EXPECT_NEAR(wide.d.cost, wide.reference, 1e-6);
  EXPECT_NEAR(single.d.cost, single.reference, 1e-6);
  EXPECT_EQ(wide.d.goal_cell, near.d.goal_cell);
  EXPECT_GT(near.d.goal_cell.i, -12);    // behind the inner wall
  EXPECT_LT(single.d.goal_cell.i, -12);  // on the robot's side
  EXPECT_LT(single.d.cost, near.d.cost);
}

TEST(DecisionRules, AnApproachCutShortByTExpAndNotChosenAgainCountsAsAVisit) {
  const ExplorerConfig config = test_config();
  map::DenseGrid grid = corridor_wall_gap_island(config);
  ExplorationCore core(config, grid.geometry());
  control::Pose2 robot{-1.45, 0.05, 0.0};
  run_once(core, grid, robot, 0.0);
  const Decision d = core.decide(robot, 0.0);
  ASSERT_EQ(d.kind, DecisionKind::kApproach);
  EXPECT_EQ(core.goal_visits().count_near(d.goal), 0);
  // T_exp comes with the robot at the approach's end but its path not finished (the follower
  // was not told): from there no approach gains a metre, so it is not chosen again.
  const map::Point2 end = core.path().back();
  robot = {end.x, end.y, 0.0};
  ASSERT_FALSE(core.follower().finished());
  run_once(core, grid, robot, 1.0);
  const Decision next = core.decide(robot, config.exploration_period_s);
  ASSERT_EQ(next.kind, DecisionKind::kApproach);
  ASSERT_NE(next.goal, d.goal);  // another representative, nearer now
  EXPECT_EQ(core.goal_visits().count_near(d.goal), 1);
  EXPECT_EQ(core.goal_visits().count_near(next.goal), 0);
  // The same approach chosen again at T_exp goes on and counts nothing.
  run_once(core, grid, robot, 9.0);
  const Decision same = core.decide(robot, 2.0 * config.exploration_period_s);
  ASSERT_EQ(same.kind, DecisionKind::kApproach);
  ASSERT_EQ(same.goal, next.goal);
  EXPECT_EQ(core.goal_visits().count_near(next.goal), 0);
}

TEST(DecisionRules, ALocalGoalCutShortByTExpAndNotChosenAgainCountsAsAVisit) {
  const ExplorerConfig config = test_config();
  map::DenseGrid grid = square_floor(config);
  ExplorationCore core(config, grid.geometry());
  control::Pose2 robot{0.05, 0.05, 0.0};
  run_once(core, grid, robot, 0.0);
  const Decision first = core.decide(robot, 0.0);
  ASSERT_EQ(first.kind, DecisionKind::kLocalGoal);
  // T_exp with the robot where the same goal is chosen again: nothing is counted.
  run_once(core, grid, robot, 1.0);
  const Decision same = core.decide(robot, config.exploration_period_s);
  ASSERT_EQ(same.kind, DecisionKind::kLocalGoal);
  ASSERT_LE(distance(same.goal, first.goal), config.memory.frontier_merge_distance_m);
  EXPECT_EQ(core.goal_visits().count_near(first.goal), 0);
  // T_exp with the robot on the far side of the square, its path not finished: another goal,
  // and the one cut short counts as a visit.
  robot = {-0.9 * first.goal.x, -0.9 * first.goal.y, 0.0};
  ASSERT_FALSE(core.follower().finished());
  run_once(core, grid, robot, 9.0);
  const Decision other = core.decide(robot, 2.0 * config.exploration_period_s);
  ASSERT_EQ(other.kind, DecisionKind::kLocalGoal);
  ASSERT_GT(distance(other.goal, first.goal), config.memory.frontier_merge_distance_m);
  EXPECT_EQ(core.goal_visits().count_near(first.goal), 1);
}

TEST(DecisionRules, FrontierThatCannotBeClearedIsGivenUpAfterMaxVisits) {
  // The map never changes (no sensor): reaching a frontier does not clear it. The explorer must
  // not chase the same frontiers for ever.
  ExplorerConfig config = test_config();
  config.max_goal_visits = 2;
  map::DenseGrid grid = square_floor(config);
  ExplorationCore core(config, grid.geometry());
  control::Pose2 robot{0.05, 0.05, 0.0};
  double t = 0.0;
  int local_goals = 0;
  for (int step = 0; step < 500 && !core.finished(); ++step) {
    run_once(core, grid, robot, t);
    const Decision d = core.decide(robot, t);
    if (d.kind == DecisionKind::kLocalGoal) {
      ++local_goals;
      robot = follow_to_end(core, robot);
    }
    t += 0.2;
  }
  ASSERT_TRUE(core.finished());
  EXPECT_EQ(core.phase(), ExplorerPhase::kFinished);
  EXPECT_EQ(core.goals().back().kind, DecisionKind::kNoReachableGoal);
  // Finished, it stays so: blocked, it neither backs up nor drives.
  core.report_blocked(robot, true);
  EXPECT_EQ(core.phase(), ExplorerPhase::kFinished);
  EXPECT_EQ(core.command(robot).linear, 0.0);
  EXPECT_EQ(core.decide(robot, t).kind, DecisionKind::kNoReachableGoal);
  // Each spot was visited at most max_goal_visits times, and the frontiers were all given up.
  for (const Decision& d : core.goals()) {
    if (d.kind != DecisionKind::kLocalGoal) continue;
    EXPECT_LE(core.goal_visits().count_near(d.goal), config.max_goal_visits);
    EXPECT_TRUE(core.excluded_as_goal(d.goal));
  }
  EXPECT_GT(local_goals, 4);
  EXPECT_LT(local_goals, 200);
}

TEST(DecisionRules, UnreachableFrontierIsTriedOnceThenTheMissionEnds) {
  // A corridor with a side room behind a low wall: the sensor sees into the room (and its
  // unknown far end), the robot cannot get in. The explorer gives the room's frontier up and
  // ends: no frontier reachable anywhere.
  GridWorld world(0.1, CellBox{{-20, -20}, {140, 80}});
  world.add_floor(0.0, 0.0, 10.0, 1.2);
  world.add_low_wall(4.0, 1.2, 6.0, 1.4);
  world.add_floor(4.0, 1.4, 6.0, 6.0);
  // Without the wide approach the room's frontier is travelled to and proved unreachable there;
  // with it (the default) the robot drives up to the low wall from the corridor instead, and
  // the approach's visits give the frontier up. Either way the mission ends.
  for (const double wide : {0.0, ExplorerConfig{}.approach_wide_radius_m}) {
    SCOPED_TRACE(wide);
    ExplorerConfig config = test_config();
    config.approach_wide_radius_m = wide;
    Explorer ex(config, map::StorageKind::kGrid);
    const MissionLog log = run_mission(ex, world, {1.0, 0.6, 0.0}, MissionOptions{});
    ASSERT_TRUE(log.finished);
    EXPECT_EQ(log.decisions.back().kind, DecisionKind::kNoReachableGoal);
    bool travelled = false, approached_room = false;
    for (const Decision& d : log.decisions) {
      travelled = travelled || d.kind == DecisionKind::kTravel;
      approached_room = approached_room || (d.kind == DecisionKind::kApproach && d.goal.x > 4.0 &&
                                            d.goal.x < 6.0 && d.goal.y > 1.4);
    }
    if (wide == 0.0) {
      EXPECT_GT(ex.core().unreachable_spots().spots().size(), 0u);
      EXPECT_TRUE(travelled);
    } else {
      EXPECT_TRUE(approached_room);
    }
    // Frontiers remain (the room's far end), but none the robot can reach.
    const control::Pose2 end = log.trajectory.back();
    const MapFrontiers mf =
        brute_force_frontiers(to_grid(ex.map()), config.terrain.g_max, config.terrain.robot_radius,
                              ex.map().geometry().index_of(end.x, end.y), 1.0);
    EXPECT_GT(mf.frontiers.size(), 0u);
    EXPECT_EQ(mf.reachable, 0u);
    // The whole corridor is mapped.
    for (double x = 0.05; x < 10.0; x += 0.1) {
      for (double y = 0.05; y < 1.2; y += 0.1) {
        EXPECT_TRUE(ex.map().is_known(ex.map().geometry().index_of(x, y))) << x << " " << y;
      }
    }
  }
}

// A corridor with two side rooms behind low walls, 2.5 m apart.
GridWorld corridor_with_two_side_rooms() {
  GridWorld world(0.1, CellBox{{-20, -20}, {140, 80}});
  world.add_floor(0.0, 0.0, 12.0, 1.2);
  world.add_low_wall(3.0, 1.2, 4.5, 1.4);
  world.add_floor(3.0, 1.4, 4.5, 6.0);
  world.add_low_wall(6.5, 1.2, 8.0, 1.4);
  world.add_floor(6.5, 1.4, 8.0, 6.0);
  return world;
}

// Spots proved unreachable in each room of corridor_with_two_side_rooms (x 3-4.5 and 6.5-8).
void expect_both_rooms_given_up(const ExplorationCore& core) {
  int first = 0, second = 0;
  for (const map::Point2 p : core.unreachable_spots().spots()) {
    first += p.x > 2.5 && p.x < 5.0 ? 1 : 0;
    second += p.x > 6.0 && p.x < 8.5 ? 1 : 0;
  }
  EXPECT_GT(first, 0);
  EXPECT_GT(second, 0);
}

TEST(DecisionRules, ArrivalProvesOnlyItsOwnTargetUnreachable) {
  // The corridor of the test above with two side rooms behind low walls, 2.5 m apart (both in
  // the window from either): coming back to the first room's anchor proves that room's frontier
  // unreachable, not the other's, which is travelled to and proved on its own.
  const GridWorld world = corridor_with_two_side_rooms();
  ExplorerConfig config = test_config();
  // The proof by travel only: the wide approach would give both rooms up from the corridor
  // (test above).
  config.approach_wide_radius_m = 0.0;
  Explorer ex(config, map::StorageKind::kGrid);
  std::vector<Decision> travels;
  const MissionLog log = run_mission(ex, world, {1.0, 0.6, 0.0}, MissionOptions{},
                                     [&](const auto&, const Decision& d) {
                                       if (d.kind == DecisionKind::kTravel) travels.push_back(d);
                                     });
  ASSERT_TRUE(log.finished);
  EXPECT_EQ(log.decisions.back().kind, DecisionKind::kNoReachableGoal);
  // Travels went to each room (targets by x: the rooms span 3-4.5 and 6.5-8).
  bool first_room = false, second_room = false;
  for (const Decision& d : travels) {
    first_room = first_room || (d.goal.x > 2.5 && d.goal.x < 5.0 && d.goal.y > 1.4);
    second_room = second_room || (d.goal.x > 6.0 && d.goal.x < 8.5 && d.goal.y > 1.4);
  }
  EXPECT_TRUE(first_room);
  EXPECT_TRUE(second_room);
  // Both rooms' frontiers ended proved unreachable.
  expect_both_rooms_given_up(ex.core());
}

}  // namespace
}  // namespace burrow::explore::testing

namespace burrow::explore::testing {
namespace {

// What a level lidar shows right after the start next to a wall: no floor within its blind
// disc, the wall's foot a metre away as a two-cell plateau 0.8 m up (no known neighbour shows
// the step), and floor only from 1.2 m on, rising at 10 % (a ramp).
map::DenseGrid wall_and_far_floor(const ExplorerConfig& config) {
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  for (int j = -15; j < 15; ++j) {
    for (int i = -10; i <= -9; ++i) grid.set({i, j}, {0.8f, 1e-4f});  // x in [-1.0, -0.8)
    for (int i = 12; i < 25; ++i) {
      const double x = (i + 0.5) * config.terrain.resolution;
      grid.set({i, j}, {static_cast<float>(0.1 * x), 1e-4f});
    }
  }
  return grid;
}

TEST(DecisionRules, PlanningStartsOnlyFromCellsAtTheRobotsHeight) {
  ExplorerConfig config = test_config();
  config.start_search_radius_m = 2.0;
  map::DenseGrid grid = wall_and_far_floor(config);
  const map::MapGeometry& geo = grid.geometry();
  const control::Pose2 robot{0.05, 0.05, 0.0};
  const map::CellIndex rc = geo.index_of(robot.x, robot.y);

  // The reference, by brute force over the cells set above: the nearest floor cell (height
  // within g_max + start_max_slope * distance of the base at 0) and the nearest cell of all.
  auto nearest = [&](bool floor_only) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = -10; i < 25; ++i) {
      for (int j = -15; j < 15; ++j) {
        const auto cell = grid.find({i, j});
        if (!cell) continue;
        const map::Point2 p = geo.centre_of({i, j});
        const double d = std::hypot(p.x - geo.centre_of(rc).x, p.y - geo.centre_of(rc).y);
        const double allowed = config.terrain.g_max + config.start_max_slope * d;
        if (floor_only && std::abs(cell->height) > allowed) continue;
        best = std::min(best, d);
      }
    }
    return best;
  };
  auto start_distance = [&](const Decision& d) {
    const map::Point2 s = geo.centre_of(d.start);
    return std::hypot(s.x - geo.centre_of(rc).x, s.y - geo.centre_of(rc).y);
  };

  {  // Without the base height (the paper's explorer): the plateau is the nearest node.
    ExplorationCore core(config, geo);
    grid.update_window(rc);
    core.process(grid.view(grid.window()), robot, 0.0);
    ASSERT_TRUE(is_planning_node(core.layers(), map::CellIndex{-9, 0}));  // it passes as floor
    const Decision d = core.decide(robot, 0.0);
    EXPECT_NEAR(start_distance(d), nearest(false), 1e-9);
    EXPECT_LT(geo.centre_of(d.start).x, 0.0);
  }
  {  // With it: the plateau is refused, the start is the nearest floor cell, up the ramp.
    ExplorationCore core(config, geo);
    core.process(grid.view(grid.window()), robot, 0.0, 0.0);
    EXPECT_FALSE(core.start_allowed({-9, 0}));
    EXPECT_TRUE(core.start_allowed({12, 0}));
    const Decision d = core.decide(robot, 0.0);
    ASSERT_EQ(d.kind, DecisionKind::kLocalGoal);
    EXPECT_NEAR(start_distance(d), nearest(true), 1e-9);
    EXPECT_GT(geo.centre_of(d.start).x, 1.0);
    EXPECT_GT(d.goal.x, 1.0);  // the goal lies on the floor's side too
  }
}

}  // namespace
}  // namespace burrow::explore::testing

namespace burrow::explore::testing {
namespace {

// A closed corridor 20 m long and 1.2 m wide (walls all round), with one opening into unknown
// ground in its side wall near the west end: the only frontier. With `east_opening`, a second
// one in the same wall near the east end, x in [18.7, 19.7).
map::DenseGrid corridor_with_side_opening(const ExplorerConfig& config, bool east_opening = false) {
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  for (int i = -1; i <= 200; ++i) {
    for (int j = -1; j <= 12; ++j) {
      const bool wall = i == -1 || i == 200 || j == -1 || j == 12;
      if (j == 12 && i >= 3 && i < 13) continue;  // the opening: x in [0.3, 1.3)
      if (east_opening && j == 12 && i >= 187 && i < 197) continue;
      grid.set({i, j}, {wall ? 1.0f : 0.0f, 1e-4f});
    }
  }
  return grid;
}

TEST(DecisionRules, TravelGoesOnAlongItsPathWhenTExpChoosesTheSameTarget) {
  ExplorerConfig config = test_config();
  config.memory.given_up_retries = 0;  // the test below has the retry
  map::DenseGrid grid = corridor_with_side_opening(config);
  ExplorationCore core(config, grid.geometry());
  // Drive east from the opening without deciding: the route graph is laid, the opening's
  // frontier remembered; at x = 15 it is far outside the window.
  double t = 0.0;
  for (double x = 1.0; x <= 15.0; x += 0.5, t += 0.1) run_once(core, grid, {x, 0.6, 0.0}, t);
  control::Pose2 robot{15.0, 0.6, 0.0};
  const Decision first = core.decide(robot, t);
  ASSERT_EQ(first.kind, DecisionKind::kTravel);
  EXPECT_FALSE(first.kept_path);
  const std::vector<map::Point2> path = core.path();
  ASSERT_GE(path.size(), 3u);
  // Drive the path's first legs, then T_exp: the same target, so the path goes on as it was.
  for (int leg = 0; leg < 2; ++leg) {
    const map::Point2 w = core.path()[core.follower().current_waypoint()];
    robot = {w.x, w.y, robot.yaw};
    core.command(robot);
  }
  const std::size_t waypoint = core.follower().current_waypoint();
  ASSERT_GT(waypoint, 0u);
  run_once(core, grid, robot, t + 1.0);
  const Decision again = core.decide(robot, t + config.exploration_period_s);
  EXPECT_EQ(again.kind, DecisionKind::kTravel);
  EXPECT_EQ(again.frontier_id, first.frontier_id);
  EXPECT_TRUE(again.kept_path);
  EXPECT_EQ(core.path(), path);
  EXPECT_EQ(core.follower().current_waypoint(), waypoint);
  // Blocked on the way: the path is dropped and planned afresh once the robot has backed up.
  core.report_blocked(robot);
  robot = {robot.x - config.blocked_backup_m * std::cos(robot.yaw),
           robot.y - config.blocked_backup_m * std::sin(robot.yaw), robot.yaw};
  core.command(robot);
  ASSERT_FALSE(core.backing_up());
  const Decision replanned = core.decide(robot, t + config.exploration_period_s + 0.1);
  EXPECT_EQ(replanned.kind, DecisionKind::kTravel);
  EXPECT_FALSE(replanned.kept_path);
  EXPECT_NE(core.path(), path);
  EXPECT_EQ(core.follower().current_waypoint(), 0u);
  // Blocked on the way to the same frontier max_goal_visits times in all (count_blocked_as_visit):
  // it is given up, and as it was the only one, the mission ends.
  double now = t + config.exploration_period_s + 0.2;
  for (int k = 1; k < config.max_goal_visits; ++k, now += 0.1) {
    core.report_blocked(robot);
    robot = {robot.x - config.blocked_backup_m, robot.y, robot.yaw};
    core.command(robot);
    ASSERT_EQ(core.decide(robot, now).kind, k + 1 < config.max_goal_visits
                                                ? DecisionKind::kTravel
                                                : DecisionKind::kNoReachableGoal)
        << k;
  }
  EXPECT_TRUE(core.finished());
}

TEST(DecisionRules, WhatWasGivenUpIsForgottenOnceBeforeTheMissionEnds) {
  for (const int retries : {0, 1, 2}) {
    ExplorerConfig config = test_config();
    config.memory.given_up_retries = retries;
    map::DenseGrid grid = corridor_with_side_opening(config);
    ExplorationCore core(config, grid.geometry());
    double t = 0.0;
    for (double x = 1.0; x <= 15.0; x += 0.5, t += 0.1) run_once(core, grid, {x, 0.6, 0.0}, t);
    control::Pose2 robot{15.0, 0.6, 0.0};
    ASSERT_EQ(core.decide(robot, t).kind, DecisionKind::kTravel);
    // Blocked on the way to the only frontier, again and again: each round gives it up after
    // max_goal_visits blocks (count_blocked_as_visit); a retry forgets the visits and the blocked
    // marks, and the travel starts again.
    int blocks = 0;
    int after_retry = 0;
    for (; blocks < 100 && !core.finished(); ++blocks) {
      core.report_blocked(robot);
      robot = {robot.x - config.blocked_backup_m, robot.y, robot.yaw};
      core.command(robot);
      ASSERT_FALSE(core.backing_up());
      t += 0.1;
      const Decision d = core.decide(robot, t);
      if (d.after_retry) {
        ++after_retry;
        EXPECT_EQ(d.kind, DecisionKind::kTravel);
        EXPECT_TRUE(core.blocked_marks().empty());
        EXPECT_EQ(core.goal_visits().count_near(d.goal), 0);
      }
    }
    ASSERT_TRUE(core.finished()) << retries;
    EXPECT_EQ(core.goals().back().kind, DecisionKind::kNoReachableGoal);
    EXPECT_FALSE(core.goals().back().after_retry);
    EXPECT_EQ(after_retry, retries);
    EXPECT_EQ(core.given_up_retries(), retries);
    EXPECT_EQ(blocks, (retries + 1) * config.max_goal_visits) << retries;
    // The retries used are part of what a resumed mission continues from.
    EXPECT_EQ(core.memory_state().given_up_retries, retries);
  }
}

TEST(DecisionRules, NoRetryWhenNoFrontierIsLeft) {
  // A closed room, all known: no frontier, nothing to retry, even with a blocked mark given.
  ExplorerConfig config = test_config();
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  for (int i = -15; i < 15; ++i) {
    for (int j = -15; j < 15; ++j) {
      const bool wall = i == -15 || i == 14 || j == -15 || j == 14;
      grid.set({i, j}, {wall ? 0.5f : 0.0f, 1e-4f});
    }
  }
  ExplorationCore core(config, grid.geometry());
  const control::Pose2 robot{0.05, 0.05, 0.0};
  core.report_blocked(robot, false);
  run_once(core, grid, robot, 0.0);
  ASSERT_TRUE(core.clusters().empty());
  EXPECT_EQ(core.decide(robot, 0.0).kind, DecisionKind::kNoReachableGoal);
  EXPECT_EQ(core.given_up_retries(), 0);
  EXPECT_EQ(core.blocked_marks().size(), 1u);
}

}  // namespace
}  // namespace burrow::explore::testing

namespace burrow::explore::testing {
namespace {

TEST(DecisionRules, TravelGoesOnWhenItsTargetComesIntoTheWindow) {
  const ExplorerConfig config = test_config();
  map::DenseGrid grid = corridor_with_side_opening(config);
  ExplorationCore core(config, grid.geometry());
  ExplorationCore fresh(config, grid.geometry());  // the same runs, no travel under way
  double t = 0.0;
  for (double x = 1.0; x <= 15.0; x += 0.5, t += 0.1) {
    run_once(core, grid, {x, 0.6, 0.0}, t);
    run_once(fresh, grid, {x, 0.6, 0.0}, t);
  }
  control::Pose2 robot{15.0, 0.6, 0.0};
  const Decision first = core.decide(robot, t);
  ASSERT_EQ(first.kind, DecisionKind::kTravel);
  // Along the path (it ends at the opening's anchor, x = 3) until the opening is inside the
  // window's interior.
  for (int guard = 0; guard < 1000 && !core.follower().finished() && robot.x > 4.0; ++guard) {
    const map::Point2 w = core.path()[core.follower().current_waypoint()];
    const double dx = w.x - robot.x, dy = w.y - robot.y;
    const double step = std::min(0.1, std::hypot(dx, dy));
    const double len = std::max(1e-12, std::hypot(dx, dy));
    robot = {robot.x + step * dx / len, robot.y + step * dy / len, robot.yaw};
    core.command(robot);
  }
  ASSERT_FALSE(core.follower().finished());
  ASSERT_LE(robot.x, 4.0);
  const std::vector<map::Point2> path = core.path();
  run_once(core, grid, robot, t + 1.0);
  run_once(fresh, grid, robot, t + 1.0);
  // Without a travel under way, the opening is a local goal from here ...
  const Decision local = fresh.decide(robot, t + config.exploration_period_s);
  ASSERT_EQ(local.kind, DecisionKind::kLocalGoal);
  ASSERT_LE(distance(local.goal, first.goal), config.memory.frontier_merge_distance_m);
  // ... but the travel to it goes on along its path.
  const Decision again = core.decide(robot, t + config.exploration_period_s);
  EXPECT_EQ(again.kind, DecisionKind::kTravel);
  EXPECT_TRUE(again.kept_path);
  EXPECT_EQ(again.goal, first.goal);
  EXPECT_EQ(core.path(), path);
}

}  // namespace
}  // namespace burrow::explore::testing

namespace burrow::explore::testing {
namespace {

TEST(DecisionRules, TravelUnderWayKeepsItsTargetWhenAnotherBecomesCheaper) {
  const ExplorerConfig config = test_config();
  map::DenseGrid grid = corridor_with_side_opening(config, true);
  ExplorationCore core(config, grid.geometry());
  ExplorationCore fresh(config, grid.geometry());  // the same runs, no travel under way
  // East past both openings and back to the middle: both are remembered, both outside the
  // 4 m window.
  double t = 0.0;
  const auto drive = [&](double x) {
    run_once(core, grid, {x, 0.6, 0.0}, t);
    run_once(fresh, grid, {x, 0.6, 0.0}, t);
    t += 0.1;
  };
  for (double x = 1.0; x <= 19.0; x += 0.5) drive(x);
  for (double x = 19.0; x >= 12.0; x -= 0.5) drive(x);
  // Nearer the east opening: the travel goes there.
  control::Pose2 robot{12.0, 0.6, 0.0};
  const Decision first = core.decide(robot, t);
  ASSERT_EQ(first.kind, DecisionKind::kTravel);
  ASSERT_GT(first.goal.x, 15.0);
  const std::vector<map::Point2> path = core.path();
  // The robot ends up nearer the west opening before T_exp (the path not yet driven): from
  // there, without a travel under way, the west opening is the cheaper ...
  robot = {8.0, 0.6, 0.0};
  run_once(core, grid, robot, t + 1.0);
  run_once(fresh, grid, robot, t + 1.0);
  const Decision other = fresh.decide(robot, t + config.exploration_period_s);
  ASSERT_EQ(other.kind, DecisionKind::kTravel);
  ASSERT_LT(other.goal.x, 5.0);
  // ... but the travel under way keeps its target and its path.
  const Decision again = core.decide(robot, t + config.exploration_period_s);
  EXPECT_EQ(again.kind, DecisionKind::kTravel);
  EXPECT_TRUE(again.kept_path);
  EXPECT_EQ(again.goal, first.goal);
  EXPECT_EQ(again.frontier_id, first.frontier_id);
  EXPECT_EQ(core.path(), path);
}

}  // namespace
}  // namespace burrow::explore::testing

namespace burrow::explore::testing {
namespace {

TEST(DecisionRules, RememberedFrontiersBelowTheTravelMinimumAreNotTravelledTo) {
  // The opening's frontier, remembered from 14 m away: its largest cluster has n cells. With
  // the travel minimum at n the robot travels back to it; at n + 1 it does not, and as there is
  // no other frontier the mission ends, retries or not. Near it, in the window, it stays a local
  // goal whatever the minimum.
  std::size_t n = 0;
  {
    const ExplorerConfig config = test_config();
    map::DenseGrid grid = corridor_with_side_opening(config);
    ExplorationCore core(config, grid.geometry());
    double t = 0.0;
    for (double x = 1.0; x <= 15.0; x += 0.5, t += 0.1) run_once(core, grid, {x, 0.6, 0.0}, t);
    ASSERT_FALSE(core.memory().frontiers().empty());
    for (const RememberedFrontier& f : core.memory().frontiers()) {
      EXPECT_LT(f.position.x, 1.5);  // the opening's (it may be split into clusters)
      n = std::max(n, f.cells.size());
    }
    ASSERT_GE(n, 2u);
  }
  for (const int retries : {0, 1}) {
    for (const std::size_t minimum : {std::size_t{1}, n, n + 1}) {
      ExplorerConfig config = test_config();
      config.memory.given_up_retries = retries;
      config.memory.travel_min_cells = static_cast<int>(minimum);
      map::DenseGrid grid = corridor_with_side_opening(config);
      ExplorationCore core(config, grid.geometry());
      double t = 0.0;
      for (double x = 1.0; x <= 15.0; x += 0.5, t += 0.1) run_once(core, grid, {x, 0.6, 0.0}, t);
      const Decision d = core.decide({15.0, 0.6, 0.0}, t);
      if (minimum <= n) {
        EXPECT_EQ(d.kind, DecisionKind::kTravel) << minimum;
        EXPECT_FALSE(core.finished());
      } else {
        EXPECT_EQ(d.kind, DecisionKind::kNoReachableGoal) << minimum;
        EXPECT_TRUE(core.finished());
        EXPECT_EQ(core.given_up_retries(), 0);  // nothing worth a retry was left
      }
      ExplorationCore near(config, grid.geometry());
      run_once(near, grid, {0.8, 0.6, 0.0}, 0.0);
      EXPECT_EQ(near.decide({0.8, 0.6, 0.0}, 0.0).kind, DecisionKind::kLocalGoal) << minimum;
    }
  }
}

TEST(DecisionRules, ATravelMinimumBelowOneIsRefused) {
  ExplorerConfig config = test_config();
  config.memory.travel_min_cells = 0;
  EXPECT_THROW(validate(config), std::invalid_argument);
}

}  // namespace
}  // namespace burrow::explore::testing

namespace burrow::explore::testing {
namespace {

TEST(ExplorerStrategies, TourGivesUpAGoalItMakesNoProgressTowards) {
  ExplorerConfig config = test_config();
  config.strategy = Strategy::kTour;
  config.tour.close_after_looks = 0;  // nothing but the progress watch gives a goal up
  map::DenseGrid grid = square_floor(config);
  ExplorationCore core(config, grid.geometry());
  const double merge = config.memory.frontier_merge_distance_m;
  // The robot never gets anywhere (its wheels turn, the ground does not let it go): the tour
  // decides again every T_exp from the same spot.
  const control::Pose2 robot{0.05, 0.05, 0.0};
  run_once(core, grid, robot, 0.0);
  const Decision first = core.decide(robot, 0.0);
  ASSERT_EQ(first.kind, DecisionKind::kLocalGoal);
  const double timeout = config.tour.progress_timeout_s;
  double t = 0.0;
  for (t = config.exploration_period_s; t < timeout; t += config.exploration_period_s) {
    run_once(core, grid, robot, t);
    const Decision d = core.decide(robot, t);
    ASSERT_NE(d.kind, DecisionKind::kKeep) << t;
    EXPECT_LE(distance(d.goal, first.goal), merge) << "kept until the timeout, at " << t;
    EXPECT_EQ(core.unreachable_spots().count_near(first.goal), 0) << t;
  }
  run_once(core, grid, robot, t);
  const Decision next = core.decide(robot, t);
  EXPECT_GT(core.unreachable_spots().count_near(first.goal), 0);
  EXPECT_GT(distance(next.goal, first.goal), merge);
  // A robot that gets closer keeps its goal: the next one is not given up at its own timeout
  // when the robot moves towards it in between.
  control::Pose2 moving = robot;
  for (double s = t + config.exploration_period_s; s < t + 2.0 * timeout;
       s += config.exploration_period_s) {
    moving.x +=
        0.6 * (next.goal.x - moving.x) / std::max(1.0, distance(next.goal, {moving.x, moving.y}));
    moving.y +=
        0.6 * (next.goal.y - moving.y) / std::max(1.0, distance(next.goal, {moving.x, moving.y}));
    if (distance(next.goal, {moving.x, moving.y}) < 0.7) break;
    run_once(core, grid, moving, s);
    core.decide(moving, s);
    EXPECT_EQ(core.unreachable_spots().count_near(next.goal), 0) << s;
  }
}

TEST(ExplorerStrategies, TourGivesUpEachUnreachableRoomAndEnds) {
  // The two side rooms of ArrivalProvesOnlyItsOwnTargetUnreachable with the tour: both rooms'
  // frontiers end given up, and the mission ends.
  const GridWorld world = corridor_with_two_side_rooms();
  ExplorerConfig config = test_config();
  config.strategy = Strategy::kTour;
  config.tour.min_range_m = 0.5;
  config.tour.max_range_m = 1.5;
  config.approach_wide_radius_m = 0.0;
  Explorer ex(config, map::StorageKind::kGrid);
  const MissionLog log = run_mission(ex, world, {1.0, 0.6, 0.0}, MissionOptions{});
  ASSERT_TRUE(log.finished);
  EXPECT_EQ(log.decisions.back().kind, DecisionKind::kNoReachableGoal);
  expect_both_rooms_given_up(ex.core());
}

TEST(ExplorerStrategies, AFrontierApproachedFromItsAnchorIsApproachedOnceThenGivenUp) {
  // The island beyond the corridor's wall gap: no window search reaches its frontiers. The tour
  // travels to each one's anchor, approaches it once from there (the sensor might fill the gap),
  // and gives up what the approach did not bring within reach; without that proof every
  // frontier of the island was approached max_goal_visits times.
  ExplorerConfig config = test_config();
  config.strategy = Strategy::kTour;
  config.tour.close_after_looks = 0;
  config.memory.given_up_retries = 0;  // a retry forgets the proofs and approaches again
  map::DenseGrid grid = corridor_wall_gap_island(config);
  ExplorationCore core(config, grid.geometry());
  const double merge = config.memory.frontier_merge_distance_m;
  control::Pose2 robot{-1.45, 0.05, 0.0};
  std::vector<map::Point2> approached;
  for (int step = 0; step < 300 && !core.finished(); ++step) {
    run_once(core, grid, robot, 1.0 * step);
    const Decision d = core.decide(robot, 1.0 * step);
    if (d.kind == DecisionKind::kApproach) {
      for (const map::Point2 p : approached) {
        EXPECT_GT(distance(p, d.goal), merge) << "approached again at " << step;
      }
      approached.push_back(d.goal);
    }
    if (!core.finished() && !core.follower().finished()) robot = follow_to_end(core, robot);
  }
  EXPECT_TRUE(core.finished());
  EXPECT_FALSE(approached.empty());
}

}  // namespace
}  // namespace burrow::explore::testing

namespace burrow::explore::testing {
namespace {

// A corridor 1.2 m wide between walls, open at both ends: known floor for x in [-3, 3), unknown
// beyond each end, so the only frontiers are the two ends.
map::DenseGrid corridor_open_at_both_ends(const ExplorerConfig& config) {
  map::DenseGrid grid(map::MapGeometry(config.terrain.resolution), config.window);
  for (int i = -30; i < 30; ++i) {
    for (int j = -1; j <= 12; ++j) {
      const bool wall = j == -1 || j == 12;
      grid.set({i, j}, {wall ? 1.0f : 0.0f, 1e-4f});
    }
  }
  return grid;
}

TEST(ExplorerStrategies, TourPricesTheTurnBeforeTheFirstLeg) {
  // The robot faces east, 0.4 m west of the middle: the west end is 0.8 m nearer, but turning
  // round costs pi rad / 1.5 rad/s at 0.5 m/s plus a stop (2 x 0.3 m), 1.65 m. Priced by
  // distance alone the tour turns round to the west end; with its turns, it drives on east.
  const control::Pose2 robot{-0.4, 0.6, 0.0};
  for (const bool price_turns : {false, true}) {
    ExplorerConfig config = test_config();
    config.strategy = Strategy::kTour;
    config.tour.price_turns = price_turns;
    map::DenseGrid grid = corridor_open_at_both_ends(config);
    ExplorationCore core(config, grid.geometry());
    run_once(core, grid, robot, 0.0);
    const Decision d = core.decide(robot, 0.0);
    ASSERT_EQ(d.kind, DecisionKind::kLocalGoal) << price_turns;
    EXPECT_EQ(d.goal.x > 0.0, price_turns) << "goal x " << d.goal.x;
    // Facing west instead, both prices pick the west end: nearer and straight ahead.
    ExplorationCore west(config, grid.geometry());
    const control::Pose2 facing_west{robot.x, robot.y, std::numbers::pi};
    run_once(west, grid, facing_west, 0.0);
    EXPECT_LT(west.decide(facing_west, 0.0).goal.x, 0.0) << price_turns;
  }
}

}  // namespace
}  // namespace burrow::explore::testing
