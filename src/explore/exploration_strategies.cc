// The nearest and tour strategies of ExplorationCore (the paper's rule is in
// exploration_core.cc). Both price every open frontier at once (one search over the window, one
// over the route graph) and drive to the chosen one on the planner's path through the window or
// along the route graph; they differ in the choice.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "burrow/explore/exploration_core.h"
#include "burrow/explore/layer_queries.h"
#include "burrow/explore/open_tour.h"

namespace burrow::explore {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The angle a - b in (-pi, pi].
double angle_between(double a, double b) {
  return std::remainder(a - b, 2.0 * 3.14159265358979323846);
}

}  // namespace

bool ExplorationCore::open_frontier(const RememberedFrontier& f) const {
  return unreachable_.count_near(f.position) == 0 && !excluded_as_goal(f.position) &&
         closed_.count_near(f.position) == 0;
}

bool ExplorationCore::open_frontier_near(map::Point2 spot) const {
  return std::any_of(
      memory_.frontiers().begin(), memory_.frontiers().end(), [&](const RememberedFrontier& f) {
        return f.live && open_frontier(f) &&
               distance(f.position, spot) <= config_.memory.frontier_merge_distance_m;
      });
}

ExplorationCore::Pricing ExplorationCore::price_frontiers(std::optional<map::CellIndex> start,
                                                          const control::Pose2& robot) {
  Pricing p;
  std::vector<const RememberedFrontier*> open;
  std::vector<map::CellIndex> targets;  // the live ones' representatives
  std::vector<int> target_of;           // per open frontier: index into targets, or -1
  for (const RememberedFrontier& f : memory_.frontiers()) {
    if (!open_frontier(f)) continue;
    if (!f.live && !travel_candidate(f)) continue;
    open.push_back(&f);
    target_of.push_back(f.live ? static_cast<int>(targets.size()) : -1);
    if (f.live) targets.push_back(f.cell);
  }
  if (open.empty()) return p;
  p.route = price_route(start, robot, targets);
  const std::vector<RouteNode>& nodes = route_.nodes();
  const auto price = [&] {
    p.candidates.clear();
    unreachable_live_.clear();
    for (std::size_t k = 0; k < open.size(); ++k) {
      const RememberedFrontier& f = *open[k];
      PricedFrontier c;
      c.frontier = &f;
      if (target_of[k] >= 0) {
        c.cost = p.route.target_costs[static_cast<std::size_t>(target_of[k])];
        c.through_window = std::isfinite(c.cost);
        if (!c.through_window) unreachable_live_.push_back(f.position);
      }
      // One the window search reaches is driven to on its path: the route's estimate ignores
      // the walls between its anchor and the frontier, and a route ending at the anchor where
      // the robot stands would end at once, for ever.
      if (!c.through_window && travel_candidate(f) && !p.route.route.dist.empty()) {
        // Over the graph to the frontier's anchor, then the straight line to the frontier.
        c.cost = p.route.route.dist[static_cast<std::size_t>(f.anchor)] +
                 distance(nodes[static_cast<std::size_t>(f.anchor)].position, f.position);
      }
      if (std::isfinite(c.cost)) p.candidates.push_back(c);
    }
  };
  // A live frontier no window search reaches, next to one a search does reach, is the same
  // stretch of unknown: priced over the route (a straight line from its anchor, through any
  // wall), it looked cheaper than its reachable twin, and the robot turned from the window's
  // path to the anchor and back every T_exp
  // (ExplorerStrategies.ReachedTwinStandsForAnUnreachedOne).
  const auto drop_unreached_twins = [&] {
    std::vector<map::Point2> reached;
    for (const PricedFrontier& c : p.candidates) {
      if (c.through_window) reached.push_back(c.frontier->position);
    }
    std::erase_if(p.candidates, [&](const PricedFrontier& c) {
      if (!c.frontier->live || c.through_window) return false;
      return std::any_of(reached.begin(), reached.end(), [&](map::Point2 q) {
        return distance(q, c.frontier->position) <= config_.memory.frontier_merge_distance_m;
      });
    });
  };
  price();
  drop_unreached_twins();
  if (p.candidates.empty() && !route_.cut_links().empty() && !p.route.sources.empty()) {
    // The graph is split where the robot was blocked: the cut links as a last resort, as for
    // the paper's travels (GlobalMemoryConfig::cut_link_penalty_m, max_link_cuts).
    p.route.route = route_.shortest_paths_with_cut_links(p.route.sources, p.route.source_cost,
                                                         config_.memory.cut_link_penalty_m,
                                                         config_.memory.max_link_cuts);
    price();
    drop_unreached_twins();
  }
  return p;
}

