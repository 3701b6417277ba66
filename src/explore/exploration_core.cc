#include "burrow/explore/exploration_core.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "burrow/explore/layer_queries.h"

namespace burrow::explore {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

const ExplorerConfig& validated(const ExplorerConfig& c) {
  validate(c);
  return c;
}

}  // namespace

std::string_view decision_name(DecisionKind kind) {
  switch (kind) {
    case DecisionKind::kWaiting:
      return "waiting";
    case DecisionKind::kKeep:
      return "keep";
    case DecisionKind::kLocalGoal:
      return "local_goal";
    case DecisionKind::kApproach:
      return "approach";
    case DecisionKind::kTravel:
      return "travel";
    case DecisionKind::kNoReachableGoal:
      return "no_reachable_goal";
  }
  return "unknown";
}

std::string_view trigger_name(DecisionTrigger trigger) {
  switch (trigger) {
    case DecisionTrigger::kNone:
      return "none";
    case DecisionTrigger::kFirst:
      return "first";
    case DecisionTrigger::kBlocked:
      return "blocked";
    case DecisionTrigger::kPathDone:
      return "path_done";
    case DecisionTrigger::kArriving:
      return "arriving";
    case DecisionTrigger::kPeriod:
      return "period";
  }
  return "unknown";
}

std::optional<DecisionTrigger> parse_trigger(std::string_view name) {
  for (const DecisionTrigger t :
       {DecisionTrigger::kNone, DecisionTrigger::kFirst, DecisionTrigger::kBlocked,
        DecisionTrigger::kPathDone, DecisionTrigger::kArriving, DecisionTrigger::kPeriod}) {
    if (trigger_name(t) == name) return t;
  }
  return std::nullopt;
}

ExplorationCore::ExplorationCore(const ExplorerConfig& config, const map::MapGeometry& geometry)
    : config_(validated(config)),
      geometry_(geometry),
      start_radius_cells_(geometry.cells_for(config.start_search_radius_m)),
      snap_radius_cells_(geometry.cells_for(config.memory.node_snap_radius_m)),
      border_margin_(unreliable_border_cells(config.terrain)),
      planner_(config.terrain),
      follower_(config.follower),
      memory_(config.memory.frontier_merge_distance_m),
      route_(RouteGraphConfig{config.memory.route_node_spacing_m, config.memory.route_link_radius_m,
                              config.memory.route_min_node_separation_m}),
      visits_(config.goal_visit_radius_m),
      unreachable_(config.memory.unreachable_radius_m),
      closed_(config.goal_visit_radius_m) {
  if (std::fabs(geometry.resolution() - config.terrain.resolution) >
      1e-12 * config.terrain.resolution) {
    throw std::invalid_argument(
        "ExplorationCore: the map's resolution (" + std::to_string(geometry.resolution()) +
        ") differs from terrain.resolution (" + std::to_string(config.terrain.resolution) + ")");
  }
}

ExplorerMemory ExplorationCore::memory_state() const {
  ExplorerMemory m;
  m.frontiers = memory_.frontiers();
  m.next_frontier_id = memory_.next_id();
  m.route = route_.state();
  m.goal_visit_spots.assign(visits_.spots().begin(), visits_.spots().end());
  m.goal_visit_counts.assign(visits_.counts().begin(), visits_.counts().end());
  m.unreachable_spots.assign(unreachable_.spots().begin(), unreachable_.spots().end());
  m.unreachable_counts.assign(unreachable_.counts().begin(), unreachable_.counts().end());
  m.blocked_marks = blocked_marks_;
  m.closed_spots.assign(closed_.spots().begin(), closed_.spots().end());
  m.closed_counts.assign(closed_.counts().begin(), closed_.counts().end());
  m.goals = goals_;
  m.terrain_runs = runs_;
  m.decisions = decisions_;
  m.local_budget_hits = local_budget_hits_;
  m.border_frontiers_dropped = border_dropped_;
  m.given_up_retries = retries_used_;
  return m;
}

