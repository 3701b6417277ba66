// The explorer's memory through resume.json: restored exactly, and refused (naming what is
// wrong, changing nothing) when it is not a state a mission can reach.

#include "burrow/report/explorer_memory_json.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>

#include "burrow/explore/exploration_core.h"

namespace burrow::report {
namespace {

using explore::ExplorerMemory;

// A memory with some of everything: a ring of route nodes with chords, frontiers anchored to
// them, spots, marks, decisions of every kind, doubles that need all 17 digits.
ExplorerMemory varied_memory() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-40.0, 40.0);
  ExplorerMemory m;
  const int n = 30;
  for (int k = 0; k < n; ++k) m.route.nodes.push_back({{u(rng), u(rng)}, {}});
  auto link = [&](int a, int b) {
    auto& la = m.route.nodes[static_cast<std::size_t>(a)].links;
    auto& lb = m.route.nodes[static_cast<std::size_t>(b)].links;
    la.insert(std::lower_bound(la.begin(), la.end(), b), b);
    lb.insert(std::lower_bound(lb.begin(), lb.end(), a), a);
  };
  for (int k = 0; k < n; ++k) link(k, (k + 1) % n);
  link(0, 15);
  link(3, 22);
  m.route.attached = 17;
  m.route.last_clear = {u(rng), u(rng)};
  m.route.pending_repairs.push_back({4, 5, {u(rng), u(rng)}, 0.25});
  m.route.cut_links = {{4, 5, 2}, {8, 20, 1}};
  for (int id = 2; id < 40; id += 3) {
    explore::RememberedFrontier f;
    f.id = id;
    f.position = {u(rng), u(rng)};
    f.cell = {id * 3, -id};
    f.cells = {f.cell, {f.cell.i + 1, f.cell.j}, {f.cell.i + 1, f.cell.j + 1}};
    f.anchor = id % 3 == 0 ? -1 : id % n;
    f.first_seen_s = u(rng) + 100.0;
    f.last_seen_s = f.first_seen_s + 0.1;
    f.live = id % 2 == 0;
    m.frontiers.push_back(f);
  }
  m.next_frontier_id = 41;
  m.goal_visit_spots = {{1.0 / 3.0, 2.0 / 7.0}, {u(rng), u(rng)}};
  m.goal_visit_counts = {1, 4};
  m.unreachable_spots = {{u(rng), u(rng)}};
  m.unreachable_counts = {2};
  m.blocked_marks = {{u(rng), u(rng)}, {u(rng), u(rng)}};
  const explore::DecisionKind kinds[] = {
      explore::DecisionKind::kLocalGoal, explore::DecisionKind::kApproach,
      explore::DecisionKind::kTravel, explore::DecisionKind::kNoReachableGoal};
  for (int k = 0; k < 8; ++k) {
    explore::Decision d;
    d.kind = kinds[k % 4];
    d.time_s = 8.0 * k + 0.1;
    d.start = {k, -k};
    d.goal = {u(rng), u(rng)};
    d.goal_cell = {-k, k};
    d.cost = u(rng) + 50.0;
    d.cluster = k;
    d.frontier_id = k % 4 == 2 ? 5 : -1;
    d.extended_budget = k % 3 == 0;
    d.kept_path = k == 2;
    d.via_cut_links = k == 6;
    d.after_retry = k == 7;
    d.trigger = static_cast<explore::DecisionTrigger>(k % 6);
    m.goals.push_back(d);
  }
  m.terrain_runs = 1234;
  m.decisions = 99;
  m.local_budget_hits = 7;
  m.border_frontiers_dropped = 3;
  m.given_up_retries = 1;
  return m;
}

explore::ExplorerConfig config() {
  explore::ExplorerConfig c;
  c.terrain.resolution = 0.1;
  return c;
}

TEST(ExplorerMemoryJson, RoundTripsExactlyThroughTextAndTheCore) {
  const ExplorerMemory m = varied_memory();
  const std::string text = explorer_memory_to_json(m).dump(2);
  const ExplorerMemory back = explorer_memory_from_json(nlohmann::json::parse(text));
  EXPECT_TRUE(back == m);
  explore::ExplorationCore core(config(), map::MapGeometry(0.1));
  core.restore_memory(back);
  EXPECT_TRUE(core.memory_state() == m);
  EXPECT_EQ(core.route_graph().edge_count(), 32u);
  EXPECT_EQ(core.route_graph().attached(), 17);
  EXPECT_EQ(core.memory().next_id(), 41);
  EXPECT_EQ(core.local_budget_hits(), 7);
  EXPECT_EQ(core.given_up_retries(), 1);
  // The restored graph answers queries over its buckets as one built by driving would.
  const map::Point2 p = m.route.nodes[9].position;
  EXPECT_EQ(core.route_graph().nearest_within(p, 0.01), 9);
}

