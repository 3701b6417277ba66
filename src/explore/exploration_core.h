#pragma once

// The decision-making half of the explorer, independent of the storage: the terrain processes
// over a view of the window, the paper's goal selection, the global memory (remembered frontiers,
// route graph) and the path follower. Explorer feeds it.

#include <chrono>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "burrow/control/path_follower.h"
#include "burrow/control/pose2.h"
#include "burrow/explore/border_frontiers.h"
#include "burrow/explore/config.h"
#include "burrow/explore/frontier_memory.h"
#include "burrow/explore/route_graph.h"
#include "burrow/explore/stats.h"
#include "burrow/map/geometry.h"
#include "burrow/map/storage.h"
#include "burrow/terrain/distance_transform.h"
#include "burrow/terrain/frontiers.h"
#include "burrow/terrain/layers.h"
#include "burrow/terrain/obstacles.h"
#include "burrow/terrain/planner.h"
#include "burrow/terrain/traversability.h"

namespace burrow::explore {

enum class DecisionKind {
  kWaiting,          ///< no map processed yet: nothing to decide on
  kKeep,             ///< the current path stays (not finished, T_exp not elapsed)
  kLocalGoal,        ///< the paper's rule: the cheapest reachable representative in the window
  kApproach,         ///< no local goal reachable: to the reachable cell nearest to one, so the
                     /// sensor can fill the gaps between (e.g. lidar rings on a distant floor)
  kTravel,           ///< no local goal: back along the route graph to a remembered frontier
  kNoReachableGoal,  ///< no frontier reachable anywhere: the mission is over
};

std::string_view decision_name(DecisionKind kind);

/// Why a decision was due. The first that holds names it, in this order.
enum class DecisionTrigger {
  kNone,      ///< none was due (kWaiting, kKeep)
  kFirst,     ///< the explorer's first decision
  kBlocked,   ///< the robot reported itself blocked: its path was dropped
  kPathDone,  ///< the path ended, and the map has changed since the last decision
  kArriving,  ///< nearest, tour: near a local goal the sensor has resolved (early_decision_m)
  kPeriod,    ///< T_exp (exploration_period_s) since the last decision
};

std::string_view trigger_name(DecisionTrigger trigger);
/// The trigger named `name` (first, blocked, path_done, arriving, period, none), or none.
std::optional<DecisionTrigger> parse_trigger(std::string_view name);

/// What the explorer does between decisions. decide() and command() act on it:
///
///   kWaiting   --process()-------------------------------------------------> kDriving
///   kDriving   --report_blocked(), backing up on----------------------------> kBackingUp
///   kBackingUp --backed up blocked_backup_m, or blocked again---------------> kDriving
///   kDriving   --decide(): no frontier reachable anywhere-------------------> kFinished
///
/// In kDriving, decide() chooses a goal when one is due (DecisionTrigger), by the strategy's
/// rule, and the follower drives its path; it keeps the path otherwise.
enum class ExplorerPhase {
  kWaiting,    ///< no terrain run yet: nothing to decide on
  kDriving,    ///< the path of the last decision is driven (none before the first)
  kBackingUp,  ///< blocked: backing away the way it came before it plans again
  kFinished,   ///< no frontier reachable anywhere: the mission is over
};

struct Decision {
  DecisionKind kind = DecisionKind::kWaiting;
  double time_s = 0.0;
  map::CellIndex start{};      ///< the cell planning started from
  map::Point2 goal{};          ///< local: the representative; travel: the remembered frontier
  map::CellIndex goal_cell{};  ///< its cell
  /// Local: the A* cost of the path (metres plus the cost map's penalties). Travel: the route
  /// length estimate (local cost to the route graph, graph distance, and the straight line from
  /// the anchor node to the frontier).
  double cost = 0.0;
  int cluster = -1;      ///< local: index into clusters() at decision time
  int frontier_id = -1;  ///< travel: RememberedFrontier::id
  /// Local goal found only after lifting the A* budget for representatives that hit it (beyond
  /// the paper: a representative in the window is not given up because of the budget alone).
  bool extended_budget = false;
  /// Travel: the target is the one of the path being driven, which goes on (not planned afresh).
  bool kept_path = false;
  /// Travel: no remembered frontier was reachable over the route graph's links; the route may
  /// use links cut at blocked spots (GlobalMemoryConfig::max_link_cuts).
  bool via_cut_links = false;
  /// Chosen only after what the explorer had given up on was forgotten
  /// (GlobalMemoryConfig::given_up_retries).
  bool after_retry = false;
  DecisionTrigger trigger = DecisionTrigger::kNone;