void ExplorationCore::restore_memory(ExplorerMemory m) {
  const auto nodes = static_cast<int>(m.route.nodes.size());
  for (const RememberedFrontier& f : m.frontiers) {
    if (f.anchor < -1 || f.anchor >= nodes) {
      throw std::invalid_argument("ExplorationCore::restore_memory: frontier " +
                                  std::to_string(f.id) + " is anchored to no route node");
    }
  }
  for (const map::Point2& p : m.blocked_marks) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      throw std::invalid_argument("ExplorationCore::restore_memory: blocked mark not finite");
    }
  }
  if (m.terrain_runs < 0 || m.decisions < 0 || m.local_budget_hits < 0 ||
      m.border_frontiers_dropped < 0 || m.given_up_retries < 0) {
    throw std::invalid_argument("ExplorationCore::restore_memory: negative counter");
  }
  // Each part validates before it changes anything; copies first, so that a part refusing
  // its state leaves every part as it was.
  FrontierMemory memory = memory_;
  RouteGraph route = route_;
  SpotList visits = visits_, unreachable = unreachable_, closed = closed_;
  memory.restore(std::move(m.frontiers), m.next_frontier_id);
  route.restore(std::move(m.route));
  visits.restore(std::move(m.goal_visit_spots), std::move(m.goal_visit_counts));
  unreachable.restore(std::move(m.unreachable_spots), std::move(m.unreachable_counts));
  closed.restore(std::move(m.closed_spots), std::move(m.closed_counts));
  memory_ = std::move(memory);
  route_ = std::move(route);
  visits_ = std::move(visits);
  unreachable_ = std::move(unreachable);
  closed_ = std::move(closed);
  blocked_marks_ = std::move(m.blocked_marks);
  goals_ = std::move(m.goals);
  runs_ = m.terrain_runs;
  decisions_ = m.decisions;
  local_budget_hits_ = m.local_budget_hits;
  border_dropped_ = m.border_frontiers_dropped;
  retries_used_ = m.given_up_retries;
  forget_checked_until_s_ = -std::numeric_limits<double>::infinity();  // check them all again
  // The resumed robot stands still and decides afresh.
  phase_ = runs_ > 0 ? ExplorerPhase::kDriving : ExplorerPhase::kWaiting;
}

void ExplorationCore::after_run(const control::Pose2& robot, double time_s) {
  last_run_time_s_ = time_s;
  if (!config_.memory.enabled) return;
  // Links cut at a blocked spot are replaced by ones beside it (the layers show the spot now).
  if (route_.pending_repairs() > 0) route_.repair_links(layers_, geometry_);
  route_.update({robot.x, robot.y}, layers_, geometry_);
  memory_.update(interior_, clusters_, geometry_, route_.attached(), route_.positions(), time_s);
  if (config_.strategy == Strategy::kTour) count_looks(robot);
}

std::vector<map::Point2> ExplorationCore::join(std::vector<map::Point2> waypoints,
                                               map::Point2 robot) const {
  // The planning start lies within the start search radius of the robot: the path is joined
  // within that distance (and a little more, for a start diagonally behind) of its start.
  waypoints = join_path(layers_, geometry_, std::move(waypoints), robot,
                        2.0 * config_.start_search_radius_m);
  if (config_.corner_cut_m > 0.0) {
    // Bends the follower passes at speed anyway are left as they are.
    waypoints = round_corners(layers_, geometry_, std::move(waypoints), config_.corner_cut_m,
                              config_.corner_rounds, 0.1);
  }
  return waypoints;
}

std::vector<map::Point2> ExplorationCore::waypoints_of(
    std::span<const map::CellIndex> cells, std::optional<map::CellIndex> robot_cell) const {
  std::vector<map::Point2> waypoints =
      simplify_path(layers_, geometry_, cells, config_.path_simplify_tolerance_m);
  // The robot stands in its own cell: driving to that cell's centre first is a wasted wiggle.
  if (waypoints.size() > 1 && robot_cell && cells.front() == *robot_cell) {
    waypoints.erase(waypoints.begin());
  }
  return waypoints;
}

bool ExplorationCore::start_allowed(map::CellIndex c) const {
  if (start_refused_.empty() || !start_box_.contains(c)) return true;
  const std::size_t n = static_cast<std::size_t>(start_box_.max.j - start_box_.min.j);
  return start_refused_[static_cast<std::size_t>(c.i - start_box_.min.i) * n +
                        static_cast<std::size_t>(c.j - start_box_.min.j)] == 0;
}

bool ExplorationCore::excluded_as_goal(map::Point2 p) const {
  return visits_.count_near(p) >= config_.max_goal_visits;
}

void ExplorationCore::report_blocked(const control::Pose2& robot, bool forward) {
  const double ahead = config_.blocked_mark_radius_m + geometry_.resolution();
  const double s = forward ? ahead : -ahead;
  const map::Point2 mark{robot.x + s * std::cos(robot.yaw), robot.y + s * std::sin(robot.yaw)};
  blocked_marks_.push_back(mark);
  // A route link through the spot would send a travelling robot the same way again.
  route_.cut_links_near(mark, config_.blocked_mark_radius_m);
  follower_.clear();
  replan_ = true;
  // Backing up, blocked: it stops. Blocked on a path, it backs away the way it came: back when
  // it drove forward, forward when it drove in reverse (FollowerConfig::two_way).
  if (phase_ == ExplorerPhase::kFinished) return;
  const bool backs_up = phase_ != ExplorerPhase::kBackingUp &&
                        (forward || config_.follower.two_way) && config_.blocked_backup_m > 0.0;
  if (backs_up) {
    phase_ = ExplorerPhase::kBackingUp;
  } else if (phase_ == ExplorerPhase::kBackingUp) {
    phase_ = ExplorerPhase::kDriving;
  }
  backup_sign_ = forward ? -1.0 : 1.0;
  backup_from_ = {robot.x, robot.y};
}