int ExplorationCore::give_up_unreached_near(map::Point2 spot, std::optional<map::CellIndex> start) {
  std::vector<map::CellIndex> cells;
  std::vector<map::Point2> where;
  for (const RememberedFrontier& f : memory_.frontiers()) {
    if (!f.live || !open_frontier(f)) continue;
    if (distance(f.position, spot) > config_.memory.frontier_merge_distance_m) continue;
    cells.push_back(f.cell);
    where.push_back(f.position);
  }
  if (cells.empty()) return 0;
  std::vector<double> costs(cells.size(), kInf);
  if (start) costs = planner_.price_all(layers_, *start, cells, 0).costs;
  int given_up = 0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (std::isfinite(costs[k])) continue;
    unreachable_.add(where[k]);
    ++given_up;
  }
  return given_up;
}

bool ExplorationCore::watch_progress(const control::Pose2& robot, const Decision& d) {
  const double now = last_decision_s_;
  const double timeout = config_.tour.progress_timeout_s;
  const double min_m = config_.tour.progress_min_m;
  // A goal not chosen for a timeout starts afresh when it is chosen again.
  std::erase_if(tour_.watches,
                [&](const TourState::ProgressWatch& w) { return now - w.chosen_s > timeout; });
  const double dist = distance(d.goal, map::Point2{robot.x, robot.y});
  TourState::ProgressWatch* w = nullptr;
  double nearest = config_.memory.frontier_merge_distance_m;
  for (TourState::ProgressWatch& x : tour_.watches) {
    const double gap = distance(x.goal, d.goal);
    if (gap <= nearest) {
      nearest = gap;
      w = &x;
    }
  }
  if (w == nullptr) {
    tour_.watches.push_back(TourState::ProgressWatch{d.goal, d.cost, dist, now, now});
    return true;
  }
  w->goal = d.goal;  // the same stretch of unknown, however it is clustered now
  w->chosen_s = now;
  const bool closer = d.cost < w->best_cost - min_m || dist < w->best_distance - min_m;
  w->best_cost = std::min(w->best_cost, d.cost);
  w->best_distance = std::min(w->best_distance, dist);
  if (closer) w->since_s = now;
  if (now - w->since_s < timeout) return true;
  tour_.watches.erase(tour_.watches.begin() + (w - tour_.watches.data()));
  return false;
}

void ExplorationCore::drive_to(const PricedFrontier& c, const Pricing& pricing,
                               const control::Pose2& robot,
                               std::optional<map::CellIndex> robot_cell, Decision& d) {
  const RememberedFrontier& f = *c.frontier;
  d.goal = f.position;
  d.goal_cell = f.cell;
  d.cost = c.cost;
  d.frontier_id = f.id;
  goal_position_ = f.position;
  travel_target_ = f.id;
  travel_target_position_ = f.position;
  if (c.through_window) {
    d.kind = DecisionKind::kLocalGoal;
    follower_.set_path(
        join(waypoints_of(planner_.path_to(layers_, f.cell), robot_cell), {robot.x, robot.y}));
    return;
  }
  d.kind = DecisionKind::kTravel;
  follower_.set_path(route_waypoints(f, pricing.route, robot, robot_cell));
}

