#include "burrow/terrain/planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>

#include "burrow/terrain/frontiers.h"
#include "burrow/terrain/obstacles.h"
#include "burrow/terrain/pipeline.h"
#include "burrow/terrain/traversability.h"
#include "reference.h"

namespace burrow::terrain {
namespace {

using map::CellBox;
using map::CellIndex;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Layers straight from a picture: '#' untraversable, '.' traversable, '?' unknown, digits a
// traversable cell with that cost.
TerrainLayers layers_from(const std::vector<std::string>& rows) {
  TerrainLayers L;
  L.box = {{0, 0}, {static_cast<int>(rows.size()), static_cast<int>(rows[0].size())}};
  for (const auto& row : rows) {
    for (const char ch : row) {
      const std::uint8_t code = ch == '#' ? kUntraversable : ch == '?' ? kUnknown : kTraversable;
      L.grown.push_back(code);
      L.cost.push_back(code != kTraversable       ? std::nanf("")
                       : (ch >= '0' && ch <= '9') ? static_cast<float>(ch - '0')
                                                  : 0.0f);
    }
  }
  return L;
}

TerrainLayers random_layers(std::mt19937_64& rng, int rows, int cols) {
  TerrainLayers L;
  L.box = {{2, -4}, {rows + 2, cols - 4}};
  std::uniform_real_distribution<double> u(0, 1);
  const double blocked = 0.1 + 0.3 * u(rng), unknown = 0.1 * u(rng);
  for (std::size_t k = 0; k < L.cells(); ++k) {
    const double x = u(rng);
    const std::uint8_t code = x < blocked             ? kUntraversable
                              : x < blocked + unknown ? kUnknown
                                                      : kTraversable;
    L.grown.push_back(code);
    L.cost.push_back(code == kTraversable ? static_cast<float>(u(rng) < 0.5 ? 0.0 : u(rng))
                                          : std::nanf(""));
  }
  return L;
}

CellIndex random_node(std::mt19937_64& rng, const TerrainLayers& L) {
  for (int tries = 0; tries < 1000; ++tries) {
    const std::size_t k = rng() % L.cells();
    if (L.grown[k] == kTraversable) return L.cell_at(k);
  }
  return L.box.min;
}

// The path is a chain of legal moves whose costs add up to the reported cost.
void expect_valid_path(const TerrainLayers& L, const PathResult& p, CellIndex s, CellIndex t,
                       double r) {
  ASSERT_TRUE(p.found);
  ASSERT_FALSE(p.path.empty());
  EXPECT_EQ(p.path.front(), s);
  EXPECT_EQ(p.path.back(), t);
  double cost = 0.0, length = 0.0;
  auto node = [&](CellIndex c) { return L.contains(c) && L.grown[L.offset(c)] == kTraversable; };
  for (std::size_t q = 0; q < p.path.size(); ++q) {
    ASSERT_TRUE(node(p.path[q]));
    if (q == 0) continue;
    const CellIndex a = p.path[q - 1], b = p.path[q];
    const int di = b.i - a.i, dj = b.j - a.j;
    ASSERT_TRUE(std::abs(di) <= 1 && std::abs(dj) <= 1 && (di != 0 || dj != 0));
    if (di != 0 && dj != 0) {
      ASSERT_TRUE(node({a.i + di, a.j}) && node({a.i, a.j + dj})) << "corner cut";
    }
    const double step = (di != 0 && dj != 0) ? r * std::sqrt(2.0) : r;
    length += step;
    cost += step + L.cost[L.offset(b)];
  }
  EXPECT_NEAR(cost, p.cost, 1e-9 * std::max(1.0, cost));
  EXPECT_NEAR(length, p.length_m, 1e-9 * std::max(1.0, length));
}

TEST(AStar, OptimalAgainstDijkstraOnRandomGrids) {
  std::mt19937_64 rng(21);
  TerrainConfig c;
  c.resolution = 0.075;
  PathPlanner planner(c);
  int found = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const TerrainLayers L =
        random_layers(rng, 1 + static_cast<int>(rng() % 30), 1 + static_cast<int>(rng() % 30));
    const CellIndex s = random_node(rng, L);
    const auto ref = testing::reference_dijkstra(L, s, c.resolution);
    for (int goal = 0; goal < 5; ++goal) {
      const CellIndex t = random_node(rng, L);
      const PathResult p = planner.plan(L, s, t, 0);
      const double want = ref[L.offset(t)];
      if (std::isinf(want) || L.grown[L.offset(s)] != kTraversable) {
        EXPECT_FALSE(p.found);
        EXPECT_TRUE(p.path.empty());
        continue;
      }
      ++found;
      EXPECT_NEAR(p.cost, want, 1e-9 * std::max(1.0, want)) << trial;
      expect_valid_path(L, p, s, t, c.resolution);
    }
  }
  EXPECT_GT(found, 500);  // the comparison really ran on reachable goals
}

TEST(AStar, NoCornerCutting) {
  PathPlanner planner(TerrainConfig{.resolution = 1.0});
  // The diagonal (0,0) -> (1,1) passes beside (0,1), which is blocked: go round.
  auto p = planner.plan(layers_from({".#", ".."}), {0, 0}, {1, 1}, 0);
  ASSERT_TRUE(p.found);
  EXPECT_EQ(p.path, (std::vector<CellIndex>{{0, 0}, {1, 0}, {1, 1}}));
  EXPECT_DOUBLE_EQ(p.cost, 2.0);
  // Both beside cells free: the diagonal.
  p = planner.plan(layers_from({"..", ".."}), {0, 0}, {1, 1}, 0);
  ASSERT_TRUE(p.found);
  EXPECT_EQ(p.path, (std::vector<CellIndex>{{0, 0}, {1, 1}}));
  EXPECT_DOUBLE_EQ(p.cost, std::sqrt(2.0));
  // Both blocked: no way through the gap between touching corners.
  p = planner.plan(layers_from({".#", "#."}), {0, 0}, {1, 1}, 0);
  EXPECT_FALSE(p.found);
  // Unknown cells are never entered, nor passed beside.
  p = planner.plan(layers_from({".?", ".."}), {0, 0}, {1, 1}, 0);
  ASSERT_TRUE(p.found);
  EXPECT_EQ(p.path.size(), 3u);
  p = planner.plan(layers_from({".?."}), {0, 0}, {0, 2}, 0);
  EXPECT_FALSE(p.found);
}

TEST(AStar, CostOfTheTargetCellIsAdded) {
  PathPlanner planner(TerrainConfig{.resolution = 1.0});
  // Straight along row 1 steps into the 9 (cost 13); every cheapest path (2 + 2 sqrt 2) goes
  // round it.
  const auto L = layers_from({".....", "..9..", "....."});
  const auto p = planner.plan(L, {1, 0}, {1, 4}, 0);
  ASSERT_TRUE(p.found);
  EXPECT_NEAR(p.cost, 2.0 + 2.0 * std::sqrt(2.0), 1e-12);  // (1,0)-(0,1)-(0,2)-(0,3)-(1,4)
  for (const CellIndex x : p.path) EXPECT_FALSE(x == (CellIndex{1, 2}));
}

TEST(AStar, ExpansionBudget) {
  std::mt19937_64 rng(22);
  TerrainConfig c;
  PathPlanner planner(c);
  int checked = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const TerrainLayers L = random_layers(rng, 30, 30);
    const CellIndex s = random_node(rng, L), t = random_node(rng, L);
    const PathResult free = planner.plan(L, s, t, 0);
    if (!free.found) continue;
    ++checked;
    const std::int64_t e = free.expansions;
    ASSERT_GE(e, 1);
    const PathResult enough = planner.plan(L, s, t, e);
    EXPECT_TRUE(enough.found);
    EXPECT_EQ(enough.expansions, e);
    EXPECT_EQ(enough.cost, free.cost);
    if (e > 1) {
      const PathResult short_of = planner.plan(L, s, t, e - 1);
      EXPECT_FALSE(short_of.found);
      EXPECT_EQ(short_of.expansions, e - 1);
      EXPECT_TRUE(short_of.path.empty());
    }
  }
  EXPECT_GT(checked, 30);
}