void ExplorationCore::apply_blocked_marks() {
  const double r = config_.blocked_mark_radius_m;
  const std::int32_t cells = geometry_.cells_for(r) + 1;
  for (const map::Point2 p : blocked_marks_) {
    const std::optional<map::CellIndex> c = geometry_.try_index_of(p);
    if (!c) continue;
    for (std::int32_t di = -cells; di <= cells; ++di) {
      for (std::int32_t dj = -cells; dj <= cells; ++dj) {
        const map::CellIndex n{c->i + di, c->j + dj};
        if (!layers_.contains(n)) continue;
        if (distance(geometry_.centre_of(n), p) > r) continue;
        std::uint8_t& g = layers_.grown[layers_.offset(n)];
        if (g == terrain::kTraversable) g = terrain::kUntraversable;
      }
    }
  }
}

control::Twist ExplorationCore::command(const control::Pose2& robot) {
  if (phase_ == ExplorerPhase::kFinished) return {};
  if (phase_ == ExplorerPhase::kBackingUp) {
    // Straight back the way it came (the heading it drove in on), until far enough.
    if (distance({robot.x, robot.y}, backup_from_) < config_.blocked_backup_m) {
      control::Twist t;
      t.linear = backup_sign_ * config_.blocked_backup_speed_mps;
      return t;
    }
    phase_ = ExplorerPhase::kDriving;
  }
  return follower_.command(robot);
}

Decision ExplorationCore::decide(const control::Pose2& robot, double time_s) {
  Decision d;
  d.time_s = time_s;
  if (phase_ == ExplorerPhase::kFinished) {
    d.kind = DecisionKind::kNoReachableGoal;
    return d;
  }
  if (runs_ == 0) {
    d.kind = DecisionKind::kWaiting;
    return d;
  }
  if (phase_ == ExplorerPhase::kBackingUp) {  // plans once it has backed up, from there
    d.kind = DecisionKind::kKeep;
    return d;
  }
  const bool path_done = follower_.finished();
  // About to reach a local goal whose frontier the sensor has already resolved
  // (ExplorerConfig::early_decision_m): the next goal is chosen now.
  const bool arriving = !path_done && !replan_ && config_.strategy != Strategy::kPaper &&
                        config_.early_decision_m > 0.0 && mode_ == DecisionKind::kLocalGoal &&
                        !(held_goal_ && distance(*held_goal_, goal_position_) <=
                                            config_.memory.frontier_merge_distance_m) &&
                        follower_.remaining_m(robot) <= config_.early_decision_m &&
                        !open_frontier_near(goal_position_);
  const bool map_changed = runs_ > runs_at_decision_;
  if (decisions_ == 0) {
    d.trigger = DecisionTrigger::kFirst;
  } else if (replan_) {
    d.trigger = DecisionTrigger::kBlocked;
  } else if (path_done && map_changed) {
    d.trigger = DecisionTrigger::kPathDone;
  } else if (arriving && map_changed) {
    d.trigger = DecisionTrigger::kArriving;
  } else if (time_s - last_decision_s_ >= config_.exploration_period_s) {
    d.trigger = DecisionTrigger::kPeriod;
  } else {
    d.kind = DecisionKind::kKeep;
    return d;
  }
  const double t0 = stamp();
  const bool blocked = replan_;  // the path was dropped, not finished
  replan_ = false;
  ++decisions_;
  last_decision_s_ = time_s;
  runs_at_decision_ = runs_;

  // What the path that has just ended says about its goal.
  const DecisionKind previous_mode = mode_;
  const map::Point2 previous_goal = goal_position_;
  int arrived_at_target = -1;
  const bool had_goal = mode_ == DecisionKind::kLocalGoal || mode_ == DecisionKind::kApproach;
  if (path_done && !blocked) {
    if (had_goal) visits_.add(goal_position_);
    if (mode_ == DecisionKind::kTravel) arrived_at_target = travel_target_;
  } else if (blocked && config_.count_blocked_as_visit && had_goal) {
    // A goal the robot was blocked on the way to counts as tried: where drift has shifted the
    // map, the next plan from that map leads into the same obstacle, and the blocked marks alone
    // let the robot be blocked there again and again
    // (DecisionRules.GoalsTheRobotIsBlockedOnTheWayToAreGivenUp,
    // tests/explore/explorer_rules_test.cc).
    visits_.add(goal_position_);
  } else if (blocked && config_.count_blocked_as_visit && mode_ == DecisionKind::kTravel) {
    visits_.add(travel_target_position_);  // choose_travel leaves it out after max_goal_visits
  }

  const std::optional<map::CellIndex> robot_cell = geometry_.try_index_of(robot.x, robot.y);
  std::optional<map::CellIndex> start;
  if (robot_cell) {
    start = nearest_planning_node(layers_, *robot_cell, start_radius_cells_,
                                  [this](map::CellIndex c) { return start_allowed(c); });
  }
  d.start = start ? *start : robot_cell.value_or(map::CellIndex{});

  DecisionContext ctx;
  ctx.start = start;
  ctx.robot = robot;
  ctx.robot_cell = robot_cell;
  // A travel whose path is still being driven (T_exp elapsed, not blocked).
  ctx.continuing = mode_ == DecisionKind::kTravel && !path_done && !blocked;
  // The other strategies keep the goal of a path under way (local goal or travel) unless
  // another is clearly better.
  ctx.under_way = !path_done && !arriving && !blocked &&
                  (mode_ == DecisionKind::kLocalGoal || mode_ == DecisionKind::kTravel);
  ctx.arrived_at_target = arrived_at_target;
  bool chosen = choose_goal(ctx, true, d);
  if (!chosen && forget_given_up()) {
    chosen = choose_goal(ctx, false, d);  // planned afresh
    d.after_retry = chosen;
  }
  if (!chosen) {
    d.kind = DecisionKind::kNoReachableGoal;
    phase_ = ExplorerPhase::kFinished;
    follower_.clear();
  }
  // A local goal or an approach cut short by T_exp and not chosen again (no goal of the same
  // kind within the merge distance) counts as a visit. An approach cut short has brought the
  // robot as close as the approach rule lets it come; without this the robot can alternate for
  // ever between approaching a representative and travelling away from it. A local goal whose
  // path leads along the window's border can flip with a travel to a frontier a few metres from
  // it every T_exp (DecisionRules.AnApproachCutShortByTExpAndNotChosenAgainCountsAsAVisit,
  // DecisionRules.ALocalGoalCutShortByTExpAndNotChosenAgainCountsAsAVisit,
  // tests/explore/explorer_rules_test.cc).
  // The other strategies drive to one frontier as a local goal or as a travel, as the window
  // search reaches it or not: the same frontier whatever the kind.
  const bool same_kind = d.kind == previous_mode || (config_.strategy != Strategy::kPaper &&
                                                     d.kind != DecisionKind::kNoReachableGoal);
  const bool same_again =
      same_kind && distance(d.goal, previous_goal) <= config_.memory.frontier_merge_distance_m;
  if ((previous_mode == DecisionKind::kApproach || previous_mode == DecisionKind::kLocalGoal) &&
      !path_done && !blocked && !same_again) {
    visits_.add(previous_goal);
  }
  // A goal chosen again as the robot arrived is driven to the end; it counts as visited when
  // that path ends.
  if (arriving && same_again) held_goal_ = d.goal;
  if (!same_again) held_goal_.reset();
  mode_ = d.kind;
  goals_.push_back(d);
  timings_.planning.add(stamp() - t0);
  return d;
}