  friend bool operator==(const Decision&, const Decision&) = default;
};

/// What the explorer has learnt over a mission beyond the map, saved with an autosave so that a
/// resumed mission goes on where it stopped: the frontiers it left behind and the route graph
/// back to them, the spots it gave up on, the blocked spots it marked, its decisions so far, and
/// its counters. Not in it: the current path and goal (the resumed robot stands still and
/// decides afresh), the terrain layers (recomputed from the map at the first scan), timings.
struct ExplorerMemory {
  std::vector<RememberedFrontier> frontiers;
  int next_frontier_id = 0;
  RouteGraph::State route;
  std::vector<map::Point2> goal_visit_spots;
  std::vector<int> goal_visit_counts;
  std::vector<map::Point2> unreachable_spots;
  std::vector<int> unreachable_counts;
  std::vector<map::Point2> blocked_marks;
  /// Frontiers closed by the tour strategy (looked at often enough and still open).
  std::vector<map::Point2> closed_spots;
  std::vector<int> closed_counts;
  std::vector<Decision> goals;
  std::int64_t terrain_runs = 0;
  std::int64_t decisions = 0;
  std::int64_t local_budget_hits = 0;
  std::int64_t border_frontiers_dropped = 0;
  int given_up_retries = 0;  ///< used so far

  friend bool operator==(const ExplorerMemory&, const ExplorerMemory&) = default;
};

class ExplorationCore {
 public:
  /// Throws std::invalid_argument for an invalid config or a geometry whose resolution is not
  /// config.terrain.resolution.
  ExplorationCore(const ExplorerConfig& config, const map::MapGeometry& geometry);

  /// One terrain run over `view` (the robot window): traversability, growing, cost map, frontier
  /// detection (frontiers only in interior(), see border_frontiers.h) and clustering; then the
  /// global memory is brought up to date with the robot at `robot`. `base_height` is the
  /// robot's base (ground contact) height in the map frame when known: the next decide() then
  /// starts planning only from cells whose height is consistent with it (start_max_slope).
  template <map::MapView V>
  void process(const V& view, const control::Pose2& robot, double time_s,
               std::optional<double> base_height = std::nullopt);

  /// Re-checks the remembered frontiers outside the window against the map: one none of whose
  /// cells has an unknown 4-neighbour any more (mapped from afar, e.g. by a long-range sensor) is
  /// no longer a frontier and is forgotten. is_known(c) asks the map. Returns how many.
  /// `changed` bounds the cells that may have become known since the previous call (the cells
  /// the last cloud wrote; by default, anywhere). Only a frontier that has left the window since
  /// the previous call, or one whose cells' 4-neighbours meet `changed`, can have closed since;
  /// the others are not looked at, so a long mission's pile of frontiers far behind costs a
  /// bounding box each instead of map lookups.
  template <class IsKnown>
  std::size_t forget_closed_frontiers(IsKnown&& is_known, const map::CellBox& changed = kAnywhere) {
    const double since = forget_checked_until_s_;
    forget_checked_until_s_ = last_run_time_s_;
    return memory_.remove_if([&](const RememberedFrontier& f) {
      if (f.live) return false;
      if (f.last_seen_s < since) {  // checked before, still open then
        map::CellBox near{{f.cells.front().i - 1, f.cells.front().j - 1},
                          {f.cells.front().i + 2, f.cells.front().j + 2}};
        for (const map::CellIndex c : f.cells) {
          near = near.united({{c.i - 1, c.j - 1}, {c.i + 2, c.j + 2}});
        }
        if (near.intersected(changed).empty()) return false;
      }
      for (const map::CellIndex c : f.cells) {
        if (!is_known(map::CellIndex{c.i - 1, c.j}) || !is_known(map::CellIndex{c.i + 1, c.j}) ||
            !is_known(map::CellIndex{c.i, c.j - 1}) || !is_known(map::CellIndex{c.i, c.j + 1})) {
          return false;
        }
      }
      return true;
    });
  }

