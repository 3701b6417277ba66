#pragma once

#include <optional>
#include <string_view>

#include "burrow/control/path_follower.h"
#include "burrow/explore/stats.h"
#include "burrow/map/fusion.h"
#include "burrow/map/storage.h"
#include "burrow/mapping/elevation_mapper.h"
#include "burrow/sensor/cloud_to_measurements.h"
#include "burrow/sensor/noise_model.h"
#include "burrow/sensor/pose_guard.h"
#include "burrow/terrain/config.h"

namespace burrow::explore {

/// Beyond the paper: what the explorer remembers outside its window so that a mission ends only
/// when no frontier is reachable anywhere, not merely within the local planning horizon.
struct GlobalMemoryConfig {
  /// false: the paper's explorer alone (local goals only; the mission ends as soon as no
  /// representative in the window is reachable within the budget).
  bool enabled = true;
  /// Route graph: a node is laid on the driven trajectory whenever the robot is this far from the
  /// node it is attached to (or the straight line back to it stops being passable).
  double route_node_spacing_m = 1.5;
  /// A new node is also linked to every node within this distance whose straight line to it lies
  /// on known cells that are traversable after growing (junctions, loops).
  double route_link_radius_m = 3.0;
  /// Where the map shows a wall under the robot (drift), no node is laid within this distance of
  /// the attached node (at most route_node_spacing_m). 0 turns the rule off: a node a scan there,
  /// at the last position the attached node was in sight from.
  double route_min_node_separation_m = 0.75;
  /// A route node whose cell is not a planning node (unknown, or inside grown obstacles) is
  /// reached through the nearest node cell within this distance.
  double node_snap_radius_m = 0.5;
  /// A frontier cluster seen again within this distance of a remembered one continues it (keeps
  /// its identity and best anchor).
  double frontier_merge_distance_m = 1.0;
  /// A remembered frontier that could not be reached from its anchor is "proved unreachable":
  /// remembered frontiers within this distance of it are no longer travelled to.
  double unreachable_radius_m = 1.0;
  /// When no remembered frontier is reachable over the route graph, the links cut at blocked
  /// spots are tried too, each at its length plus this much per time it was cut; a link cut
  /// max_link_cuts times is given up for good (1: cut links are never tried again).
  double cut_link_penalty_m = 50.0;
  int max_link_cuts = 3;
  /// When no frontier is reachable while some remain remembered, what the explorer gave up on is
  /// forgotten and it decides again: the spots proved unreachable, the goal visits, the blocked
  /// marks, and the cut links' counts (back to one cut each). Each was a judgement on the map of
  /// its moment, and drift moves the map under it: a blocked spot or an unreachable proof left
  /// where the map has since shifted closes a passage for good, and with it every frontier
  /// beyond. This many times per mission (0: the mission ends at the first such decision). The
  /// robot's earlier path is unchanged, so coverage can only grow; what it gave up is given up
  /// again the same way (max_goal_visits, max_link_cuts), so the mission still ends.
  int given_up_retries = 1;
  /// Remembered frontiers of fewer cells than this are not travelled to over the route graph,
  /// and do not keep the mission going (1: every one is). In the window every cluster is still a
  /// local goal or an approach
  /// (DecisionRules.RememberedFrontiersBelowTheTravelMinimumAreNotTravelledTo,
  /// tests/explore/explorer_rules_test.cc). A lidar sprinkles single returns over floor it sees
  /// from afar, and a mission can spend its last hours crossing the map for them. But a gap of a
  /// cell or two can be all the map shows of a tunnel's far end, and the tunnel is then never
  /// entered; hence the default (see docs/exploration.md, section 'The rules').
  int travel_min_cells = 1;
};

/// How the explorer chooses its next goal (docs/exploration-strategies.md). Every strategy runs
/// on the same terrain layers, frontier memory, route graph and path follower.
enum class Strategy {
  /// The paper's rule, kept for reproduction: the cheapest A* goal in the window; beyond the
  /// paper, an approach to an unreachable one, else the nearest remembered frontier over the
  /// route graph.
  kPaper,
  /// An explore_lite-style baseline: the frontier (in the window or remembered) with the best
  /// score potential_scale x distance - gain_scale x size; a goal the robot makes no progress
  /// towards for progress_timeout_s is blacklisted.
  kNearest,
  /// Every open frontier is a stop of an open travelling-salesman tour from the robot over the
  /// route distances; the robot drives to the tour's first stop. A frontier the sensor has
  /// looked at from within range often enough without it becoming known is closed.
  kTour,
};

std::string_view strategy_name(Strategy s);
/// The strategy named `name` (paper, nearest, tour), or none.
std::optional<Strategy> parse_strategy(std::string_view name);

/// The `nearest` strategy's score and blacklist (explore_lite's parameters and defaults).
struct NearestConfig {
  double potential_scale = 3.0;  ///< per metre of route distance
  double gain_scale = 1.0;       ///< per metre of frontier (cells x resolution)
  /// A goal whose route distance has not shrunk by progress_min_m for this long is blacklisted.
  double progress_timeout_s = 30.0;
  double progress_min_m = 0.5;
};

/// The `tour` strategy.
struct TourConfig {
  /// The tour is laid over at most this many frontiers, the nearest by route distance (each
  /// costs one Dijkstra over the route graph per decision); the others wait for a later tour.
  int max_stops = 24;
  /// Frontier closing: a scan taken with a frontier's representative between min_range_m and
  /// max_range_m of the robot, within half the field of view of its heading and in clear sight
  /// (every cell between beyond min_range_m known traversable ground) is a look at it,
  /// counted once per look_spacing_m the robot drives. After close_after_looks looks with the
  /// frontier still open, it is closed: no goal, no reason to go on. The range starts beyond the
  /// disc the sensor never sees (the floor right around a lidar), and ends well inside the
  /// sensor's range: a frontier at the edge of what the sensor reaches moves on as the robot
  /// comes nearer, but would be closed by looks from where it is out of reach. 0 looks: no
  /// closing.
  double min_range_m = 1.0;
  double max_range_m = 4.0;
  double field_of_view_rad = 6.2831853071795862;
  double look_spacing_m = 0.25;
  int close_after_looks = 16;
  /// A goal (the frontiers within the memory's merge distance of it, whatever their ids) whose
  /// cost from the robot and straight-line distance from it have both not fallen by
  /// progress_min_m for progress_timeout_s is given up: a route estimate that ignores a wall
  /// and the window's path round it can otherwise send the robot to and fro between them for
  /// ever (ExplorerStrategies.TourGivesUpAGoalItMakesNoProgressTowards). Either measure alone
  /// stalls on a legitimate path: the cost rises where a route estimate becomes a window path,
  /// the distance stays put round a bend.
  double progress_timeout_s = 60.0;
  double progress_min_m = 0.5;
  /// The first leg of the tour, from the robot, is priced in time as metres at top speed: its
  /// cost plus the turn the robot makes before it sets off along the path (the heading change
  /// to the path's direction 1 m out, over the follower's yaw-rate limit, times its top speed)
  /// and, when that turn is one on the spot (above turn_in_place_angle_rad), the braking and
  /// the speeding up again (2 x slow_down_distance_m). A goal ahead then wins over one as far
  /// behind the robot: turning round costs a wheeled robot about 4 m of driving
  /// (ExplorerStrategies.TourPricesTheTurnBeforeTheFirstLeg). false (the default): distance
  /// alone.
  bool price_turns = false;
};

struct ExplorerConfig {
  Strategy strategy = Strategy::kPaper;
  NearestConfig nearest;
  TourConfig tour;
  /// The terrain processes and the planner: resolution (must be the map's), g_max, robot radius,
  /// cost map, cluster size and the A* budget per representative (the paper's 20 000).
  terrain::TerrainConfig terrain;
  /// The robot-centric window the processes run on; storages built by the explorer use it.
  map::WindowConfig window;
  /// Cloud -> per-cell measurements.
  sensor::NoiseModel noise;
  /// How they are fused: default the paper's update alone (missions turn the conflict rule on).
  map::FusionConfig fusion;
  sensor::SurfaceFilterConfig surface_filter;
  /// Poses the map refuses to integrate a cloud from (non-finite, not rigid, too far, jumping,
  /// going back in time); see sensor::PoseGuard.
  sensor::PoseGuardConfig pose_guard;
  /// T_exp: a new goal is chosen after this long even when the path is not finished.
  double exploration_period_s = 8.0;
  /// The clock of timings() (see TimingClock): wall time for missions, the thread's CPU time for
  /// benchmarks on shared machines.
  TimingClock timing_clock = TimingClock::kWall;
  control::FollowerConfig follower;
  GlobalMemoryConfig memory;
  /// The robot's own cell may be unknown (under the robot the sensor sees nothing) or inside the
  /// grown obstacles; planning then starts from the nearest node cell within this distance.
  double start_search_radius_m = 1.0;
  /// ... but only from a cell whose height lies within g_max plus this slope times its distance
  /// of the robot's base height (when the explorer knows it). Right around the robot a level lidar
  /// sees no floor, only the foot of a wall next to it: those wall cells, seen from a metre away,
  /// form a small plateau half a metre or more above the floor with no known neighbour to show the
  /// step, so they pass as traversable, and planning from them sends the robot into the wall.
  /// 0.35 is a 19 degree grade, above what mine ramps have (the built-in network: up to 8 %).
  double start_max_slope = 0.35;
  /// A frontier the robot reached but could not clear (it stays a frontier, e.g. a cell the
  /// sensor cannot see from where the robot stands) would be chosen again and again. After this
  /// many completed paths to goals within goal_visit_radius_m of a spot, clusters there are no
  /// longer goals.
  int max_goal_visits = 3;
  double goal_visit_radius_m = 0.5;
  /// A path to a local goal (or an approach) that ended with the robot blocked counts as a visit
  /// of its goal too: a goal it is blocked on the way to max_goal_visits times is given up. So
  /// does a travel, for the remembered frontier it was travelling to.
  bool count_blocked_as_visit = true;
  /// The A* cell path is reduced to the cells where it bends (Douglas-Peucker within this
  /// distance, shortcuts only over known traversable cells); 0 keeps every cell.
  double path_simplify_tolerance_m = 0.04;
  /// Beyond the paper (0: its polylines): the path's corners are rounded (round_corners, up to
  /// this far from each corner, corner_rounds times) where the cut stays on planning nodes: a
  /// sharp bend is a stop and a turn on the spot for the follower, small ones are passed at speed
  /// (PathFollower.ARoundedCornerIsDrivenWithoutTheStopOfASharpOne).
  double corner_cut_m = 0.0;
  int corner_rounds = 2;
  /// Beyond the paper (0: off; the paper's strategy ignores it): once the path to a local goal has
  /// less than this left and no open frontier lies within the merge distance of the goal any more
  /// (the sensor has seen what lay beyond it), the goal counts as reached and the next one is
  /// chosen. The follower then runs on into the next path instead of braking to a stop at the
  /// goal and turning on the spot: a stop at every goal is a fifth of a lidar robot's mission time.
  /// A goal whose frontier is still open is driven to the end: left early, it is come back for.
  /// When the decision chooses the goal again, its path is driven to the end
  /// (ExplorerStrategies.ALocalGoalIsLeftBeforeTheRobotStopsAtIt).
  double early_decision_m = 0.0;
  /// A robot that reports itself blocked (report_blocked) could not move its centre on: a disc of
  /// this radius just ahead of its centre (its near edge one cell ahead) becomes untraversable for
  /// planning from then on.
  double blocked_mark_radius_m = 0.25;
  /// Blocked driving forward (or in reverse, FollowerConfig::two_way), the robot first backs
  /// straight away this far (at this speed) the way it came, then plans afresh (0: no backing up,
  /// it plans from where it stands). Where the map and the world disagree by a few centimetres
  /// (drift), a robot that plans from where it stands against the obstacle leaves the same way
  /// every time and is blocked at one spot again and again
  /// (DecisionRules.BlockedRobotMarksTheSpotAheadAndReplansAroundIt,
  /// tests/explore/explorer_rules_test.cc).
  double blocked_backup_m = 0.4;
  double blocked_backup_speed_mps = 0.2;
  /// Approach (with the global memory on): when no representative in the window is reachable,
  /// drive to the reachable cell, within approach_radius_m of one, that gets the robot at least
  /// approach_min_gain_m closer to it; a representative approached max_goal_visits times is no
  /// longer a goal. A representative no cell within approach_radius_m serves takes cells within
  /// approach_wide_radius_m (0, or not above approach_radius_m: none): a passage whose frontiers
  /// lie deep inside it, seen only from afar and closed in the map by far returns, is then driven
  /// up to and seen from near. A single wide radius instead would take cheaper cells on the
  /// robot's side of an obstacle where a near cell exists
  /// (DecisionRules.TheApproachRadiusBoundsHowFarFromAFrontierAnApproachMayEnd and
  /// DecisionRules.TheWideApproachRadiusServesOnlyRepresentativesTheRadiusDoesNot,
  /// tests/explore/explorer_rules_test.cc; see docs/exploration.md, section 'The rules').
  double approach_radius_m = 2.5;
  double approach_wide_radius_m = 10.0;
  double approach_min_gain_m = 1.0;
};

/// The mapping half of `config` (resolution, window, noise, surface filter, fusion, pose guard,
/// clock) as the explorer's mapping::ElevationMapper runs it.
mapping::MapperConfig mapper_config(const ExplorerConfig& config);

/// Throws std::invalid_argument naming the field when a value is out of range (and validates the
/// terrain and follower configs).
void validate(const ExplorerConfig& config);

}  // namespace burrow::explore