bool ExplorationCore::choose_goal(DecisionContext& ctx, bool first_try, Decision& d) {
  if (config_.strategy == Strategy::kPaper)
    return choose_paper(ctx, first_try && ctx.continuing, d);
  const bool chosen = choose_strategy(ctx.start, ctx.robot, ctx.robot_cell,
                                      first_try && ctx.under_way, ctx.arrived_at_target, d);
  ctx.arrived_at_target = -1;  // proved once
  return chosen;
}

bool ExplorationCore::choose_paper(DecisionContext& ctx, bool continuing_travel, Decision& d) {
  // A local goal, else an approach, else a travel over the route graph.
  unreachable_live_.clear();
  bool chosen =
      ctx.start && choose_local(*ctx.start, ctx.robot_cell, ctx.robot, continuing_travel, d);
  if (!chosen && ctx.start && config_.memory.enabled) {
    chosen = choose_approach(*ctx.start, ctx.robot_cell, ctx.robot, d);
  }
  if (!chosen && config_.memory.enabled) {
    // The robot came back to the anchor of a remembered frontier and still cannot reach it, nor
    // any frontier in its window: the target is proved unreachable (it may since have merged into
    // one of this run's clusters, so its last position and the clusters within the merge
    // distance of it count). The window's other clusters are not: each was seen from its own
    // anchor, and only from there does "not reachable" prove anything: marking them all would
    // give up, at one arrival, clusters never tried from where they were seen
    // (DecisionRules.ArrivalProvesOnlyItsOwnTargetUnreachable,
    // tests/explore/explorer_rules_test.cc).
    if (ctx.arrived_at_target >= 0) {
      unreachable_.add(travel_target_position_);
      for (const map::Point2 p : unreachable_live_) {
        if (distance(p, travel_target_position_) <= config_.memory.frontier_merge_distance_m) {
          unreachable_.add(p);
        }
      }
      memory_.remove(ctx.arrived_at_target);
      ctx.arrived_at_target = -1;  // proved once
    }
    // A travel whose path is still being driven goes on along that path when the target stays
    // the same: planned afresh from where the robot now stands, the route may begin at an entry
    // node behind it again, and the robot shuttles between that node and the point T_exp had
    // brought it to (DecisionRules.TravelGoesOnAlongItsPathWhenTExpChoosesTheSameTarget,
    // tests/explore/explorer_rules_test.cc).
    chosen = choose_travel(ctx.start, ctx.robot, ctx.robot_cell, continuing_travel, d);
  }
  return chosen;
}