  /// Chooses a new goal when one is due: no goal yet, the path finished (and the map has changed
  /// since the last decision), or T_exp elapsed since the last decision.
  Decision decide(const control::Pose2& robot, double time_s);

  /// The path follower's command (zero once the mission is over or without a path).
  control::Twist command(const control::Pose2& robot);

  /// The robot could not drive on (the map showed the ground ahead passable, the world did not:
  /// localization drift near a wall, a step the sensor under-estimated). A disc just ahead of the
  /// robot's centre, `forward` or backward along its heading (blocked_mark_radius_m, its near edge
  /// one cell from the centre), is untraversable for the robot's centre from the next terrain
  /// run on, route-graph links through it are cut, and the current path is dropped so that the
  /// next decide() plans afresh. Blocked driving forward, the robot first backs up
  /// blocked_backup_m (command() drives it back, decide() waits); blocked driving in reverse
  /// along a path (FollowerConfig::two_way), it drives forward as far; blocked backing up, it
  /// stops backing up.
  void report_blocked(const control::Pose2& robot, bool forward = true);
  /// Spots marked by report_blocked, in the map frame.
  const std::vector<map::Point2>& blocked_marks() const { return blocked_marks_; }

  ExplorerMemory memory_state() const;
  /// Continues from a saved memory_state() (of a core with the same configuration). Throws
  /// std::invalid_argument, leaving this core as it was, for a state no mission can reach (see
  /// RouteGraph::restore, FrontierMemory::restore, SpotList::restore; anchors must be route
  /// nodes; counters non-negative).
  void restore_memory(ExplorerMemory memory);

  /// Wall times of the map update, for timings().
  void record_map_update(double window_update_ms, double insert_ms) {
    timings_.window_update.add(window_update_ms);
    timings_.insert.add(insert_ms);
  }

  ExplorerPhase phase() const { return phase_; }
  bool finished() const { return phase_ == ExplorerPhase::kFinished; }
  /// Backing up after a blocked report (see report_blocked).
  bool backing_up() const { return phase_ == ExplorerPhase::kBackingUp; }
  const ExplorerConfig& config() const { return config_; }
  const map::MapGeometry& geometry() const { return geometry_; }
  const terrain::TerrainLayers& layers() const { return layers_; }
  const std::vector<terrain::FrontierCluster>& clusters() const { return clusters_; }
  const control::PathFollower& follower() const { return follower_; }
  /// The waypoints being followed (map frame).
  const std::vector<map::Point2>& path() const { return follower_.path(); }
  /// Every decision that chose a goal or ended the mission, in order.
  const std::vector<Decision>& goals() const { return goals_; }
  std::int64_t decision_count() const { return decisions_; }
  std::int64_t terrain_runs() const { return runs_; }
  /// Representatives that could not be reached within the A* budget, summed over decisions
  /// (of those searched: the search stops at the cheapest one reached, see choose_local).
  std::int64_t local_budget_hits() const { return local_budget_hits_; }
  /// The part of the window whose layers equal those of a run over the whole map: frontiers,
  /// goals and the memory's "seen" area are restricted to it.
  const map::CellBox& interior() const { return interior_; }
  /// Frontier cells dropped in the unreliable border ring, summed over runs.
  std::int64_t border_frontiers_dropped() const { return border_dropped_; }
  /// How many times what was given up has been forgotten (GlobalMemoryConfig::given_up_retries).
  int given_up_retries() const { return retries_used_; }
  const FrontierMemory& memory() const { return memory_; }
  const RouteGraph& route_graph() const { return route_; }
  /// Spots proved unreachable (remembered frontiers not reachable from their anchor).
  const SpotList& unreachable_spots() const { return unreachable_; }
  /// Where completed paths to local goals ended; clusters near a spot with max_goal_visits visits
  /// are no longer goals.
  const SpotList& goal_visits() const { return visits_; }
  bool excluded_as_goal(map::Point2 p) const;
  /// Frontiers the tour strategy closed: the sensor looked at them from within range often
  /// enough (TourConfig) and they stayed open.
  const SpotList& closed_spots() const { return closed_; }
  /// The stops of the last tour, in the order of visit (frontier positions; tour strategy).
  const std::vector<map::Point2>& tour_stops() const { return tour_.stops; }
  /// Whether a remembered frontier may be travelled to: it has a route anchor and at least
  /// memory.travel_min_cells cells.
  bool travel_candidate(const RememberedFrontier& f) const;
  /// Whether planning may start from cell c (see ExplorerConfig::start_max_slope): false for a
  /// known cell near the robot of the last process() whose height is too far from its base.
  bool start_allowed(map::CellIndex c) const;
  const StepTimings& timings() const { return timings_; }