// reaches_within against the search itself: an A* without a budget takes e expansions to its
// goal, so one with budget b reaches it exactly when b >= e (AStar.ExpansionBudget). Each
// verdict the Dijkstra search's cells give must be that one. Random grids, half their cells
// without cost, have many paths of equal cost and straight runs where f = g + h is the goal's
// cost.
TEST(PathPlanner, ReachesWithinAgreesWithTheBudgetedSearch) {
  std::mt19937_64 rng(5);
  TerrainConfig c;
  PathPlanner planner(c);
  int definite = 0, open = 0, reached = 0, missed = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const TerrainLayers L = random_layers(rng, 40, 50);
    const CellIndex s = random_node(rng, L);
    std::vector<CellIndex> goals;
    for (int g = 0; g < 8; ++g) goals.push_back(random_node(rng, L));
    const std::vector<double> costs = planner.price_all(L, s, goals, 0).costs;
    struct Ask {
      std::size_t goal;
      std::int64_t budget;
      std::optional<bool> verdict;
    };
    std::vector<Ask> asks;
    std::vector<std::int64_t> needs(goals.size(), 0);
    for (std::size_t g = 0; g < goals.size(); ++g) {
      if (!std::isfinite(costs[g])) {
        EXPECT_EQ(planner.reaches_within(L, goals[g], 100), std::nullopt);  // not settled
      }
    }
    // The expansions each goal needs, from the search (it invalidates the pricing: asked after).
    std::vector<std::int64_t> budgets_of_goal;
    for (std::size_t g = 0; g < goals.size(); ++g) {
      if (!std::isfinite(costs[g])) continue;
      needs[g] = planner.plan(L, s, goals[g], 0).expansions;
      EXPECT_EQ(planner.reaches_within(L, goals[g], 1), std::nullopt);  // another search came
    }
    planner.price_all(L, s, goals, 0);
    for (std::size_t g = 0; g < goals.size(); ++g) {
      if (!std::isfinite(costs[g])) continue;
      const std::int64_t e = needs[g];
      for (const std::int64_t b : {std::int64_t{1}, e / 2, e - 1, e, e + 1, 2 * e}) {
        if (b < 1) continue;
        asks.push_back({g, b, planner.reaches_within(L, goals[g], b)});
      }
      EXPECT_EQ(planner.reaches_within(L, goals[g], 0), true);  // no budget: settled is reached
    }
    for (const Ask& a : asks) {
      const bool truth = planner.plan(L, s, goals[a.goal], a.budget).found;
      EXPECT_EQ(truth, a.budget >= needs[a.goal]);
      if (!a.verdict) {
        // Next to the budget the goal needs, the cells at the goal's cost (straight runs without
        // cost) A* takes before it finds the goal decide: open there, and seldom elsewhere.
        const bool far = a.budget <= needs[a.goal] / 2 || a.budget >= 2 * needs[a.goal];
        if (far) ++open;
        continue;
      }
      ++definite;
      EXPECT_EQ(*a.verdict, truth) << "trial " << trial << " goal " << a.goal << " budget "
                                   << a.budget << " needs " << needs[a.goal];
      ++(truth ? reached : missed);
    }
  }
  EXPECT_GT(reached, 100);
  EXPECT_GT(missed, 100);
  EXPECT_LT(open, definite / 20) << open << " left open far from the budget needed, " << definite
                                 << " told";
  // A budgeted pricing settles only part of the window: it tells nothing.
  std::mt19937_64 again(9);
  const TerrainLayers L = random_layers(again, 30, 30);
  const CellIndex s = random_node(again, L), t = random_node(again, L);
  const std::vector<CellIndex> target{t};
  planner.price_all(L, s, target, 50);
  EXPECT_EQ(planner.reaches_within(L, t, 100), std::nullopt);
}