bool ExplorationCore::forget_given_up() {
  if (!config_.memory.enabled || retries_used_ >= config_.memory.given_up_retries) return false;
  // Only frontiers left to retry make a retry worth it (a map explored to the last frontier ends).
  const bool remaining =
      !clusters_.empty() ||
      std::any_of(memory_.frontiers().begin(), memory_.frontiers().end(),
                  [this](const RememberedFrontier& f) { return travel_candidate(f); });
  if (!remaining) return false;
  ++retries_used_;
  unreachable_.clear();
  visits_.clear();
  // The layers of this decision keep the marks; the next terrain run no longer applies them.
  blocked_marks_.clear();
  route_.forgive_cuts();
  return true;
}

bool ExplorationCore::travel_candidate(const RememberedFrontier& f) const {
  return f.anchor >= 0 &&
         f.cells.size() >= static_cast<std::size_t>(config_.memory.travel_min_cells);
}

bool ExplorationCore::keep_travel(map::Point2 target, double cost, Decision& d) const {
  // The same frontier: within the merge distance of the one travelled to (its id may have
  // changed, when it left the window's interior and came back as a new cluster).
  if (distance(target, travel_target_position_) > config_.memory.frontier_merge_distance_m) {
    return false;
  }
  d.kind = DecisionKind::kTravel;
  d.goal = travel_target_position_;
  d.goal_cell = geometry_.index_of(travel_target_position_.x, travel_target_position_.y);
  d.cost = cost;
  d.frontier_id = travel_target_;
  d.kept_path = true;
  return true;
}

bool ExplorationCore::choose_local(map::CellIndex start, std::optional<map::CellIndex> robot_cell,
                                   const control::Pose2& robot, bool continuing, Decision& d) {
  const std::int64_t budget = config_.terrain.max_expansions;
  std::vector<double> costs(clusters_.size(), kInf);
  std::vector<std::vector<map::CellIndex>> paths(clusters_.size());
  std::vector<std::size_t> over_budget;  // indices into eligible
  // The paper's rule is the cheapest representative among those an A* search with the budget
  // reaches. One Dijkstra search over the window gives every representative's cost first; the
  // A* searches then go in the order of those costs and stop after the first one that reaches
  // its goal (and the ones tied with it): every representative not searched costs more than
  // that one, so the choice is the paper's, for a search or two instead of one per cluster
  // (ExplorerMission.EveryStorageMakesTheSameDecisions and the missions' checksums).
  std::vector<map::CellIndex> reps;
  std::vector<std::size_t> eligible;
  for (std::size_t c = 0; c < clusters_.size(); ++c) {
    if (excluded_as_goal(geometry_.centre_of(clusters_[c].representative))) continue;
    eligible.push_back(c);
    reps.push_back(clusters_[c].representative);
  }
  const std::vector<double> window_costs =
      reps.empty() ? std::vector<double>{} : planner_.price_all(layers_, start, reps, 0).costs;
  std::vector<std::size_t> order(eligible.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return window_costs[a] < window_costs[b]; });
  double found_at = kInf;  // the window cost of the first representative A* reached
  // Both passes below search in the order of the window costs and stop past the first one
  // reached (its ties searched too).
  const auto past_the_first_reached = [&](std::size_t k) {
    return window_costs[k] > found_at + 1e-6 * std::max(1.0, found_at);
  };
  const auto reached = [&](std::size_t k, terrain::PathResult& p) {
    const std::size_t c = eligible[k];
    costs[c] = p.cost;
    paths[c] = std::move(p.path);
    found_at = std::min(found_at, window_costs[k]);
  };
  bool priced = true;  // the planner still holds the Dijkstra search (no A* since)
  for (const std::size_t k : order) {
    // Unreachable through the window: no A* search reaches it, with or without the budget.
    if (!std::isfinite(window_costs[k])) break;
    if (past_the_first_reached(k)) break;
    const std::size_t c = eligible[k];
    // A representative the budgeted search surely does not reach is told from the Dijkstra
    // search's cells, without the search: the budget's own hits, as the search would count
    // them, for a count over the settled cells instead of a search of 20 000 expansions each (a
    // window of far frontiers, none within the budget, took some hundred milliseconds).
    const std::optional<bool> reaches =
        priced && budget > 0 ? planner_.reaches_within(layers_, clusters_[c].representative, budget)
                             : std::nullopt;
    if (reaches.has_value() && !*reaches) {
      ++local_budget_hits_;
      over_budget.push_back(k);
      continue;
    }
    priced = false;
    terrain::PathResult p = planner_.plan(layers_, start, clusters_[c].representative, budget);
    if (p.found) {
      reached(k, p);
    } else if (budget > 0 && p.expansions >= budget) {
      ++local_budget_hits_;
      over_budget.push_back(k);
    }
  }
  int best = terrain::cheapest(costs);
  if (best < 0 && config_.memory.enabled && !over_budget.empty()) {
    // Beyond the paper: these may well be reachable inside the window, only farther than the
    // budget allows; lift it (the window bounds the search) before leaving the window. The
    // searches without a budget go in the order of the window costs too (over_budget is in
    // that order) and stop at the first one reached: the cheapest of them all, as one search
    // per representative would choose, for one search instead of one per representative (a
    // window of far frontiers made that decision cost some hundred milliseconds;
    // ExplorerMission.EveryStorageMakesTheSameDecisions and the missions' checksums).
    found_at = kInf;
    for (const std::size_t k : over_budget) {
      if (past_the_first_reached(k)) break;
      terrain::PathResult p =
          planner_.plan(layers_, start, clusters_[eligible[k]].representative, 0);
      if (p.found) reached(k, p);
    }
    best = terrain::cheapest(costs);
    d.extended_budget = best >= 0;
  }
  if (best < 0) {
    for (std::size_t c = 0; c < clusters_.size(); ++c) {
      const map::Point2 p = geometry_.centre_of(clusters_[c].representative);
      if (!excluded_as_goal(p)) unreachable_live_.push_back(p);
    }
    return false;
  }
  // The frontier being travelled to, now in the window: the travel goes on to its anchor rather
  // than switch to the window's path, which may leave the other way (the route is often the
  // shorter way, partly outside the window) and flip back once the frontier leaves the window's
  // interior again, the robot going to and fro between the two
  // (DecisionRules.TravelGoesOnWhenItsTargetComesIntoTheWindow,
  // tests/explore/explorer_rules_test.cc).
  if (continuing &&
      keep_travel(geometry_.centre_of(clusters_[best].representative), costs[best], d)) {
    return true;
  }
  const terrain::FrontierCluster& cluster = clusters_[best];
  d.kind = DecisionKind::kLocalGoal;
  d.cluster = best;
  d.goal_cell = cluster.representative;
  d.goal = geometry_.centre_of(cluster.representative);
  d.cost = costs[best];
  follower_.set_path(join(waypoints_of(paths[best], robot_cell), {robot.x, robot.y}));
  goal_position_ = d.goal;
  travel_target_ = -1;
  return true;
}