 private:
  static constexpr map::CellBox kAnywhere{{-(1 << 30), -(1 << 30)}, {1 << 30, 1 << 30}};

  double stamp() const { return timing_stamp_ms(config_.timing_clock); }

  void after_run(const control::Pose2& robot, double time_s);
  template <map::MapView V>
  void mark_start_cells(const V& view, const control::Pose2& robot, double base_height);
  /// Makes the known cells within blocked_mark_radius_m of blocked_marks_ untraversable in the
  /// grown layer (the robot centre's free space), before the cost map and frontiers.
  void apply_blocked_marks();
  /// What a decision starts from: where the robot is and plans from, and what its last path says.
  struct DecisionContext {
    std::optional<map::CellIndex> start;  ///< the planning start near the robot, if any
    control::Pose2 robot{};
    std::optional<map::CellIndex> robot_cell;
    bool continuing = false;     ///< a travel's path is still being driven (not blocked)
    bool under_way = false;      ///< a path to a local goal or a travel is still being driven
    int arrived_at_target = -1;  ///< the frontier a travel ended at, until proved (once)
  };
  /// The strategy's rule (config_.strategy); `first_try`: before what was given up was
  /// forgotten (a path under way may then go on).
  bool choose_goal(DecisionContext& ctx, bool first_try, Decision& d);
  /// The paper's rule: a local goal, else an approach, else a travel over the route graph;
  /// `continuing_travel`: a travel under way may keep its path.
  bool choose_paper(DecisionContext& ctx, bool continuing_travel, Decision& d);
  /// `continuing`: a travel path is being driven; a best goal at its target keeps that path.
  bool choose_local(map::CellIndex start, std::optional<map::CellIndex> robot_cell,
                    const control::Pose2& robot, bool continuing, Decision& d);
  /// Fills `d` as the travel going on (kept_path) when `target` is the frontier being travelled
  /// to (within the merge distance); false otherwise.
  bool keep_travel(map::Point2 target, double cost, Decision& d) const;
  /// A planner's cell path as waypoints (simplify_path), without the robot's own cell first.
  std::vector<map::Point2> waypoints_of(std::span<const map::CellIndex> cells,
                                        std::optional<map::CellIndex> robot_cell) const;
  /// The waypoints from where the robot joins them (join_path).
  std::vector<map::Point2> join(std::vector<map::Point2> waypoints, map::Point2 robot) const;
  bool choose_approach(map::CellIndex start, std::optional<map::CellIndex> robot_cell,
                       const control::Pose2& robot, Decision& d);
  /// The best approach cell for one of `reps` (target < 0: none); leaves the planner's search
  /// ready for path_to(cell).
  struct ApproachChoice {
    int target = -1;  ///< index into reps
    map::CellIndex cell;
    double score = std::numeric_limits<double>::infinity();
  };
  ApproachChoice best_approach(map::CellIndex start, const control::Pose2& robot,
                               const std::vector<map::Point2>& reps);
  /// `continuing`: a travel path is being driven; choosing its target again keeps that path.
  bool choose_travel(std::optional<map::CellIndex> start, const control::Pose2& robot,
                     std::optional<map::CellIndex> robot_cell, bool continuing, Decision& d);
  /// Forgets what was given up (GlobalMemoryConfig::given_up_retries) when there is a retry left
  /// and frontiers remain to retry; returns whether it did.
  bool forget_given_up();