TEST(AStar, DefaultBudgetIsThePapers) {
  EXPECT_EQ(TerrainConfig{}.max_expansions, 20000);
  // A goal just behind a long wall needs more than 20 000 expansions and is then unreachable.
  std::vector<std::string> rows(300, std::string(300, '.'));
  for (int i = 0; i < 299; ++i) rows[i][150] = '#';
  const TerrainLayers L = layers_from(rows);
  TerrainConfig c;
  const PathResult limited = plan_path(L, {0, 149}, {0, 151}, c);
  c.max_expansions = 0;
  const PathResult unlimited = plan_path(L, {0, 149}, {0, 151}, c);
  ASSERT_TRUE(unlimited.found);
  EXPECT_GT(unlimited.expansions, 20000);
  EXPECT_FALSE(limited.found);
  EXPECT_EQ(limited.expansions, 20000);
}

TEST(AStar, StartEqualsGoalAndInvalidEnds) {
  PathPlanner planner(TerrainConfig{.resolution = 1.0});
  const auto L = layers_from({"..#"});
  auto p = planner.plan(L, {0, 1}, {0, 1}, 0);
  ASSERT_TRUE(p.found);
  EXPECT_EQ(p.cost, 0.0);
  EXPECT_EQ(p.path, (std::vector<CellIndex>{{0, 1}}));
  EXPECT_FALSE(planner.plan(L, {0, 0}, {0, 2}, 0).found);   // goal untraversable
  EXPECT_FALSE(planner.plan(L, {0, 0}, {0, 7}, 0).found);   // goal outside the box
  EXPECT_FALSE(planner.plan(L, {-1, 0}, {0, 0}, 0).found);  // start outside the box
}