ExplorationCore::ApproachChoice ExplorationCore::best_approach(
    map::CellIndex start, const control::Pose2& robot, const std::vector<map::Point2>& reps) {
  // Candidate cells: planning nodes on a two-cell lattice within the wide radius (or the
  // radius, without one) of a representative, all priced by one Dijkstra over the window. The
  // lattice is laid from the radius's edge outwards, so that the cells within the radius are
  // the same with a wide radius as without.
  const std::int32_t radius = std::max(1, geometry_.cells_for(config_.approach_radius_m));
  const std::int32_t wide = std::max(radius, geometry_.cells_for(config_.approach_wide_radius_m));
  const std::int32_t first = -radius - 2 * ((wide - radius) / 2);
  struct Candidate {
    int rep;
    bool near;  // within the radius
  };
  std::vector<map::CellIndex> targets;
  std::vector<Candidate> candidates;  // one per target
  for (std::size_t r = 0; r < reps.size(); ++r) {
    const map::CellIndex c = geometry_.index_of(reps[r].x, reps[r].y);
    for (std::int32_t di = first; di <= wide; di += 2) {
      for (std::int32_t dj = first; dj <= wide; dj += 2) {
        const std::int32_t d2 = di * di + dj * dj;
        if (d2 > wide * wide) continue;
        const map::CellIndex n{c.i + di, c.j + dj};
        if (!interior_.contains(n) || !is_planning_node(layers_, n)) continue;
        targets.push_back(n);
        candidates.push_back({static_cast<int>(r), d2 <= radius * radius});
      }
    }
  }
  ApproachChoice choice;
  if (targets.empty()) return choice;
  const terrain::PathPlanner::Pricing pricing = planner_.price_all(layers_, start, targets, 0);
  // A candidate counts when it is reachable and brings the robot closer by the minimum gain.
  const map::Point2 here{robot.x, robot.y};
  std::vector<double> remaining(candidates.size(), kInf);
  std::vector<char> served_near(reps.size(), 0);
  for (std::size_t t = 0; t < candidates.size(); ++t) {
    if (!std::isfinite(pricing.costs[t])) continue;
    const map::Point2 rep = reps[static_cast<std::size_t>(candidates[t].rep)];
    const double left = distance(geometry_.centre_of(targets[t]), rep);
    if (left > distance(here, rep) - config_.approach_min_gain_m) continue;
    remaining[t] = left;
    if (candidates[t].near) served_near[static_cast<std::size_t>(candidates[t].rep)] = 1;
  }
  // The best: the lowest estimate of the whole way (path cost to the cell, then the straight
  // line to the representative). A representative with a cell within the radius is approached
  // only from such cells: a far cell scores lower than a near one whenever its path is cheaper by
  // more than the straight line it leaves, so a single wide radius would take a cheaper cell on
  // the robot's side of an obstacle where a near cell exists
  // (DecisionRules.TheWideApproachRadiusServesOnlyRepresentativesTheRadiusDoesNot). Only a
  // representative no near cell serves (a passage seen from afar, its frontiers deep inside)
  // takes cells from the wide radius
  // (DecisionRules.TheApproachRadiusBoundsHowFarFromAFrontierAnApproachMayEnd; both in
  // tests/explore/explorer_rules_test.cc).
  for (std::size_t t = 0; t < candidates.size(); ++t) {
    if (!std::isfinite(remaining[t])) continue;
    if (!candidates[t].near && served_near[static_cast<std::size_t>(candidates[t].rep)]) continue;
    const double score = pricing.costs[t] + remaining[t];
    if (score < choice.score) {
      choice.score = score;
      choice.cell = targets[t];
      choice.target = candidates[t].rep;
    }
  }
  return choice;
}