  /// The nearest and tour strategies (exploration_strategies.cc). A candidate is an open
  /// remembered frontier (in the window or not) with its cost from the robot: through the window
  /// when a window search reaches it, else over the route graph.
  struct PricedFrontier {
    const RememberedFrontier* frontier = nullptr;
    double cost = std::numeric_limits<double>::infinity();
    bool through_window = false;  ///< cost is the window search's: drive the planner's path
  };
  /// Costs from the robot: one search over the window to the route graph's entry nodes (and to
  /// `targets`), then one over the route graph from those nodes.
  struct RoutePricing {
    std::vector<int> sources;  ///< entry nodes
    std::vector<double> source_cost;
    RouteGraph::ShortestPaths route;
    std::vector<double> local_cost;  ///< per route node: window cost to its entry cell
    std::vector<map::CellIndex> local_cell;
    std::vector<double> target_costs;  ///< window cost per target (+inf: not reached)
  };
  RoutePricing price_route(std::optional<map::CellIndex> start, const control::Pose2& robot,
                           std::span<const map::CellIndex> targets);
  struct Pricing {
    std::vector<PricedFrontier> candidates;  ///< finite cost only, in frontier id order
    RoutePricing route;
  };
  /// Prices every open frontier with one search over the window and one over the route graph;
  /// the live frontiers no window search reaches go to unreachable_live_.
  Pricing price_frontiers(std::optional<map::CellIndex> start, const control::Pose2& robot);
  bool open_frontier(const RememberedFrontier& f) const;
  /// Whether a live frontier open as a goal lies within the merge distance of `spot`.
  bool open_frontier_near(map::Point2 spot) const;
  /// Drives to `c`: the planner's path (a local goal) or the route (a travel).
  void drive_to(const PricedFrontier& c, const Pricing& pricing, const control::Pose2& robot,
                std::optional<map::CellIndex> robot_cell, Decision& d);
  /// The waypoints to frontier `f`'s anchor: the window part on the planner's path (the last
  /// price_route search) to the last route node the robot can reach through the window, then
  /// node to node.
  /// The index in `route` of its last node the window search reached (route.size(): none):
  /// where a travel leaves the planner's path for the route graph.
  static std::size_t last_window_node(std::span<const int> route, const RoutePricing& pricing);
  std::vector<map::Point2> route_waypoints(const RememberedFrontier& f, const RoutePricing& pricing,
                                           const control::Pose2& robot,
                                           std::optional<map::CellIndex> robot_cell);
  bool choose_nearest(std::optional<map::CellIndex> start, const control::Pose2& robot,
                      std::optional<map::CellIndex> robot_cell, bool continuing, Decision& d);
  bool choose_tour(std::optional<map::CellIndex> start, const control::Pose2& robot,
                   std::optional<map::CellIndex> robot_cell, bool continuing, Decision& d);
  /// Tour (TourConfig::price_turns): the turn before the first leg to `c`, in metres at top
  /// speed. Reads the planner's last search (price_route's).
  double turn_cost(const PricedFrontier& c, const RoutePricing& pricing,
                   const control::Pose2& robot) const;
  /// The strategies' common end: the target arrived at and still unreachable is given up; the
  /// chosen candidate (or, without one, an approach) is driven to.
  bool choose_strategy(std::optional<map::CellIndex> start, const control::Pose2& robot,
                       std::optional<map::CellIndex> robot_cell, bool continuing,
                       int arrived_at_target, Decision& d);
  /// Gives up the live frontiers within the merge distance of `spot` that no window search from
  /// `start` reaches (all of them without a start); returns how many.
  int give_up_unreached_near(map::Point2 spot, std::optional<map::CellIndex> start);
  /// Tour: follows the progress towards the goal just chosen (TourState::watches); false when it
  /// has been chosen for progress_timeout_s without getting closer
  /// (TourConfig::progress_timeout_s).
  bool watch_progress(const control::Pose2& robot, const Decision& d);
  /// Tour: counts this run's looks at the live frontiers and closes those looked at enough.
  void count_looks(const control::Pose2& robot);
  /// Whether the sensor at `from` had a clear view of `to` over the map (see count_looks).
  bool in_sight(map::Point2 from, map::Point2 to) const;

