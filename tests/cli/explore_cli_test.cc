// `burrow explore` as a user runs it: outputs, determinism, and the same map on every storage.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_helpers.h"

namespace burrow::testing {
namespace {

// report.json without the fields that measure wall-clock time or the heap.
nlohmann::json without_wall_clock(nlohmann::json r) {
  r.erase("wall_time_s");
  r.erase("steps");
  // The map's memory is the allocator's block sizes (malloc_usable_size), which depend on the
  // heap's layout: one more character in the output folder's name changed it by 16 bytes.
  r["map"].erase("memory_bytes");
  r["map"].erase("bytes_per_known_cell");
  // Autosaves come every so many seconds of wall-clock time: a mission slowed by a loaded
  // machine saves more often.
  r.erase("autosaves");
  // The series' memory columns depend on the storage, its latency and RSS on the machine: keep
  // what the simulation decides (time, known cells, distance).
  for (auto& row : r["series"]) row = nlohmann::json::array({row[0], row[1], row[5]});
  return r;
}

const char* kShortMission =
    "explore --world demo_tunnel --robot wheeled --max-sim-time 40 --seed 3";

TEST(ExploreCli, WritesEveryOutputWithTheReportFields) {
  const auto dir = fresh_dir("explore_outputs");
  const auto r = run_burrow(std::string(kShortMission) + " --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"report.json", "report.html", "map.npy", "map_variance.npy", "map.png",
                        "trajectory.csv", "goals.csv", "map.burrow"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
    EXPECT_GT(std::filesystem::file_size(dir / f), 0u) << f;
  }
  const auto rep = read_json(dir / "report.json");
  for (const char* k : {"world", "robot", "storage", "seed", "sim_time_s", "wall_time_s",
                        "distance_m", "explored_area_m2", "reachable_area_m2", "coverage",
                        "termination", "map", "steps", "local_budget_hits", "coverage_curve"}) {
    EXPECT_TRUE(rep.contains(k)) << k;
  }
  for (const char* k : {"known_cells", "memory_bytes", "bytes_per_known_cell", "checksum"}) {
    EXPECT_TRUE(rep["map"].contains(k)) << k;
  }
  for (const char* step : {"insert", "window_update", "traversability", "growing", "cost_map",
                           "frontiers", "clustering", "planning"}) {
    ASSERT_TRUE(rep["steps"].contains(step)) << step;
    for (const char* k : {"mean_ms", "p95_ms", "max_ms", "count"}) {
      EXPECT_TRUE(rep["steps"][step].contains(k)) << step << " " << k;
    }
  }
  EXPECT_EQ(rep["world"], "demo_tunnel");
  EXPECT_EQ(rep["robot"], "wheeled");
  EXPECT_EQ(rep["storage"], "tiled");
  EXPECT_GT(rep["coverage"].get<double>(), 0.05);
  EXPECT_LE(rep["coverage"].get<double>(), 1.0);
  EXPECT_GT(rep["distance_m"].get<double>(), 1.0);
  EXPECT_GT(rep["reachable_area_m2"].get<double>(), 50.0);
  EXPECT_GT(rep["coverage_curve"].size(), 5u);
  // What was missed is what coverage lacks, and its regions lie inside it, largest first, each
  // with its centre inside its bounds.
  const double reachable = rep["reachable_area_m2"].get<double>();
  const double missed = rep["missed_area_m2"].get<double>();
  EXPECT_NEAR(missed, reachable * (1.0 - rep["coverage"].get<double>()), 1e-6 * reachable);
  EXPECT_NEAR(missed + rep["explored_area_m2"].get<double>(), reachable, 1e-6 * reachable);
  double listed = 0.0, previous = INFINITY;
  for (const auto& m : rep["missed_regions"]) {
    const double area = m["area_m2"].get<double>();
    EXPECT_GT(area, 0.0);
    EXPECT_LE(area, previous);
    previous = area;
    listed += area;
    const auto& b = m["bounds_m"];
    EXPECT_GE(m["x"].get<double>(), b[0].get<double>());
    EXPECT_LE(m["x"].get<double>(), b[2].get<double>());
    EXPECT_GE(m["y"].get<double>(), b[1].get<double>());
    EXPECT_LE(m["y"].get<double>(), b[3].get<double>());
  }
  EXPECT_LE(rep["missed_regions"].size(), 10u);
  EXPECT_LE(listed, missed + 1e-9);
  // Of the missed ground, what the sensor measured: within the missed area, at least the
  // observed ground the map lacks (observed coverage above coverage), and what the sensor never
  // measured is within the unobserved share.
  const double missed_observed = rep["missed_observed_area_m2"].get<double>();
  const double observed_coverage = rep["observed_coverage"].get<double>();
  EXPECT_GE(missed_observed, 0.0);
  EXPECT_LE(missed_observed, missed + 1e-9);
  EXPECT_GE(missed_observed,
            reachable * (observed_coverage - rep["coverage"].get<double>()) - 1e-6 * reachable);
  EXPECT_LE(missed - missed_observed, reachable * (1.0 - observed_coverage) + 1e-6 * reachable);
  for (const auto& m : rep["missed_regions"]) {
    EXPECT_GE(m["observed_area_m2"].get<double>(), 0.0);
    EXPECT_LE(m["observed_area_m2"].get<double>(), m["area_m2"].get<double>());
  }
  EXPECT_EQ(rep["missed_regions"].empty(), missed == 0.0);
  // What the sensor measured, placed with the true pose, and the drift that separates the two.
  EXPECT_GT(rep["observed_coverage"].get<double>(), 0.05);
  EXPECT_LE(rep["observed_coverage"].get<double>(), 1.0);
  const auto& loc = rep["localization"];
  EXPECT_GT(loc["position_error_m"].get<double>(), 0.0);
  EXPECT_GE(loc["max_position_error_m"].get<double>(), loc["position_error_m"].get<double>());
  EXPECT_TRUE(loc["yaw_error_rad"].is_number());
  EXPECT_NE(slurp(dir / "report.html").find("id=\"observed\""), std::string::npos);
  const auto& seen_curve = rep["observed_coverage_curve"];
  ASSERT_EQ(seen_curve.size(), rep["coverage_curve"].size());
  for (std::size_t k = 0; k < seen_curve.size(); ++k) {
    EXPECT_EQ(seen_curve[k][0], rep["coverage_curve"][k][0]) << k;
    if (k > 0) {
      EXPECT_GE(seen_curve[k][1].get<double>(), seen_curve[k - 1][1].get<double>()) << k;
    }
  }
  EXPECT_EQ(seen_curve.back()[1].get<double>(), rep["observed_coverage"].get<double>());
  // The goals by kind: at most one per decision, a local goal first of all (the map starts
  // around the robot), and the last one within the mission.
  const auto& goals = rep["goals_by_kind"];
  const auto chosen = goals["local_goal"].get<std::int64_t>() +
                      goals["approach"].get<std::int64_t>() + goals["travel"].get<std::int64_t>();
  EXPECT_GE(goals["local_goal"].get<std::int64_t>(), 1);
  EXPECT_LE(chosen, rep["decisions"].get<std::int64_t>());
  EXPECT_LE(goals["last_local_goal_s"].get<double>(), rep["sim_time_s"].get<double>());
  const std::string kinds[] = {"no_reachable_goal", "time_limit", "stuck"};
  EXPECT_NE(std::find(std::begin(kinds), std::end(kinds), rep["termination"]), std::end(kinds));
  const std::string csv = slurp(dir / "trajectory.csv");
  EXPECT_EQ(csv.rfind("t,x,y,z,yaw,", 0), 0u);
  // goals.csv: one row per goal chosen, as many as goals_by_kind counts, in time order.
  std::istringstream goal_rows(slurp(dir / "goals.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(goal_rows, line));
  EXPECT_EQ(line, "t,kind,goal_x,goal_y,cost,frontier_id,kept_path,trigger");
  std::int64_t rows = 0;
  double last_t = -1.0;
  while (std::getline(goal_rows, line)) {
    // The trigger, last: the first decision is the first; the others were due for a reason.
    const std::string trigger = line.substr(line.rfind(',') + 1);
    if (rows == 0) {
      EXPECT_EQ(trigger, "first") << line;
    } else {
      EXPECT_TRUE(trigger == "blocked" || trigger == "path_done" || trigger == "arriving" ||
                  trigger == "period")
          << line;
    }
    ++rows;
    const double t = std::stod(line.substr(0, line.find(',')));
    EXPECT_GE(t, last_t) << line;
    last_t = t;
    const std::string kind =
        line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) - line.find(',') - 1);
    EXPECT_TRUE(kind == "local_goal" || kind == "approach" || kind == "travel") << line;
  }
  EXPECT_EQ(rows, chosen);
}

TEST(ExploreCli, SameSeedSameReportAndEveryStorageTheSameMap) {
  nlohmann::json first;
  for (const char* storage : {"tiled", "tiled", "grid", "quadtree", "cached_quadtree"}) {
    const auto dir = fresh_dir(std::string("explore_") + storage);
    const auto r =
        run_burrow(std::string(kShortMission) + " --storage " + storage + " --out " + dir.string());
    ASSERT_EQ(r.exit_code, 0) << storage << ": " << r.err;
    auto rep = without_wall_clock(read_json(dir / "report.json"));
    if (first.is_null()) {
      first = rep;
      continue;
    }
    // Everything but the storage's own memory figures is the same mission.
    EXPECT_EQ(rep["map"]["checksum"], first["map"]["checksum"]) << storage;
    EXPECT_EQ(rep["map"]["known_cells"], first["map"]["known_cells"]) << storage;
    rep["storage"] = first["storage"];
    rep["map"]["memory_bytes"] = first["map"]["memory_bytes"];
    rep["map"]["bytes_per_known_cell"] = first["map"]["bytes_per_known_cell"];
    EXPECT_EQ(rep, first) << storage;
  }
}

TEST(ExploreCli, FusionConflictRuleIsOnByDefaultAndCanBeTurnedOff) {
  const auto on = fresh_dir("explore_conflict_on");
  const auto off = fresh_dir("explore_conflict_off");
  auto r = run_burrow(std::string(kShortMission) + " --out " + on.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_burrow(std::string(kShortMission) + " --fusion-conflict-sigmas 0 --out " + off.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rep_on = read_json(on / "report.json");
  const auto rep_off = read_json(off / "report.json");
  EXPECT_EQ(rep_on["fusion"]["conflict_sigmas"].get<double>(), 3.0);
  EXPECT_EQ(rep_on["approach_radius_m"].get<double>(), 2.5);        // the explorer's default
  EXPECT_EQ(rep_on["approach_wide_radius_m"].get<double>(), 10.0);  // the explorer's default
  EXPECT_EQ(rep_on["frontier_min_cells"].get<int>(), 1);            // every frontier group
  EXPECT_EQ(rep_on["travel_min_cells"].get<int>(), 1);              // travels to every one
  EXPECT_GT(rep_on["fusion"]["conflicts"].get<std::int64_t>(), 0);
  EXPECT_EQ(rep_off["fusion"]["conflict_sigmas"].get<double>(), 0.0);
  EXPECT_EQ(rep_off["fusion"]["conflicts"].get<std::int64_t>(), 0);
  // The rule changes the map (the demo's ramps and walls give conflicts from the first scans).
  EXPECT_NE(rep_on["map"]["checksum"], rep_off["map"]["checksum"]);
}

TEST(ExploreCli, WithoutDriftTheObservedCoverageIsTheCoverage) {
  // The map's cells are the measured ones; with the true pose they are placed where they are
  // observed, so the two coverages count the same cells.
  const auto dir = fresh_dir("explore_observed_perfect");
  const auto r =
      run_burrow(std::string(kShortMission) + " --perfect-localization --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rep = read_json(dir / "report.json");
  EXPECT_GT(rep["coverage"].get<double>(), 0.05);
  EXPECT_EQ(rep["observed_coverage"].get<double>(), rep["coverage"].get<double>());
  // The same cells, not only as many: nothing the map lacks was measured.
  EXPECT_GT(rep["missed_area_m2"].get<double>(), 0.0);
  EXPECT_EQ(rep["missed_observed_area_m2"].get<double>(), 0.0);
  EXPECT_EQ(rep["localization"]["max_position_error_m"].get<double>(), 0.0);
  EXPECT_EQ(rep["localization"]["yaw_error_rad"].get<double>(), 0.0);
}

TEST(ExploreCli, DriftSeedAndScaleChangeTheDriftAlone) {
  auto mission = [](const std::string& name, const std::string& options) {
    const auto dir = fresh_dir(name);
    const auto r =
        run_burrow(std::string(kShortMission) + " " + options + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 0) << options << ": " << r.err;
    return without_wall_clock(read_json(dir / "report.json"));
  };
  const auto plain = mission("explore_drift_plain", "");
  EXPECT_EQ(plain["drift"]["seed"].get<std::uint64_t>(), 3u);  // the mission's seed
  EXPECT_EQ(plain["drift"]["scale"].get<double>(), 1.0);
  // The mission's own seed given as the drift seed is the same mission.
  EXPECT_EQ(mission("explore_drift_same", "--drift-seed 3"), plain);
  // Another drift seed: the same world, another drift.
  const auto other = mission("explore_drift_other", "--drift-seed 8");
  EXPECT_EQ(other["drift"]["seed"].get<std::uint64_t>(), 8u);
  EXPECT_EQ(other["reachable_area_m2"], plain["reachable_area_m2"]);
  EXPECT_GT(plain["localization"]["max_position_error_m"].get<double>(), 0.0);
  EXPECT_NE(other["localization"]["max_position_error_m"],
            plain["localization"]["max_position_error_m"]);
  // No drift at all is the true pose: the map of --perfect-localization.
  const auto none = mission("explore_drift_none", "--drift-scale 0");
  const auto perfect = mission("explore_drift_perfect", "--perfect-localization");
  EXPECT_EQ(none["drift"]["scale"].get<double>(), 0.0);
  EXPECT_EQ(none["localization"]["max_position_error_m"].get<double>(), 0.0);
  EXPECT_EQ(none["map"]["checksum"], perfect["map"]["checksum"]);
  EXPECT_NE(none["map"]["checksum"], plain["map"]["checksum"]);
}

TEST(ExploreCli, ApproachRadiiAreTheExplorersUnlessGiven) {
  // The defaults are checked in FusionConflictRuleIsOnByDefaultAndCanBeTurnedOff's mission.
  const auto dir = fresh_dir("explore_approach_radii");
  const auto r = run_burrow(std::string(kShortMission) +
                            " --approach-radius 7.5 --approach-wide-radius 12 --frontier-min-cells "
                            "4 --travel-min-cells 6 --out " +
                            dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rep = read_json(dir / "report.json");
  EXPECT_EQ(rep["approach_radius_m"].get<double>(), 7.5);
  EXPECT_EQ(rep["approach_wide_radius_m"].get<double>(), 12.0);
  EXPECT_EQ(rep["frontier_min_cells"].get<int>(), 4);
  EXPECT_EQ(rep["travel_min_cells"].get<int>(), 6);
}

// T_q of a [[t, value], ...] curve by its definition: the first sample at or above q.
std::optional<double> first_time_at_or_above(const nlohmann::json& curve, double q) {
  for (const auto& p : curve) {
    if (p[1].get<double>() >= q) return p[0].get<double>();
  }
  return std::nullopt;
}

TEST(ExploreCli, EachStrategyExploresTheDemoAndReportsItsEfficiency) {
  for (const char* strategy : {"paper", "nearest", "tour"}) {
    const auto dir = fresh_dir(std::string("explore_strategy_") + strategy);
    const auto r =
        run_burrow(std::string("explore --world demo_tunnel --max-sim-time 600 ") +
                   "--autosave-period 0 --strategy " + strategy + " --out " + dir.string());
    ASSERT_EQ(r.exit_code, 0) << strategy << ": " << r.err;
    const auto rep = read_json(dir / "report.json");
    EXPECT_EQ(rep["strategy"], strategy);
    // Paths are driven round their corners by default except for the paper's rule.
    EXPECT_EQ(rep["smooth_paths"].get<bool>(), std::string(strategy) != "paper");
    EXPECT_EQ(rep["tour_close_looks"].get<int>(), 16);      // the explorer's default
    EXPECT_EQ(rep["early_decision_m"].get<double>(), 0.0);  // a stop at every local goal
    EXPECT_EQ(rep["termination"], "no_reachable_goal") << strategy;
    EXPECT_GE(rep["observed_coverage"].get<double>(), 0.99) << strategy;
    // The efficiency object against the curves it summarises.
    const auto& e = rep["efficiency"];
    const auto& curve = rep["coverage_curve"];
    const auto& observed = rep["observed_coverage_curve"];
    const auto& distance = rep["distance_curve"];
    ASSERT_EQ(distance.size(), curve.size());
    const std::pair<const char*, double> thresholds[] = {{"50", 0.5}, {"90", 0.9}, {"99", 0.99}};
    for (const auto& [name, q] : thresholds) {
      for (const auto& [key, c] :
           {std::pair{"coverage", &curve}, {"observed_coverage", &observed}}) {
        const auto t = first_time_at_or_above(*c, q);
        const auto& field = e[key][std::string("t") + name + "_s"];
        ASSERT_EQ(t.has_value(), !field.is_null()) << strategy << " " << key << " T" << name;
        if (!t) continue;
        EXPECT_EQ(field.get<double>(), *t) << strategy << " " << key << " T" << name;
        for (const auto& p : distance) {
          if (p[0].get<double>() == *t) {
            EXPECT_EQ(e[key][std::string("distance_t") + name + "_m"], p[1]);
          }
        }
      }
    }
    EXPECT_EQ(e["end_s"], rep["sim_time_s"]);
    EXPECT_EQ(e["end_distance_m"], rep["distance_m"]);
    EXPECT_DOUBLE_EQ(
        e["end_over_t99_observed"].get<double>(),
        rep["sim_time_s"].get<double>() / e["observed_coverage"]["t99_s"].get<double>());
    // The last line names the strategy and the observed T90, T99 and the end.
    const std::string t99 =
        std::to_string(std::lround(e["observed_coverage"]["t99_s"].get<double>())) + " s";
    EXPECT_NE(r.out.find(std::string(", ") + strategy + ": no_reachable_goal"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("T99 " + t99 + " (observed)"), std::string::npos) << r.out;
  }
  auto r = run_burrow("explore --max-sim-time 5 --strategy greedy");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("strategy"), std::string::npos) << r.err;
  r = run_burrow("explore --max-sim-time 5 --strategy tour --local-only");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--local-only"), std::string::npos) << r.err;
  // Without --strategy a mission runs the tour; with --local-only, the paper's rule (the
  // only one that runs without the global memory).
  for (const auto& [args, expected] : {std::pair{"", "tour"}, {"--local-only", "paper"}}) {
    const auto dir = fresh_dir("explore_default_strategy");
    r = run_burrow(std::string("explore --max-sim-time 5 --autosave-period 0 ") + args + " --out " +
                   dir.string());
    ASSERT_EQ(r.exit_code, 0) << args << ": " << r.err;
    EXPECT_EQ(read_json(dir / "report.json")["strategy"], expected) << args;
  }
  // --early-decision reaches the explorer (report.json); a negative or non-finite distance is
  // a usage error.
  const auto early = fresh_dir("explore_early_decision");
  r = run_burrow(
      "explore --max-sim-time 20 --autosave-period 0 --strategy tour "
      "--early-decision 1.1 --out " +
      early.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_json(early / "report.json")["early_decision_m"].get<double>(), 1.1);
  for (const char* bad : {"-1", "nan", "inf"}) {
    r = run_burrow(std::string("explore --max-sim-time 5 --early-decision ") + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--early-decision"), std::string::npos) << bad << ": " << r.err;
  }
  // --two-way, --lookahead and --tour-price-turns reach the explorer (report.json); two-way
  // driving is refused for a robot whose camera looks ahead only.
  const auto two_way = fresh_dir("explore_two_way");
  r = run_burrow(
      "explore --max-sim-time 20 --autosave-period 0 --strategy tour --two-way --lookahead 0.6 "
      "--tour-price-turns --out " +
      two_way.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json rep = read_json(two_way / "report.json");
  EXPECT_TRUE(rep["two_way"].get<bool>());
  EXPECT_TRUE(rep["tour_price_turns"].get<bool>());
  EXPECT_EQ(rep["follower_lookahead_m"].get<double>(), 0.6);
  r = run_burrow("explore --max-sim-time 5 --robot hexapod --two-way --out " + two_way.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("two_way"), std::string::npos) << r.err;
  r = run_burrow("explore --max-sim-time 5 --lookahead -1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--lookahead"), std::string::npos) << r.err;
}

TEST(ExploreCli, BadOptionsAreUsageErrors) {
  auto r = run_burrow("explore --world no_such_world --max-sim-time 5 --out /tmp/x_burrow");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no_such_world"), std::string::npos) << r.err;
  r = run_burrow("explore --robot tank");
  EXPECT_EQ(r.exit_code, 2);
  r = run_burrow("explore --storage octree --max-sim-time 5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("octree"), std::string::npos) << r.err;
  r = run_burrow("explore --max-sim-time -3");
  EXPECT_EQ(r.exit_code, 2);
  r = run_burrow("explore --up sideways --max-sim-time 5");
  EXPECT_EQ(r.exit_code, 2);
  for (const char* bad :
       {"--drift-scale -1", "--drift-scale nan", "--drift-seed -1", "--frontier-min-cells 0",
        "--travel-min-cells 0", "--tour-close-looks -1", "--smooth-paths maybe"}) {
    r = run_burrow(std::string("explore --max-sim-time 5 ") + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    const std::string name = std::string(bad).substr(2, std::string(bad).find(' ') - 2);
    EXPECT_NE(r.err.find(name), std::string::npos) << bad << ": " << r.err;
  }
}

}  // namespace
}  // namespace burrow::testing