bool ExplorationCore::choose_approach(map::CellIndex start,
                                      std::optional<map::CellIndex> robot_cell,
                                      const control::Pose2& robot, Decision& d) {
  // unreachable_live_ holds this decision's representatives no search reached (goals already
  // approached max_goal_visits times excluded).
  std::vector<map::Point2> reps;
  for (const map::Point2 p : unreachable_live_) {
    if (!excluded_as_goal(p)) reps.push_back(p);
  }
  if (reps.empty()) return false;
  const ApproachChoice choice = best_approach(start, robot, reps);
  if (choice.target < 0) return false;
  const map::CellIndex cell = choice.cell;
  const std::vector<map::CellIndex> cells = planner_.path_to(layers_, cell);
  std::vector<map::Point2> waypoints = waypoints_of(cells, robot_cell);
  if (waypoints.empty()) return false;
  waypoints = join(std::move(waypoints), {robot.x, robot.y});
  d.kind = DecisionKind::kApproach;
  d.goal = reps[static_cast<std::size_t>(choice.target)];
  d.goal_cell = cell;
  d.cost = choice.score;
  follower_.set_path(std::move(waypoints));
  // Visits count at the representative: approaching it again and again ends after
  // max_goal_visits.
  goal_position_ = d.goal;
  travel_target_ = -1;
  return true;
}

bool ExplorationCore::choose_travel(std::optional<map::CellIndex> start,
                                    const control::Pose2& robot,
                                    std::optional<map::CellIndex> robot_cell, bool continuing,
                                    Decision& d) {
  if (route_.empty()) return false;
  const std::vector<RouteNode>& nodes = route_.nodes();
  // Remembered frontiers not near a spot proved unreachable or visited to no avail. Those inside
  // the window (this run's clusters) were just found unreachable through it, but are candidates
  // too: a frontier the robot travels to comes into the window before the robot reaches the
  // place it was seen from, and only from there does "not reachable" prove anything (the map in
  // between may be too sparse to plan over, e.g. lidar rings seen from far away).
  std::vector<const RememberedFrontier*> candidates;
  for (const RememberedFrontier& f : memory_.frontiers()) {
    if (!travel_candidate(f)) continue;
    if (unreachable_.count_near(f.position) > 0 || excluded_as_goal(f.position)) continue;
    candidates.push_back(&f);
  }
  if (candidates.empty()) return false;

  RoutePricing pricing = price_route(start, robot, {});
  RouteGraph::ShortestPaths& sp = pricing.route;
  const std::vector<int>& sources = pricing.sources;
  const std::vector<double>& source_cost = pricing.source_cost;
  // Over the graph to the frontier's anchor, then the straight line to the frontier.
  const auto score_of = [&](const RememberedFrontier& f) {
    return sp.dist[f.anchor] + distance(nodes[f.anchor].position, f.position);
  };

  // A travel under way keeps its target while that is still a candidate reachable over the
  // graph, though another may now be cheaper: each route begins where the robot stood when it
  // was planned, and from a point between two frontiers each can be the cheaper in turn, so
  // choosing afresh at every T_exp turns the robot back and forth between them
  // (DecisionRules.TravelUnderWayKeepsItsTargetWhenAnotherBecomesCheaper,
  // tests/explore/explorer_rules_test.cc).
  if (continuing) {
    const RememberedFrontier* kept = nullptr;
    double kept_gap = kInf;
    for (const RememberedFrontier* f : candidates) {
      const double gap = distance(f->position, travel_target_position_);
      if (gap <= config_.memory.frontier_merge_distance_m && gap < kept_gap &&
          std::isfinite(sp.dist[f->anchor])) {
        kept = f;
        kept_gap = gap;
      }
    }
    if (kept != nullptr && keep_travel(kept->position, score_of(*kept), d)) {
      travel_target_ = kept->id;
      d.frontier_id = kept->id;
      return true;
    }
  }

  const RememberedFrontier* best = nullptr;
  double best_score = kInf;
  auto choose = [&] {
    for (const RememberedFrontier* f : candidates) {
      const double score = score_of(*f);
      if (score < best_score) {  // candidates are in id order: ties to the lower id
        best_score = score;
        best = f;
      }
    }
  };
  choose();
  if (best == nullptr && !route_.cut_links().empty()) {
    // The graph is split where the robot was blocked: try the cut links (a last resort).
    sp = route_.shortest_paths_with_cut_links(
        sources, source_cost, config_.memory.cut_link_penalty_m, config_.memory.max_link_cuts);
    choose();
    d.via_cut_links = best != nullptr;
  }
  if (best == nullptr) return false;
  if (continuing && keep_travel(best->position, best_score, d)) {  // over the cut links
    travel_target_ = best->id;
    d.frontier_id = best->id;
    return true;
  }

  std::vector<map::Point2> waypoints = route_waypoints(*best, pricing, robot, robot_cell);

  d.kind = DecisionKind::kTravel;
  d.goal = best->position;
  d.goal_cell = best->cell;
  d.cost = best_score;
  d.frontier_id = best->id;
  follower_.set_path(std::move(waypoints));
  travel_target_ = best->id;
  travel_target_position_ = best->position;
  return true;
}