bool ExplorationCore::choose_strategy(std::optional<map::CellIndex> start,
                                      const control::Pose2& robot,
                                      std::optional<map::CellIndex> robot_cell, bool continuing,
                                      int arrived_at_target, Decision& d) {
  unreachable_live_.clear();
  if (approach_proof_) {
    // The approach is over: what it did not bring within a window search's reach is given up.
    give_up_unreached_near(*approach_proof_, start);
    approach_proof_.reset();
  }
  if (arrived_at_target >= 0) {
    // Back at the anchor of the frontier travelled to: if no window search reaches it from
    // there, it is proved unreachable (as for the paper's travels). A live frontier clustered
    // afresh takes a new id at every terrain run: the target is then the live one nearest to
    // where it was, within the merge distance (by its id alone the target was never found
    // again, never proved, and the robot shuttled between two such targets for ever). None
    // there: it was explored, which proves nothing.
    const RememberedFrontier* f = memory_.find(arrived_at_target);
    if (f == nullptr) {
      double nearest = config_.memory.frontier_merge_distance_m;
      for (const RememberedFrontier& g : memory_.frontiers()) {
        const double gap = distance(g.position, travel_target_position_);
        if (g.live && open_frontier(g) && gap <= nearest) {
          nearest = gap;
          f = &g;
        }
      }
    }
    bool reached = f == nullptr;
    if (f != nullptr && f->live && start) {
      const std::vector<map::CellIndex> target{f->cell};
      reached = std::isfinite(planner_.price_all(layers_, *start, target, 0).costs[0]);
    }
    if (!reached) {
      // In the window but no search reaches it: first drive up to it (an approach, as the
      // paper's rule does before it gives up), so that the sensor can fill the gaps between
      // (lidar rings on a distant floor); max_goal_visits approaches at most. Marked at once, a
      // frontier seen from afar is given up from its anchor, which may lie where the robot stands.
      if (f != nullptr && f->live && start) {
        unreachable_live_ = {f->position};
        if (choose_approach(*start, robot_cell, robot, d)) {
          approach_proof_ = f->position;
          if (config_.strategy == Strategy::kTour) watch_progress(robot, d);
          return true;
        }
        unreachable_live_.clear();
      }
      unreachable_.add(travel_target_position_);
      if (f != nullptr) unreachable_.add(f->position);
      memory_.remove(f != nullptr ? f->id : arrived_at_target);
    }
  }
  const auto choose = [&] {
    bool chosen = config_.strategy == Strategy::kNearest
                      ? choose_nearest(start, robot, robot_cell, continuing, d)
                      : choose_tour(start, robot, robot_cell, continuing, d);
    // No open frontier reachable: drive up to one in the window no search reached, if any.
    if (!chosen) chosen = start && choose_approach(*start, robot_cell, robot, d);
    return chosen;
  };
  bool chosen = choose();
  if (chosen && config_.strategy == Strategy::kTour && !watch_progress(robot, d)) {
    // Chosen again and again for progress_timeout_s without getting any closer: given up, and
    // so is what of it lies in the window out of the search's reach; the choice is made again.
    unreachable_.add(d.goal);
    give_up_unreached_near(d.goal, start);
    unreachable_live_.clear();
    chosen = choose();
    if (chosen) watch_progress(robot, d);
  }
  return chosen;
}

bool ExplorationCore::choose_nearest(std::optional<map::CellIndex> start,
                                     const control::Pose2& robot,
                                     std::optional<map::CellIndex> robot_cell, bool continuing,
                                     Decision& d) {
  const NearestConfig& nc = config_.nearest;
  Pricing pricing = price_frontiers(start, robot);
  // explore_lite's blacklist: a goal whose cost has not fallen by progress_min_m within
  // progress_timeout_s is given up.
  if (continuing && nearest_.goal >= 0) {
    const auto it =
        std::find_if(pricing.candidates.begin(), pricing.candidates.end(),
                     [&](const PricedFrontier& c) { return c.frontier->id == nearest_.goal; });
    if (it != pricing.candidates.end() && it->cost < nearest_.best_cost - nc.progress_min_m) {
      nearest_.best_cost = it->cost;
      nearest_.progress_s = last_decision_s_;
    } else if (it != pricing.candidates.end() &&
               last_decision_s_ - nearest_.progress_s >= nc.progress_timeout_s) {
      unreachable_.add(travel_target_position_);
      pricing.candidates.erase(it);
      nearest_.goal = -1;
    }
  }
  const PricedFrontier* best = nullptr;
  double best_score = kInf;
  for (const PricedFrontier& c : pricing.candidates) {
    const double size_m = static_cast<double>(c.frontier->cells.size()) * geometry_.resolution();
    const double score = nc.potential_scale * c.cost - nc.gain_scale * size_m;
    if (score < best_score) {  // candidates are in id order: ties to the lower id
      best_score = score;
      best = &c;
    }
  }
  if (best == nullptr) return false;
  if (best->frontier->id != nearest_.goal) {
    nearest_.goal = best->frontier->id;
    nearest_.best_cost = best->cost;
    nearest_.progress_s = last_decision_s_;
  }
  drive_to(*best, pricing, robot, robot_cell, d);
  return true;
}