TEST(ExplorerMemoryJson, MemoryWrittenBeforeCutLinkRecordsReadsWithoutThem) {
  // resume.json files written before the cut link records, the travel flags, the retry of
  // what was given up and the decisions' triggers have none of them.
  nlohmann::json j = explorer_memory_to_json(varied_memory());
  j["route"].erase("cut_links");
  j.erase("given_up_retries");
  for (nlohmann::json& g : j["goals"]) {
    g.erase("kept_path");
    g.erase("via_cut_links");
    g.erase("after_retry");
    g.erase("trigger");
  }
  const ExplorerMemory back = explorer_memory_from_json(j);
  EXPECT_TRUE(back.route.cut_links.empty());
  for (const explore::Decision& d : back.goals) {
    EXPECT_FALSE(d.kept_path);
    EXPECT_FALSE(d.via_cut_links);
    EXPECT_FALSE(d.after_retry);
    EXPECT_EQ(d.trigger, explore::DecisionTrigger::kNone);
  }
  EXPECT_EQ(back.given_up_retries, 0);
  ExplorerMemory expected = varied_memory();
  expected.route.cut_links.clear();
  expected.given_up_retries = 0;
  for (explore::Decision& d : expected.goals) {
    d.kept_path = d.via_cut_links = d.after_retry = false;
    d.trigger = explore::DecisionTrigger::kNone;
  }
  EXPECT_TRUE(back == expected);
}

TEST(ExplorerMemoryJson, MalformedFieldsAreNamed) {
  const nlohmann::json good = explorer_memory_to_json(varied_memory());
  auto message = [](const nlohmann::json& j) -> std::string {
    try {
      explorer_memory_from_json(j);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  nlohmann::json j = good;
  j.erase("route");
  EXPECT_NE(message(j).find("route"), std::string::npos) << message(j);
  j = good;
  j["goals"][0]["kind"] = "teleport";
  EXPECT_NE(message(j).find("teleport"), std::string::npos) << message(j);
  j = good;
  j["goals"][0]["trigger"] = "whim";
  EXPECT_NE(message(j).find("whim"), std::string::npos) << message(j);
  j = good;
  j["frontiers"][0]["position"] = nlohmann::json::array({1.0});
  EXPECT_NE(message(j).find("frontiers"), std::string::npos) << message(j);
  j = good;
  j["decisions"] = "many";
  EXPECT_NE(message(j).find("counters"), std::string::npos) << message(j);
}

TEST(ExplorerMemoryJson, UnreachableStatesAreRefusedAndChangeNothing) {
  explore::ExplorationCore core(config(), map::MapGeometry(0.1));
  const ExplorerMemory good = varied_memory();
  core.restore_memory(good);
  auto refused = [&](ExplorerMemory m, const std::string& word) {
    try {
      core.restore_memory(std::move(m));
      ADD_FAILURE() << "accepted; expected a refusal mentioning " << word;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
    EXPECT_TRUE(core.memory_state() == good);
  };
  ExplorerMemory m = good;
  m.route.nodes[2].links = {1};  // 2-3 becomes one-way
  refused(m, "one-way");
  m = good;
  m.route.nodes[4].links.push_back(4);
  refused(m, "link");
  m = good;
  m.route.attached = 30;
  refused(m, "attached");
  m = good;
  m.frontiers[1].anchor = 30;
  refused(m, "anchored");
  m = good;
  m.next_frontier_id = 5;
  refused(m, "FrontierMemory");
  m = good;
  m.goal_visit_counts.pop_back();
  refused(m, "SpotList");
  m = good;
  m.unreachable_counts[0] = 0;
  refused(m, "SpotList");
  m = good;
  m.route.pending_repairs[0].b = 99;
  refused(m, "cut link");
  m = good;
  m.route.cut_links[1].times = 0;
  refused(m, "cut link record");
  m = good;
  m.decisions = -1;
  refused(m, "counter");
  m = good;
  m.blocked_marks[0].x = std::nan("");
  refused(m, "blocked mark");
}

}  // namespace
}  // namespace burrow::report