ExplorationCore::RoutePricing ExplorationCore::price_route(
    std::optional<map::CellIndex> start, const control::Pose2& robot,
    std::span<const map::CellIndex> targets) {
  const std::vector<RouteNode>& nodes = route_.nodes();
  RoutePricing r;
  r.local_cost.assign(nodes.size(), kInf);
  r.local_cell.resize(nodes.size());
  r.target_costs.assign(targets.size(), kInf);
  // Entry points: route nodes in the window that the robot can reach, priced by one Dijkstra
  // over the window (no budget: it is bounded by the window), together with the targets.
  std::vector<int> entry_nodes;
  std::vector<map::CellIndex> cells(targets.begin(), targets.end());
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const std::optional<map::CellIndex> cell = geometry_.try_index_of(nodes[n].position);
    if (!cell || !layers_.contains(*cell)) continue;
    if (auto snapped = nearest_planning_node(layers_, *cell, snap_radius_cells_)) {
      entry_nodes.push_back(static_cast<int>(n));
      cells.push_back(*snapped);
    }
  }
  if (start && !cells.empty()) {
    const terrain::PathPlanner::Pricing pricing = planner_.price_all(layers_, *start, cells, 0);
    std::copy_n(pricing.costs.begin(), targets.size(), r.target_costs.begin());
    for (std::size_t k = 0; k < entry_nodes.size(); ++k) {
      const double c = pricing.costs[targets.size() + k];
      if (!std::isfinite(c)) continue;
      r.sources.push_back(entry_nodes[k]);
      r.source_cost.push_back(c);
      r.local_cost[entry_nodes[k]] = c;
      r.local_cell[entry_nodes[k]] = cells[targets.size() + k];
    }
  }
  if (r.sources.empty() && !nodes.empty()) {
    // No node reachable through the window (the robot is off the known map): the nearest node,
    // in a straight line.
    const int n = route_.nearest({robot.x, robot.y});
    r.sources.push_back(n);
    r.source_cost.push_back(distance(nodes[n].position, {robot.x, robot.y}));
  }
  if (!nodes.empty()) r.route = route_.shortest_paths(r.sources, r.source_cost);
  return r;
}

std::size_t ExplorationCore::last_window_node(std::span<const int> route,
                                              const RoutePricing& pricing) {
  std::size_t last = route.size();
  for (std::size_t k = 0; k < route.size(); ++k) {
    if (std::isfinite(pricing.local_cost[static_cast<std::size_t>(route[k])])) last = k;
  }
  return last;
}

std::vector<map::Point2> ExplorationCore::route_waypoints(
    const RememberedFrontier& f, const RoutePricing& pricing, const control::Pose2& robot,
    std::optional<map::CellIndex> robot_cell) {
  const std::vector<RouteNode>& nodes = route_.nodes();
  const std::vector<int> route = RouteGraph::route_to(pricing.route, f.anchor);
  const std::size_t last_local = last_window_node(route, pricing);
  std::vector<map::Point2> waypoints;
  std::size_t next_node = 0;
  if (last_local < route.size()) {
    const std::vector<map::CellIndex> cells =
        planner_.path_to(layers_, pricing.local_cell[route[last_local]]);
    waypoints = waypoints_of(cells, robot_cell);
    next_node = last_local + 1;
  }
  for (std::size_t k = next_node; k < route.size(); ++k) {
    waypoints.push_back(nodes[route[k]].position);
  }
  if (waypoints.empty()) waypoints.push_back(nodes[f.anchor].position);
  return join(std::move(waypoints), {robot.x, robot.y});
}

}  // namespace burrow::explore