bool ExplorationCore::choose_tour(std::optional<map::CellIndex> start, const control::Pose2& robot,
                                  std::optional<map::CellIndex> robot_cell, bool continuing,
                                  Decision& d) {
  Pricing pricing = price_frontiers(start, robot);
  tour_.stops.clear();
  if (pricing.candidates.empty()) return false;
  // The stops: the nearest max_stops candidates (the others wait for a later tour).
  std::vector<const PricedFrontier*> stops;
  for (const PricedFrontier& c : pricing.candidates) stops.push_back(&c);
  std::stable_sort(
      stops.begin(), stops.end(),
      [](const PricedFrontier* a, const PricedFrontier* b) { return a->cost < b->cost; });
  if (stops.size() > static_cast<std::size_t>(config_.tour.max_stops)) {
    stops.resize(static_cast<std::size_t>(config_.tour.max_stops));
  }
  const std::size_t n = stops.size();
  std::vector<double> from_start(n), between(n * n, 0.0);
  // Between two stops: the route between their anchors, plus the straight lines from the
  // anchors to the frontiers; without a route, the straight line between two in the window.
  const std::vector<RouteNode>& nodes = route_.nodes();
  for (std::size_t i = 0; i < n; ++i) {
    from_start[i] = stops[i]->cost;
    if (config_.tour.price_turns) from_start[i] += turn_cost(*stops[i], pricing.route, robot);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const RememberedFrontier& a = *stops[i]->frontier;
    RouteGraph::ShortestPaths sp;
    if (a.anchor >= 0) {
      const std::vector<int> source{a.anchor};
      const std::vector<double> zero{0.0};
      sp = route_.shortest_paths(source, zero);
    }
    for (std::size_t j = i + 1; j < n; ++j) {
      const RememberedFrontier& b = *stops[j]->frontier;
      double c = kInf;
      if (a.anchor >= 0 && b.anchor >= 0) {
        c = distance(a.position, nodes[static_cast<std::size_t>(a.anchor)].position) +
            sp.dist[static_cast<std::size_t>(b.anchor)] +
            distance(b.position, nodes[static_cast<std::size_t>(b.anchor)].position);
      }
      if (!std::isfinite(c) && a.live && b.live) c = distance(a.position, b.position);
      between[i * n + j] = between[j * n + i] = c;
    }
  }
  const OpenTour tour = open_tour(from_start, between);
  std::size_t first = static_cast<std::size_t>(tour.order.front());
  // A path under way keeps its target while the tour that starts with it costs at most a little
  // more than the best one: each tour starts where the robot stands, and without the margin two
  // nearly equal tours flip the robot to and fro every T_exp.
  if (continuing) {
    for (std::size_t k = 0; k < tour.order.size(); ++k) {
      const std::size_t s = static_cast<std::size_t>(tour.order[k]);
      if (distance(stops[s]->frontier->position, travel_target_position_) >
          config_.memory.frontier_merge_distance_m) {
        continue;
      }
      std::vector<int> kept = tour.order;
      std::rotate(kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(k),
                  kept.begin() + static_cast<std::ptrdiff_t>(k) + 1);
      if (open_tour_cost(from_start, between, kept) <= 1.05 * tour.cost + 2.0) first = s;
      break;
    }
  }
  for (const int s : tour.order) {
    tour_.stops.push_back(stops[static_cast<std::size_t>(s)]->frontier->position);
  }
  // A travel under way to the same frontier goes on along its path: planned afresh from where
  // the robot stands, the route may begin at an entry node behind it, and the robot shuttled
  // between that node and the point T_exp had brought it to (as for the paper's travels).
  if (continuing && mode_ == DecisionKind::kTravel && !stops[first]->through_window &&
      keep_travel(stops[first]->frontier->position, stops[first]->cost, d)) {
    return true;
  }
  drive_to(*stops[first], pricing, robot, robot_cell, d);
  return true;
}

