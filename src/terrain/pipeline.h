#pragma once

#include <chrono>
#include <vector>

#include "burrow/map/storage.h"
#include "burrow/terrain/config.h"
#include "burrow/terrain/distance_transform.h"
#include "burrow/terrain/frontiers.h"
#include "burrow/terrain/layers.h"
#include "burrow/terrain/obstacles.h"
#include "burrow/terrain/planner.h"
#include "burrow/terrain/traversability.h"

namespace burrow::terrain {

/// Wall time of each step of the last run, milliseconds (std::chrono::steady_clock).
struct StepTimes {
  double traversability_ms = 0.0;  ///< equation (3), with gap bridging when enabled
  double growing_ms = 0.0;         ///< distance transform + growing
  double cost_map_ms = 0.0;
  double frontiers_ms = 0.0;  ///< detection
  double clustering_ms = 0.0;
  double goal_selection_ms = 0.0;  ///< select_goal(), when called after run()

  double total_ms() const {
    return traversability_ms + growing_ms + cost_map_ms + frontiers_ms + clustering_ms +
           goal_selection_ms;
  }
};

enum class GoalMethod {
  kAStarPerRepresentative,  ///< the paper's: one A* per representative
  kSingleDijkstra,          ///< one Dijkstra from the robot prices them all
};

/// All processes of one scan over one view, in order, each timed on its own. Keeps the layers and
/// the buffers of the distance transform and the planner between runs, so a run after the first
/// allocates nothing for a box of the same size (besides the clusters).
class TerrainPipeline {
 public:
  explicit TerrainPipeline(const TerrainConfig& config = {}) : config_(config), planner_(config) {
    validate(config);
  }

  /// Traversability, growing, cost map, frontier detection and clustering over view.box().
  template <map::MapView V>
  const StepTimes& run(const V& view) {
    times_ = {};
    auto t0 = Clock::now();
    assess_traversability(view, config_, layers_);
    auto t1 = Clock::now();
    times_.traversability_ms = ms(t0, t1);
    grow_obstacles(view, config_, layers_, edt_);
    t0 = Clock::now();
    times_.growing_ms = ms(t1, t0);
    build_cost_map(view, config_, layers_);
    t1 = Clock::now();
    times_.cost_map_ms = ms(t0, t1);
    detect_frontiers(view, layers_);
    t0 = Clock::now();
    times_.frontiers_ms = ms(t1, t0);
    clusters_ = clusterer_.cluster(layers_, config_);
    t1 = Clock::now();
    times_.clustering_ms = ms(t0, t1);
    return times_;
  }

  /// The next goal from the robot's cell with config.max_expansions, timed into
  /// times().goal_selection_ms. Needs run() first.
  GoalSelection select_goal(map::CellIndex robot,
                            GoalMethod method = GoalMethod::kAStarPerRepresentative) {
    const auto t0 = Clock::now();
    GoalSelection sel =
        method == GoalMethod::kAStarPerRepresentative
            ? select_goal_astar(planner_, layers_, robot, clusters_, config_.max_expansions)
            : select_goal_dijkstra(planner_, layers_, robot, clusters_, config_.max_expansions);
    times_.goal_selection_ms = ms(t0, Clock::now());
    return sel;
  }

  const TerrainConfig& config() const { return config_; }
  const TerrainLayers& layers() const { return layers_; }
  const std::vector<FrontierCluster>& clusters() const { return clusters_; }
  const StepTimes& times() const { return times_; }
  PathPlanner& planner() { return planner_; }

 private:
  using Clock = std::chrono::steady_clock;
  static double ms(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  }

  TerrainConfig config_;
  TerrainLayers layers_;
  DistanceTransform edt_;
  FrontierClusterer clusterer_;
  PathPlanner planner_;
  std::vector<FrontierCluster> clusters_;
  StepTimes times_;
};

}  // namespace burrow::terrain