TEST(Dijkstra, PricesLikeTheReference) {
  std::mt19937_64 rng(23);
  TerrainConfig c;
  PathPlanner planner(c);
  for (int trial = 0; trial < 100; ++trial) {
    const TerrainLayers L =
        random_layers(rng, 1 + static_cast<int>(rng() % 30), 1 + static_cast<int>(rng() % 30));
    const CellIndex s = random_node(rng, L);
    std::vector<CellIndex> targets;
    for (int t = 0; t < 6; ++t) targets.push_back(random_node(rng, L));
    targets.push_back({L.box.max.i + 3, 0});  // outside: +inf
    const auto pricing = planner.price_all(L, s, targets, 0);
    const auto ref = testing::reference_dijkstra(L, s, c.resolution);
    for (std::size_t t = 0; t < targets.size(); ++t) {
      const double want = L.contains(targets[t]) ? ref[L.offset(targets[t])] : kInf;
      if (std::isinf(want)) {
        EXPECT_TRUE(std::isinf(pricing.costs[t]));
      } else {
        EXPECT_NEAR(pricing.costs[t], want, 1e-9 * std::max(1.0, want));
        const auto path = planner.path_to(L, targets[t]);
        ASSERT_FALSE(path.empty());
        EXPECT_EQ(path.front(), s);
        EXPECT_EQ(path.back(), targets[t]);
      }
    }
  }
}

TEST(CheapestGoal, TiesGoToTheLowerIndex) {
  EXPECT_EQ(cheapest(std::vector<double>{}), -1);
  EXPECT_EQ(cheapest(std::vector<double>{kInf, kInf}), -1);
  EXPECT_EQ(cheapest(std::vector<double>{3.0, 1.0, 2.0}), 1);
  EXPECT_EQ(cheapest(std::vector<double>{3.0, 1.0 + 1e-12, 1.0}), 1);
}

// The paper's goal selection (one A* per representative) and one Dijkstra choose the same goal
// at the same costs on real pipelines over random maps.
TEST(GoalSelection, AStarPerRepresentativeAndDijkstraAgree) {
  std::mt19937_64 rng(24);
  int compared = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const auto s = testing::random_scene(rng, 40);
    TerrainConfig c;
    c.robot_radius = (trial % 3) * 0.075;
    c.g_max = 0.3;
    c.cluster_max_size = 1 + trial % 10;
    c.cost_weight = (trial % 2) ? 1.0 : 0.0;
    c.max_expansions = 0;
    TerrainPipeline pipe(c);
    pipe.run(s.grid.view(s.box));
    const TerrainLayers& L = pipe.layers();
    const CellIndex robot = random_node(rng, L);
    const GoalSelection a = pipe.select_goal(robot, GoalMethod::kAStarPerRepresentative);
    const GoalSelection d = pipe.select_goal(robot, GoalMethod::kSingleDijkstra);
    ASSERT_EQ(a.costs.size(), pipe.clusters().size());
    ASSERT_EQ(d.costs.size(), pipe.clusters().size());
    ASSERT_EQ(a.cluster, d.cluster) << trial;
    for (std::size_t k = 0; k < a.costs.size(); ++k) {
      if (std::isinf(a.costs[k])) {
        EXPECT_TRUE(std::isinf(d.costs[k]));
      } else {
        EXPECT_NEAR(a.costs[k], d.costs[k], 1e-9 * std::max(1.0, a.costs[k]));
      }
    }
    if (a.cluster >= 0) {
      ++compared;
      EXPECT_EQ(a.goal, d.goal);
      EXPECT_EQ(a.path.front(), robot);
      EXPECT_EQ(a.path.back(), a.goal);
      EXPECT_EQ(d.path.front(), robot);
      EXPECT_EQ(d.path.back(), d.goal);
      // The chosen one is the cheapest.
      for (const double x : a.costs) EXPECT_LE(a.cost, x + 1e-9);
    }
  }
  EXPECT_GT(compared, 50);
}

}  // namespace
}  // namespace burrow::terrain
