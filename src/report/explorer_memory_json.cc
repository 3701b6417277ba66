#include "burrow/report/explorer_memory_json.h"

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace burrow::report {
namespace {

using nlohmann::json;

constexpr std::array kDecisionKinds{
    explore::DecisionKind::kWaiting,   explore::DecisionKind::kKeep,
    explore::DecisionKind::kLocalGoal, explore::DecisionKind::kApproach,
    explore::DecisionKind::kTravel,    explore::DecisionKind::kNoReachableGoal};

json point(map::Point2 p) {
  return json::array({p.x, p.y});
}
json cell(map::CellIndex c) {
  return json::array({c.i, c.j});
}

map::Point2 read_point(const json& j) {
  if (!j.is_array() || j.size() != 2) throw std::invalid_argument("a point is [x, y]");
  return {j[0].get<double>(), j[1].get<double>()};
}
map::CellIndex read_cell(const json& j) {
  if (!j.is_array() || j.size() != 2) throw std::invalid_argument("a cell is [i, j]");
  return {j[0].get<std::int32_t>(), j[1].get<std::int32_t>()};
}

json points(const std::vector<map::Point2>& ps) {
  json out = json::array();
  for (const map::Point2& p : ps) out.push_back(point(p));
  return out;
}
std::vector<map::Point2> read_points(const json& j) {
  std::vector<map::Point2> out;
  for (const json& p : j) out.push_back(read_point(p));
  return out;
}

}  // namespace

json explorer_memory_to_json(const explore::ExplorerMemory& m) {
  json frontiers = json::array();
  for (const explore::RememberedFrontier& f : m.frontiers) {
    json cells = json::array();
    for (const map::CellIndex c : f.cells) cells.push_back(cell(c));
    frontiers.push_back({{"id", f.id},
                         {"position", point(f.position)},
                         {"cell", cell(f.cell)},
                         {"cells", std::move(cells)},
                         {"anchor", f.anchor},
                         {"first_seen_s", f.first_seen_s},
                         {"last_seen_s", f.last_seen_s},
                         {"live", f.live}});
  }
  json nodes = json::array();
  for (const explore::RouteNode& n : m.route.nodes) {
    nodes.push_back({{"position", point(n.position)}, {"links", n.links}});
  }
  json cut = json::array();
  for (const explore::RouteGraph::CutLink& c : m.route.pending_repairs) {
    cut.push_back({{"a", c.a}, {"b", c.b}, {"spot", point(c.spot)}, {"radius", c.radius}});
  }
  json cut_links = json::array();
  for (const explore::RouteGraph::CutRecord& c : m.route.cut_links) {
    cut_links.push_back({{"a", c.a}, {"b", c.b}, {"times", c.times}});
  }
  json goals = json::array();
  for (const explore::Decision& d : m.goals) {
    goals.push_back({{"kind", std::string(explore::decision_name(d.kind))},
                     {"time_s", d.time_s},
                     {"start", cell(d.start)},
                     {"goal", point(d.goal)},
                     {"goal_cell", cell(d.goal_cell)},
                     {"cost", d.cost},
                     {"cluster", d.cluster},
                     {"frontier_id", d.frontier_id},
                     {"extended_budget", d.extended_budget},
                     {"kept_path", d.kept_path},
                     {"via_cut_links", d.via_cut_links},
                     {"after_retry", d.after_retry}});
    // Written when known (a decision of a file before the triggers has none), so that such a
    // file reads back to the same bytes.
    if (d.trigger != explore::DecisionTrigger::kNone) {
      goals.back()["trigger"] = std::string(explore::trigger_name(d.trigger));
    }
  }
  return {
      {"frontiers", std::move(frontiers)},
      {"next_frontier_id", m.next_frontier_id},
      {"route",
       {{"nodes", std::move(nodes)},
        {"attached", m.route.attached},
        {"last_clear", point(m.route.last_clear)},
        {"pending_repairs", std::move(cut)},
        {"cut_links", std::move(cut_links)}}},
      {"goal_visits", {{"spots", points(m.goal_visit_spots)}, {"counts", m.goal_visit_counts}}},
      {"unreachable", {{"spots", points(m.unreachable_spots)}, {"counts", m.unreachable_counts}}},
      {"blocked_marks", points(m.blocked_marks)},
      {"closed", {{"spots", points(m.closed_spots)}, {"counts", m.closed_counts}}},
      {"goals", std::move(goals)},
      {"terrain_runs", m.terrain_runs},
      {"decisions", m.decisions},
      {"local_budget_hits", m.local_budget_hits},
      {"border_frontiers_dropped", m.border_frontiers_dropped},
      {"given_up_retries", m.given_up_retries}};
}

explore::ExplorerMemory explorer_memory_from_json(const json& j) {
  explore::ExplorerMemory m;
  std::string field;
  try {
    field = "frontiers";
    for (const json& f : j.at("frontiers")) {
      explore::RememberedFrontier r;
      r.id = f.at("id").get<int>();
      r.position = read_point(f.at("position"));
      r.cell = read_cell(f.at("cell"));
      for (const json& c : f.at("cells")) r.cells.push_back(read_cell(c));
      r.anchor = f.at("anchor").get<int>();
      r.first_seen_s = f.at("first_seen_s").get<double>();
      r.last_seen_s = f.at("last_seen_s").get<double>();
      r.live = f.at("live").get<bool>();
      m.frontiers.push_back(std::move(r));
    }
    field = "next_frontier_id";
    m.next_frontier_id = j.at("next_frontier_id").get<int>();
    field = "route";
    const json& route = j.at("route");
    for (const json& n : route.at("nodes")) {
      m.route.nodes.push_back(
          {read_point(n.at("position")), n.at("links").get<std::vector<int>>()});
    }
    m.route.attached = route.at("attached").get<int>();
    m.route.last_clear = read_point(route.at("last_clear"));
    for (const json& c : route.at("pending_repairs")) {
      m.route.pending_repairs.push_back({c.at("a").get<int>(), c.at("b").get<int>(),
                                         read_point(c.at("spot")), c.at("radius").get<double>()});
    }
    // Written since cut links are tried again as a last resort; none before.
    if (route.contains("cut_links")) {
      for (const json& c : route.at("cut_links")) {
        m.route.cut_links.push_back(
            {c.at("a").get<int>(), c.at("b").get<int>(), c.at("times").get<int>()});
      }
    }
    field = "goal_visits";
    m.goal_visit_spots = read_points(j.at("goal_visits").at("spots"));
    m.goal_visit_counts = j.at("goal_visits").at("counts").get<std::vector<int>>();
    field = "unreachable";
    m.unreachable_spots = read_points(j.at("unreachable").at("spots"));
    m.unreachable_counts = j.at("unreachable").at("counts").get<std::vector<int>>();
    field = "blocked_marks";
    m.blocked_marks = read_points(j.at("blocked_marks"));
    // Written since the tour strategy closes frontiers; none before.
    field = "closed";
    if (j.contains("closed")) {
      m.closed_spots = read_points(j.at("closed").at("spots"));
      m.closed_counts = j.at("closed").at("counts").get<std::vector<int>>();
    }
    field = "goals";
    for (const json& g : j.at("goals")) {
      explore::Decision d;
      const std::string kind = g.at("kind").get<std::string>();
      bool known = false;
      for (const explore::DecisionKind k : kDecisionKinds) {
        if (explore::decision_name(k) == kind) {
          d.kind = k;
          known = true;
        }
      }
      if (!known) throw std::invalid_argument("unknown decision kind '" + kind + "'");
      d.time_s = g.at("time_s").get<double>();
      d.start = read_cell(g.at("start"));
      d.goal = read_point(g.at("goal"));
      d.goal_cell = read_cell(g.at("goal_cell"));
      d.cost = g.at("cost").get<double>();
      d.cluster = g.at("cluster").get<int>();
      d.frontier_id = g.at("frontier_id").get<int>();
      d.extended_budget = g.at("extended_budget").get<bool>();
      // Written since the travel rule that keeps a path being driven; false before it.
      d.kept_path = g.contains("kept_path") ? g.at("kept_path").get<bool>() : false;
      d.via_cut_links = g.contains("via_cut_links") ? g.at("via_cut_links").get<bool>() : false;
      // Written since what was given up may be retried; false (none) before.
      d.after_retry = g.contains("after_retry") ? g.at("after_retry").get<bool>() : false;
      // Written since decisions name their trigger; none before.
      if (g.contains("trigger")) {
        const std::string name = g.at("trigger").get<std::string>();
        const std::optional<explore::DecisionTrigger> t = explore::parse_trigger(name);
        if (!t) throw std::invalid_argument("unknown decision trigger '" + name + "'");
        d.trigger = *t;
      }
      m.goals.push_back(d);
    }
    field = "counters";
    m.terrain_runs = j.at("terrain_runs").get<std::int64_t>();
    m.decisions = j.at("decisions").get<std::int64_t>();
    m.local_budget_hits = j.at("local_budget_hits").get<std::int64_t>();
    m.border_frontiers_dropped = j.at("border_frontiers_dropped").get<std::int64_t>();
    m.given_up_retries = j.contains("given_up_retries") ? j.at("given_up_retries").get<int>() : 0;
  } catch (const json::exception& e) {
    throw std::invalid_argument("explorer memory, " + field + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("explorer memory, " + field + ": " + e.what());
  }
  return m;
}

}  // namespace burrow::report
