#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "burrow/map/cell_index.h"
#include "burrow/terrain/config.h"
#include "burrow/terrain/frontiers.h"
#include "burrow/terrain/layers.h"

namespace burrow::terrain {

/// A path found by A*. cost = sum over steps of (step length in metres + d(target cell));
/// length_m = sum of the step lengths; path from start to goal inclusive (empty when not found).
struct PathResult {
  bool found = false;
  double cost = std::numeric_limits<double>::infinity();
  double length_m = 0.0;
  std::int64_t expansions = 0;  ///< cells taken off the open list and expanded
  std::vector<map::CellIndex> path;
};

/// Shortest paths over the layers of one box: the nodes are the cells whose grown code is
/// kTraversable (known and traversable after growing; unknown cells are never entered), the
/// moves the 8-neighbourhood without corner cutting (a diagonal step only when both cells it
/// passes beside are nodes too), and a step into cell n costs its length (r or r sqrt 2) plus
/// d(n) from layers.cost. Keeps its search buffers between calls (reset in O(1) by stamping), so
/// pricing many goals does not clear box-sized arrays each time. One object per thread.
class PathPlanner {
 public:
  explicit PathPlanner(const TerrainConfig& config = {});

  /// A* from start to goal with the Euclidean heuristic (admissible and consistent, as every
  /// step costs at least its length). A search expands at most max_expansions cells (0 =
  /// unlimited); the goal is unreachable when it is not expanded within the budget. Ties on the
  /// open list go to the deeper cell, then to the lower layer offset, so results are
  /// deterministic. Not found (0 expansions) when start or goal is outside the box or not a
  /// node.
  PathResult plan(const TerrainLayers& layers, map::CellIndex start, map::CellIndex goal,
                  std::int64_t max_expansions);
  PathResult plan(const TerrainLayers& layers, map::CellIndex start, map::CellIndex goal) {
    return plan(layers, start, goal, config_.max_expansions);
  }

  /// One Dijkstra search from start that prices every target at once: costs[t] is the
  /// cost of the cheapest path to targets[t] (+inf when it is not a node or was not settled).
  /// Stops when every target is settled, the open list is empty, or max_expansions cells were
  /// expanded (0 = unlimited; the budget bounds this one search, so with a budget its horizon
  /// is a cost disc around the robot, not the per-goal horizon of plan()).
  struct Pricing {
    std::vector<double> costs;
    std::int64_t expansions = 0;
  };
  Pricing price_all(const TerrainLayers& layers, map::CellIndex start,
                    std::span<const map::CellIndex> targets, std::int64_t max_expansions);

  /// After price_all: the cheapest path from its start to a target it settled (empty if not).
  std::vector<map::CellIndex> path_to(const TerrainLayers& layers, map::CellIndex target) const;

  /// After price_all without a budget, and before any other search: whether plan(layers, start,
  /// goal, max_expansions) from the same start would reach `goal`, a target it settled, told
  /// from the cells it settled instead of searching again. Before it takes the goal, A* with a
  /// consistent heuristic expands the start and exactly the cells whose f = g + h lies below
  /// the goal's cost: the goal wins the ties at its cost (ties go to the deeper cell, and h is 0
  /// only at the goal). Those cells are among the ones settled, in order of g. Nothing when
  /// rounding leaves it open (cells within 1e-9 of the goal's cost, relative, decide it), when
  /// the goal was not settled, or when another search came between: plan() must be asked
  /// (PathPlanner.ReachesWithinAgreesWithTheBudgetedSearch, tests/terrain/planner_test.cc).
  std::optional<bool> reaches_within(const TerrainLayers& layers, map::CellIndex goal,
                                     std::int64_t max_expansions) const;

  const TerrainConfig& config() const { return config_; }

 private:
  struct OpenEntry {
    double f;
    double g;
    std::int32_t k;
  };
  void prepare(const TerrainLayers& layers);
  bool is_node(const TerrainLayers& layers, map::CellIndex c) const;
  std::vector<map::CellIndex> trace(const TerrainLayers& layers, std::int32_t k) const;
  template <bool kAStar>
  void search(const TerrainLayers& layers, std::int32_t start, std::int32_t goal,
              std::int64_t max_expansions, std::int64_t& expansions, bool& reached_goal,
              std::size_t& targets_left);

  TerrainConfig config_;
  std::uint32_t stamp_ = 0;            ///< the current search
  std::vector<std::uint32_t> seen_;    ///< == stamp_: g_ and parent_ hold this search's values
  std::vector<std::uint32_t> closed_;  ///< == stamp_: expanded in this search
  std::vector<std::uint32_t> target_;  ///< == stamp_: a target of this price_all
  std::vector<double> g_;
  std::vector<std::int32_t> parent_;
  std::vector<OpenEntry> open_;
  map::CellBox searched_box_{};
  /// The last search was a price_all without a budget; settled_ holds its cells in the order it
  /// settled them (start first).
  bool priced_all_ = false;
  std::vector<std::int32_t> settled_;
};

/// A* from start to goal with config.max_expansions (see PathPlanner::plan).
PathResult plan_path(const TerrainLayers& layers, map::CellIndex start, map::CellIndex goal,
                     const TerrainConfig& config);

/// The next navigational goal: the cluster whose representative is cheapest to reach from the
/// robot. Costs that agree to 1e-9 (relative) are a tie, won by the lower cluster id, so both
/// methods choose the same goal despite different rounding along equal-cost paths.
struct GoalSelection {
  int cluster = -1;  ///< chosen cluster id, -1 when no representative is reachable
  map::CellIndex goal{};
  double cost = std::numeric_limits<double>::infinity();
  std::vector<double> costs;         ///< per cluster (by id), +inf where unreachable
  std::int64_t expansions = 0;       ///< over all searches
  std::vector<map::CellIndex> path;  ///< robot to goal inclusive, empty when cluster == -1
};

/// The paper's way: one A* per representative, each with its own budget.
GoalSelection select_goal_astar(PathPlanner& planner, const TerrainLayers& layers,
                                map::CellIndex robot, std::span<const FrontierCluster> clusters,
                                std::int64_t max_expansions);
/// One Dijkstra from the robot that prices all representatives (budget for the whole search).
GoalSelection select_goal_dijkstra(PathPlanner& planner, const TerrainLayers& layers,
                                   map::CellIndex robot, std::span<const FrontierCluster> clusters,
                                   std::int64_t max_expansions);

/// Index of the cheapest finite cost under the tie rule above; -1 when none is finite.
int cheapest(std::span<const double> costs);

}  // namespace burrow::terrain