  ExplorerConfig config_;
  map::MapGeometry geometry_;
  std::int32_t start_radius_cells_;
  std::int32_t snap_radius_cells_;
  std::int32_t border_margin_;
  map::CellBox interior_{};

  terrain::TerrainLayers layers_;
  terrain::DistanceTransform edt_;
  terrain::PathPlanner planner_;
  terrain::FrontierClusterer clusterer_;
  std::vector<terrain::FrontierCluster> clusters_;
  control::PathFollower follower_;

  FrontierMemory memory_;
  RouteGraph route_;
  SpotList visits_;
  SpotList unreachable_;
  SpotList closed_;
  /// What the tour strategy keeps between decisions.
  struct TourState {
    /// Per live frontier id, the looks at it and its size when they began.
    struct Looks {
      int count = 0;
      std::size_t size = 0;
    };
    std::vector<std::pair<int, Looks>> looks;  ///< by frontier id, ascending
    std::optional<map::Point2> last_look_at;   ///< where the robot stood at the last counted look
    std::vector<map::Point2> stops;            ///< the last tour's, in the order of visit
    /// The goals watched for progress (TourConfig::progress_timeout_s), one per goal chosen
    /// within the timeout (two goals chosen by turns are both watched): where it is, the best
    /// cost and straight-line distance from the robot so far, when either last fell, and when
    /// it was last chosen.
    struct ProgressWatch {
      map::Point2 goal{};
      double best_cost = 0.0;
      double best_distance = 0.0;
      double since_s = 0.0;
      double chosen_s = 0.0;
    };
    std::vector<ProgressWatch> watches;
  };
  TourState tour_;
  /// Nearest, tour: a travel target approached because no window search reached it from its
  /// anchor; the next decision gives up the live frontiers near it that still none reaches.
  std::optional<map::Point2> approach_proof_;
  /// Nearest, tour (ExplorerConfig::early_decision_m): a goal chosen again by the decision made
  /// as the robot arrived, whose path is then driven to the end.
  std::optional<map::Point2> held_goal_;
  /// What the nearest strategy keeps between decisions: the goal being driven to (a frontier
  /// id), its best cost so far and when that last improved (explore_lite's blacklist).
  struct NearestState {
    int goal = -1;
    double best_cost = 0.0;
    double progress_s = 0.0;
  };
  NearestState nearest_;