double ExplorationCore::turn_cost(const PricedFrontier& c, const RoutePricing& pricing,
                                  const control::Pose2& robot) const {
  // Where the drive sets off: the window search's path to the frontier, or to the last route
  // node the window search reaches on the way to its anchor (as route_waypoints drives it), or
  // without one the straight line to the first node of the route.
  const map::Point2 here{robot.x, robot.y};
  std::optional<map::CellIndex> first_leg_end;
  std::optional<map::Point2> towards;
  if (c.through_window) {
    first_leg_end = c.frontier->cell;
  } else if (c.frontier->anchor >= 0) {
    const std::vector<int> route = RouteGraph::route_to(pricing.route, c.frontier->anchor);
    const std::size_t last_local = last_window_node(route, pricing);
    if (last_local < route.size()) {
      first_leg_end = pricing.local_cell[static_cast<std::size_t>(route[last_local])];
    } else if (!route.empty()) {
      towards = route_.nodes()[static_cast<std::size_t>(route.front())].position;
    }
  }
  if (first_leg_end) {
    const std::vector<map::CellIndex> cells = planner_.path_to(layers_, *first_leg_end);
    for (const map::CellIndex cell : cells) {
      towards = geometry_.centre_of(cell);
      if (distance(*towards, here) >= 1.0) break;
    }
  }
  if (!towards || distance(*towards, here) < 1e-9) return 0.0;
  const control::FollowerConfig& f = config_.follower;
  const double turn =
      std::abs(angle_between(std::atan2(towards->y - robot.y, towards->x - robot.x), robot.yaw));
  double cost = turn / f.max_angular_radps * f.max_speed_mps;
  if (turn > f.turn_in_place_angle_rad) cost += 2.0 * f.slow_down_distance_m;
  return cost;
}

bool ExplorationCore::in_sight(map::Point2 from, map::Point2 to) const {
  // Every cell between, beyond the disc the sensor never sees, is known ground the robot could
  // stand on: nothing in the way (a wall at a corner, a rise) hid what lies beyond the frontier.
  const map::CellIndex target = geometry_.index_of(to.x, to.y);
  const double blind = config_.tour.min_range_m;
  return for_each_cell_on_segment(geometry_, from, to, [&](map::CellIndex c) {
    if (c == target) return true;
    if (distance(geometry_.centre_of(c), from) < blind) return true;
    if (!layers_.contains(c)) return false;
    const std::uint8_t t = layers_.traversable[layers_.offset(c)];
    return t == terrain::kTraversable || t == terrain::kBridged;
  });
}

void ExplorationCore::count_looks(const control::Pose2& robot) {
  const TourConfig& tc = config_.tour;
  if (tc.close_after_looks <= 0) return;
  const map::Point2 here{robot.x, robot.y};
  if (tour_.last_look_at && distance(*tour_.last_look_at, here) < tc.look_spacing_m) return;
  tour_.last_look_at = here;
  std::vector<std::pair<int, TourState::Looks>> next;
  for (const RememberedFrontier& f : memory_.frontiers()) {
    if (!f.live) continue;
    const auto it = std::lower_bound(tour_.looks.begin(), tour_.looks.end(), f.id,
                                     [](const auto& e, int id) { return e.first < id; });
    TourState::Looks l =
        it != tour_.looks.end() && it->first == f.id ? it->second : TourState::Looks{};
    const double range = distance(here, f.position);
    const double bearing = std::atan2(f.position.y - robot.y, f.position.x - robot.x);
    const bool looked = range >= tc.min_range_m && range <= tc.max_range_m &&
                        std::abs(angle_between(bearing, robot.yaw)) <= 0.5 * tc.field_of_view_rad &&
                        in_sight(here, f.position);
    if (looked) {
      // A frontier that shrank or grew since the looks began is being resolved: they begin again.
      const std::size_t size = f.cells.size();
      const std::size_t change = size > l.size ? size - l.size : l.size - size;
      if (l.count == 0 || 4 * change > l.size + 8) l = TourState::Looks{0, size};
      ++l.count;
      if (l.count >= tc.close_after_looks) {
        closed_.add(f.position);
        continue;
      }
    }
    if (l.count > 0) next.emplace_back(f.id, l);
  }
  tour_.looks = std::move(next);
}

}  // namespace burrow::explore