  /// forget_closed_frontiers: the time of the run before its previous call (every frontier seen
  /// live since then has not been checked), and the time of the latest run.
  double forget_checked_until_s_ = -std::numeric_limits<double>::infinity();
  double last_run_time_s_ = -std::numeric_limits<double>::infinity();
  ExplorerPhase phase_ = ExplorerPhase::kWaiting;
  std::int64_t runs_ = 0;
  std::int64_t decisions_ = 0;
  std::int64_t runs_at_decision_ = -1;
  double last_decision_s_ = 0.0;
  DecisionKind mode_ = DecisionKind::kWaiting;  ///< what the current path is for
  map::Point2 goal_position_{};
  int travel_target_ = -1;
  map::Point2 travel_target_position_{};
  /// Representatives of this decision's clusters that no local search reached.
  std::vector<map::Point2> unreachable_live_;
  std::int64_t local_budget_hits_ = 0;
  std::int64_t border_dropped_ = 0;
  int retries_used_ = 0;
  std::vector<Decision> goals_;
  StepTimings timings_;
  std::vector<map::Point2> blocked_marks_;
  bool replan_ = false;  ///< report_blocked: the next decide() plans whatever else holds
  map::Point2 backup_from_{};
  double backup_sign_ = -1.0;  ///< the direction backing up drives in: -1 back, +1 forward
  /// Cells around the robot of the last process() that planning may not start from: 1 in
  /// start_refused_ (row-major over start_box_).
  map::CellBox start_box_{};
  std::vector<std::uint8_t> start_refused_;
};

template <map::MapView V>
void ExplorationCore::mark_start_cells(const V& view, const control::Pose2& robot,
                                       double base_height) {
  const std::optional<map::CellIndex> rc = geometry_.try_index_of(robot.x, robot.y);
  start_refused_.clear();
  start_box_ = {};
  if (!rc) return;
  start_box_ = map::CellBox::around(*rc, start_radius_cells_).intersected(view.box());
  if (start_box_.empty()) return;
  const std::int32_t n = start_box_.max.j - start_box_.min.j;
  start_refused_.assign(
      static_cast<std::size_t>(start_box_.max.i - start_box_.min.i) * static_cast<std::size_t>(n),
      0);
  std::vector<float> h(static_cast<std::size_t>(n));
  std::vector<std::uint8_t> known(static_cast<std::size_t>(n));
  const double g = config_.terrain.g_max;
  const double slope = config_.start_max_slope;
  std::size_t k = 0;
  for (std::int32_t i = start_box_.min.i; i < start_box_.max.i; ++i) {
    view.read_row(i, start_box_.min.j, n, h.data(), known.data());
    for (std::int32_t t = 0; t < n; ++t, ++k) {
      if (!known[static_cast<std::size_t>(t)]) continue;
      const map::Point2 p = geometry_.centre_of(map::CellIndex{i, start_box_.min.j + t});
      const double d = std::hypot(p.x - robot.x, p.y - robot.y);
      if (std::abs(double{h[static_cast<std::size_t>(t)]} - base_height) > g + slope * d) {
        start_refused_[k] = 1;
      }
    }
  }
}

template <map::MapView V>
void ExplorationCore::process(const V& view, const control::Pose2& robot, double time_s,
                              std::optional<double> base_height) {
  const terrain::TerrainConfig& tc = config_.terrain;
  double t0 = stamp();
  terrain::assess_traversability(view, tc, layers_);
  double t1 = stamp();
  timings_.traversability.add(t1 - t0);
  terrain::grow_obstacles(view, tc, layers_, edt_);
  apply_blocked_marks();
  t0 = stamp();
  timings_.growing.add(t0 - t1);
  terrain::build_cost_map(view, tc, layers_);
  t1 = stamp();
  timings_.cost_map.add(t1 - t0);
  terrain::detect_frontiers(view, layers_);
  interior_ = interior_of(layers_.box, border_margin_);
  border_dropped_ += static_cast<std::int64_t>(drop_frontiers_outside(layers_, interior_));
  t0 = stamp();
  timings_.frontiers.add(t0 - t1);
  clusters_ = clusterer_.cluster(layers_, tc);
  t1 = stamp();
  timings_.clustering.add(t1 - t0);
  ++runs_;
  if (phase_ == ExplorerPhase::kWaiting) phase_ = ExplorerPhase::kDriving;
  if (base_height) {
    mark_start_cells(view, robot, *base_height);
  } else {
    start_refused_.clear();
    start_box_ = {};
  }
  after_run(robot, time_s);
  timings_.memory.add(stamp() - t1);
}

}  // namespace burrow::explore
