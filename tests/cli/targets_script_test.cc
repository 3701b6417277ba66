// scripts/targets as a user runs it: missions run and kept, the table's verdicts, bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_helpers.h"

namespace burrow::testing {
namespace {

namespace fs = std::filesystem;

// The script's progress lines (stdout) and its messages (stderr) are read as one text in `out`.
CommandResult run_targets(const std::string& args) {
  CommandResult r = run_command(std::string("python3 ") + BURROW_SOURCE_DIR +
                                "/scripts/targets --burrow " + BURROW_CLI + " " + args);
  r.out += r.err;
  return r;
}

void write_json(const fs::path& p, const nlohmann::json& j) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << j.dump();
}

// A finished mission's folder as the script leaves it, with the report fields the tables read.
struct FakeMission {
  std::string world = "network";
  int seed = 1;
  double coverage = 0.995;
  std::string termination = "no_reachable_goal";
  std::string robot = "wheeled";
  // "": a mission of a run before strategies, in a folder named as then, whose stamp and report
  // name no strategy.
  std::string strategy = "paper";
  double observed = 1.0;
  double missed_observed = -1.0;  // < 0: not in the report (builds before it)
  // report.json's efficiency.observed_coverage (null: the threshold never reached); with
  // efficiency false, no "efficiency" at all (builds before it).
  bool efficiency = true;
  nlohmann::json t90 = nullptr;
  nlohmann::json t99 = nullptr;
  nlohmann::json distance_t99 = nullptr;
  double end_s = 100.0;                     // efficiency.end_s and sim_time_s
  nlohmann::json coverage_curve = nullptr;  // [[t, coverage], ...]; null: none
};

void fake_mission(const fs::path& runs, const FakeMission& m) {
  const std::string strategy = m.strategy.empty() ? "" : m.strategy + "-";
  const auto d =
      runs / (m.world + "-" + m.robot + "-" + strategy + "s" + std::to_string(m.seed) + "-t20000");
  nlohmann::json stamp = {{"world", m.world},
                          {"robot", m.robot},
                          {"seed", m.seed},
                          {"max_sim_time_s", 20000.0},
                          {"build", "abc1234"},
                          {"exit_code", 0},
                          {"command", "burrow explore ..."}};
  nlohmann::json rep = {{"coverage", m.coverage},
                        {"observed_coverage", m.observed},
                        {"termination", m.termination},
                        {"sim_time_s", m.end_s},
                        {"wall_time_s", 10.0},
                        {"distance_m", 50.0},
                        {"missed_area_m2", 1.5},
                        {"localization", {{"max_position_error_m", 0.5}}},
                        {"map", {{"checksum", "00000000000000aa"}}}};
  if (!m.strategy.empty()) stamp["strategy"] = rep["strategy"] = m.strategy;
  if (m.missed_observed >= 0.0) rep["missed_observed_area_m2"] = m.missed_observed;
  if (m.efficiency) {
    const nlohmann::json ratio =
        m.t99.is_number() ? nlohmann::json(m.end_s / m.t99.get<double>()) : nlohmann::json();
    rep["efficiency"] = {{"coverage", {{"t50_s", nullptr}, {"t90_s", nullptr}, {"t99_s", nullptr}}},
                         {"observed_coverage",
                          {{"t50_s", nullptr},
                           {"t90_s", m.t90},
                           {"t99_s", m.t99},
                           {"distance_t50_m", nullptr},
                           {"distance_t90_m", nullptr},
                           {"distance_t99_m", m.distance_t99}}},
                         {"end_s", m.end_s},
                         {"end_distance_m", 50.0},
                         {"end_over_t99_observed", ratio}};
  }
  if (!m.coverage_curve.is_null()) rep["coverage_curve"] = m.coverage_curve;
  write_json(d / "targets.json", stamp);
  write_json(d / "report.json", rep);
}

// A mission of a run before strategies and efficiency (the paper's strategy).
void fake_mission(const fs::path& runs, const std::string& world, int seed, double coverage,
                  const std::string& termination, double missed_observed = -1.0) {
  fake_mission(runs, {.world = world,
                      .seed = seed,
                      .coverage = coverage,
                      .termination = termination,
                      .strategy = "",
                      .missed_observed = missed_observed,
                      .efficiency = false});
}

// A stand-in for burrow: writes its arguments (args.txt) and the report `report` into its --out
// folder, with %s in the report replaced by the --strategy it was given.
fs::path fake_burrow(const fs::path& dir, const std::string& name, const std::string& report) {
  const auto p = dir / name;
  std::ofstream(p) << R"sh(#!/bin/sh
for a in "$@"; do
  case "$prev" in --out) out=$a ;; --strategy) strategy=$a ;; esac
  prev=$a
done
echo "$@" >"$out/args.txt"
)sh"
                   << "printf '" + report + "' \"$strategy\" >\"$out/report.json\"\n";
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(TargetsScript, TableJudgesEveryMissionByCoverageAndTermination) {
  const auto dir = fresh_dir("targets_table");
  const auto runs = dir / "runs";
  fake_mission(runs, "network", 1, 0.995, "no_reachable_goal", 1.0);
  fake_mission(runs, "network", 2, 0.98999, "no_reachable_goal");  // just below
  fake_mission(runs, "network", 3, 0.9999, "time_limit");
  fake_mission(runs, "network", 4, 0.999, "stuck");
  fake_mission(runs, "network", 5, 0.9899996, "no_reachable_goal");  // rounds to 0.990000
  fake_mission(runs, "outdoor", 1, 0.99, "no_reachable_goal");       // exactly the target
  // A mission burrow failed on is kept in .failed with its stamp: named, not judged.
  write_json(runs / ".failed" / "network-wheeled-s9-t20000" / "targets.json",
             {{"world", "network"}, {"robot", "wheeled"}, {"seed", 9}, {"exit_code", 3}});
  // A folder whose report is damaged, and one whose report lacks fields: no crash.
  write_json(runs / "network-wheeled-s7-t20000" / "targets.json", {{"seed", 7}, {"exit_code", 0}});
  std::ofstream(runs / "network-wheeled-s7-t20000" / "report.json") << "{\"coverage\": 0.9";
  const auto bare = runs / "entrance-hexapod-s1-t20000";
  write_json(bare / "targets.json", {{"world", "entrance"},
                                     {"robot", "hexapod"},
                                     {"seed", 1},
                                     {"max_sim_time_s", 20000.0},
                                     {"exit_code", 0}});
  write_json(bare / "report.json", {{"coverage", nullptr}, {"localization", nullptr}});
  const auto doc = dir / "targets.md";
  const auto r = run_targets("--table-only --runs " + runs.string() + " --doc " + doc.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string t = slurp(doc);
  // The fake missions are of runs before strategies and efficiency: the paper's, without T90,
  // T99 and coverage curve ("-").
  for (const char* part : {
           // Cut, not rounded: neither 0.98999 nor 0.9899996 may read as 0.9900. The observed
           // coverage meets the targets where the termination does.
           "| network | wheeled | paper | 2 | 20000 | no_reachable_goal | 0.9899 | 1.0000 | **no** "
           "| yes | - | - | - | - | - | - | - | 100 |",
           "| network | wheeled | paper | 5 | 20000 | no_reachable_goal | 0.9899 | 1.0000 | **no** "
           "| yes |",
           "| network | wheeled | paper | 1 | 20000 | no_reachable_goal | 0.9950 | 1.0000 | yes | "
           "yes |",
           "| outdoor | wheeled | paper | 1 | 20000 | no_reachable_goal | 0.9900 | 1.0000 | yes | "
           "yes |",
           "| network | wheeled | paper | 3 | 20000 | time_limit | 0.9999 | 1.0000 | **no** | "
           "**no** |",
           "| network | wheeled | paper | 4 | 20000 | stuck | 0.9990 | 1.0000 | **no** | **no** |",
           // The missed ground the sensor measured, where the report has it.
           "| 1.5 | 1.0 | 00000000000000aa | abc1234 |",
           "| 1.5 | - | 00000000000000aa | abc1234 |",
           "| network | wheeled | paper | 20000 | 5 | 1 | 3 | 2 (0.9899, no_reachable_goal), 3 "
           "(0.9999, time_limit), 4 (0.9990, stuck), 5 (0.9899, no_reachable_goal) |",
           "| outdoor | wheeled | paper | 20000 | 1 | 1 | 1 | - |",
           "| entrance | hexapod | paper | 1 | 20000 | - | - | - | **no** | **no** | "
           "- | - | - | - | - | - |",
           // Without T99, no mission ends soon after it.
           "| network | wheeled | 20000 | paper | 5 | - | - | - | no: 1, 2, 3, 4, 5 | - | - | - | "
           "T99 observed: 1, 2, 3, 4, 5; coverage at 3600 s: 1, 2, 3, 4, 5 |",
           "Missions ended `stuck`: 1 of 7.",
           "network-wheeled-s7-t20000 (its targets.json or report.json cannot be read)",
           "network-wheeled-s9-t20000 (exit code 3",
       }) {
    EXPECT_TRUE(has(t, part)) << part << "\n" << t;
  }
  EXPECT_FALSE(has(t, "| network | wheeled | paper | 9 |")) << t;
}

TEST(TargetsScript, TableShowsEachMissionsStrategyAndHowSoonItHadSeenTheGround) {
  const auto dir = fresh_dir("targets_efficiency");
  const auto runs = dir / "runs";
  // Observed coverage first at 0.99 at 1500.4 s, 1234.56 m driven; the end 1700 s is 1.133 of
  // it. Coverage at 3600 s: the last sample at or before it (one a rounding after it counts).
  fake_mission(
      runs,
      {.seed = 1,
       .coverage = 0.98,
       .strategy = "tour",
       .observed = 0.995,
       .t90 = 800.0,
       .t99 = 1500.4,
       .distance_t99 = 1234.56,
       .end_s = 1700.0,
       .coverage_curve = {
           {0.0, 0.1}, {3598.0, 0.8}, {3600.0000000002, 0.85}, {3602.0, 0.9}, {5000.0, 0.98}}});
  // Observed coverage never at 0.99: no T99, no distance to it, no ratio. Ended at 3000 s on its
  // own: its final coverage holds at 3600 s.
  fake_mission(runs, {.seed = 2,
                      .coverage = 0.99,
                      .strategy = "nearest",
                      .observed = 0.97,
                      .t90 = 900.0,
                      .end_s = 3000.0,
                      .coverage_curve = {{2998.0, 0.97}, {3000.0, 0.975}}});
  // Cut by its time limit before 3600 s: its coverage then is not known.
  fake_mission(runs, {.seed = 3,
                      .termination = "time_limit",
                      .strategy = "tour",
                      .end_s = 2000.0,
                      .coverage_curve = {{0.0, 0.0}, {2000.0, 0.5}}});
  // No coverage curve in the report.
  fake_mission(runs, {.seed = 4, .t99 = 900.0, .distance_t99 = 700.0, .end_s = 1000.0});
  const auto doc = dir / "targets.md";
  const auto r = run_targets("--table-only --runs " + runs.string() + " --doc " + doc.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string t = slurp(doc);
  for (
      const char* part : {
          "| world | robot | strategy | seed | time limit s | termination | coverage | observed "
          "coverage | meets | meets, observed | T90 observed s | T99 observed s | distance to T99 "
          "observed m | end / T99 observed | coverage at 3600 s | planning p95 ms | planning max "
          "ms "
          "| sim time s |",
          "| network | wheeled | tour | 1 | 20000 | no_reachable_goal | 0.9800 | 0.9950 | **no** | "
          "yes | 800 | 1500 | 1234.6 | 1.13 | 0.8500 | - | - | 1700 |",
          "| network | wheeled | nearest | 2 | 20000 | no_reachable_goal | 0.9900 | 0.9700 | yes | "
          "**no** | 900 | - | - | - | 0.9750 | - | - | 3000 |",
          "| network | wheeled | tour | 3 | 20000 | time_limit | 0.9950 | 1.0000 | **no** | **no** "
          "| - | - | - | - | - | - | - | 2000 |",
          "| network | wheeled | paper | 4 | 20000 | no_reachable_goal | 0.9950 | 1.0000 | yes | "
          "yes | - | 900 | 700.0 | 1.11 | - | - | - | 1000 |",
          // The summary: a line per strategy.
          "| network | wheeled | paper | 20000 | 1 | 1 | 1 | - |",
          "| network | wheeled | nearest | 20000 | 1 | 1 | 0 | - |",
          "| network | wheeled | tour | 20000 | 2 | 0 | 1 | 1 (0.9800, no_reachable_goal), 3 "
          "(0.9950, time_limit) |",
      }) {
    EXPECT_TRUE(has(t, part)) << part << "\n" << t;
  }
  // Each strategy's missions together, in the order paper, nearest, tour.
  EXPECT_LT(t.find("| paper | 4 |"), t.find("| nearest | 2 |")) << t;
  EXPECT_LT(t.find("| nearest | 2 |"), t.find("| tour | 1 |")) << t;
  EXPECT_LT(t.find("| tour | 1 |"), t.find("| tour | 3 |")) << t;
}

TEST(TargetsScript, StrategiesPerWorldComparesTheirMediansOverTheSeeds) {
  const auto dir = fresh_dir("targets_strategies");
  const auto runs = dir / "runs";
  // A coverage curve of one sample, at 3600 s.
  const auto at_3600 = [](double c) {
    return nlohmann::json::array({nlohmann::json::array({3600.0, c})});
  };
  // network, paper: T99 2000 and 2400 s (median 2200, n 2), never reached on seed 3; distances
  // 1500 and 1900 m (median 1700); end / T99 1.1 and 1.25 (max). Seed 2 ends after
  // 1.15 x 2400 + 60 = 2820 s, seed 3 has no T99: both named. Coverage at 3600 s: 0.9 and 0.8
  // (median 0.85), none for seed 3 (no curve).
  fake_mission(runs, {.seed = 1,
                      .t99 = 2000.0,
                      .distance_t99 = 1500.0,
                      .end_s = 2200.0,
                      .coverage_curve = at_3600(0.9)});
  fake_mission(runs, {.seed = 2,
                      .t99 = 2400.0,
                      .distance_t99 = 1900.0,
                      .end_s = 3000.0,
                      .coverage_curve = at_3600(0.8)});
  fake_mission(runs, {.seed = 3, .end_s = 5000.0});
  // network, tour: T99 1000, 1400, 1200 (median 1200: 1200 / 2200 = 0.545 of the paper's);
  // distances 900, 1000, 1200 (median 1000: 1000 / 1700 = 0.588); end / T99 1.1, 1.143, 1.083
  // (max 1.14); every end by 1.15 T99 + 60 s (1210, 1670, 1440). Coverage at 3600 s median 0.96.
  fake_mission(runs, {.seed = 1,
                      .strategy = "tour",
                      .t99 = 1000.0,
                      .distance_t99 = 900.0,
                      .end_s = 1100.0,
                      .coverage_curve = at_3600(0.95)});
  fake_mission(runs, {.seed = 2,
                      .strategy = "tour",
                      .t99 = 1400.0,
                      .distance_t99 = 1000.0,
                      .end_s = 1600.0,
                      .coverage_curve = at_3600(0.97)});
  fake_mission(runs, {.seed = 3,
                      .strategy = "tour",
                      .t99 = 1200.0,
                      .distance_t99 = 1200.0,
                      .end_s = 1300.0,
                      .coverage_curve = at_3600(0.96)});
  // network, nearest, one seed: 1800 / 2200 = 0.818 and 1400 / 1700 = 0.824 of the paper's; it
  // ends at 2500 s, after 1.15 x 1800 + 60 = 2130 s (end / T99 1.389).
  fake_mission(runs, {.seed = 1,
                      .strategy = "nearest",
                      .t99 = 1800.0,
                      .distance_t99 = 1400.0,
                      .end_s = 2500.0,
                      .coverage_curve = {{3598.0, 0.93}, {3602.0, 0.94}}});
  // outdoor, tour only: no paper's to compare with.
  fake_mission(runs, {.world = "outdoor",
                      .seed = 1,
                      .robot = "hexapod",
                      .strategy = "tour",
                      .t99 = 500.0,
                      .distance_t99 = 300.0,
                      .end_s = 550.0});
  const auto doc = dir / "targets.md";
  const auto r = run_targets("--table-only --runs " + runs.string() + " --doc " + doc.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string t = slurp(doc);
  for (const char* part : {
           "## Strategies per world",
           "| world | robot | time limit s | strategy | seeds run | T99 observed s, median | "
           "distance to T99 observed m, median | end / T99 observed, max | every end ≤ 1.15 T99 "
           "+ 60 s | coverage at 3600 s, median | T99 ÷ paper | distance ÷ paper | missing "
           "(seeds) |",
           "| network | wheeled | 20000 | paper | 3 | 2200 (n=2) | 1700.0 (n=2) | 1.25 (n=2) | "
           "no: 2, 3 | 0.8500 (n=2) | - | - | T99 observed: 3; coverage at 3600 s: 3 |",
           "| network | wheeled | 20000 | nearest | 1 | 1800 (n=1) | 1400.0 (n=1) | 1.39 (n=1) | "
           "no: 1 | 0.9300 (n=1) | 0.82 | 0.82 | - |",
           "| network | wheeled | 20000 | tour | 3 | 1200 (n=3) | 1000.0 (n=3) | 1.14 (n=3) | yes "
           "| 0.9600 (n=3) | 0.55 | 0.59 | - |",
           "| outdoor | hexapod | 20000 | tour | 1 | 500 (n=1) | 300.0 (n=1) | 1.10 (n=1) | yes "
           "| - | - | - | coverage at 3600 s: 1 |",
       }) {
    EXPECT_TRUE(has(t, part)) << part << "\n" << t;
  }
}

// --bounds: the world's `burrow bound` in two more columns, computed once and kept in
// RUNS/bounds/ (a second run reads it back: the file is what the table shows).
TEST(TargetsScript, BoundsAddTheDistanceBoundAndEachStrategysDistanceOverIt) {
  const auto dir = fresh_dir("targets_bounds");
  const auto runs = dir / "runs";
  fake_mission(runs, {.world = "demo_tunnel", .seed = 1, .t99 = 200.0, .distance_t99 = 120.0});
  fake_mission(runs, {.world = "demo_tunnel", .seed = 2, .t99 = 220.0, .distance_t99 = 140.0});
  const auto doc = dir / "targets.md";
  const std::string args =
      "--table-only --bounds --runs " + runs.string() + " --doc " + doc.string();
  auto r = run_targets(args);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const CommandResult b = run_burrow("bound --world demo_tunnel --robot wheeled --json");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const double bound = nlohmann::json::parse(b.out)["distance_bound_m"].get<double>();
  ASSERT_GT(bound, 0.0);
  char cells[64];
  std::snprintf(cells, sizeof cells, "| %.0f | %.2f |", bound, 130.0 / bound);
  std::string t = slurp(doc);
  EXPECT_TRUE(has(t, "distance ÷ paper | bound m | distance ÷ bound | missing (seeds) |")) << t;
  EXPECT_TRUE(has(t, std::string("| demo_tunnel | wheeled | 20000 | paper | 2 | 210 (n=2) | "
                                 "130.0 (n=2) |")))
      << t;
  EXPECT_TRUE(has(t, cells)) << cells << "\n" << t;
  std::size_t kept = 0;
  for (const auto& e : fs::directory_iterator(runs / "bounds")) kept += e.is_regular_file();
  EXPECT_EQ(kept, 1u);
  // Without --bounds, no bound columns; the folder of bounds is no failed mission.
  r = run_targets("--table-only --runs " + runs.string() + " --doc " + doc.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(has(slurp(doc), "bound m"));
  EXPECT_FALSE(has(slurp(doc), "Failed or unreadable")) << slurp(doc);
}

TEST(TargetsScript, EveryMissionRunsWithItsStrategyAndOldFoldersCountAsThePapers) {
  const auto dir = fresh_dir("targets_strategy_runs");
  const auto runs = dir / "runs";
  const auto doc = dir / "targets.md";
  const auto burrow =
      fake_burrow(dir, "burrow-fake",
                  R"({"strategy": "%s", "coverage": 0.995, "observed_coverage": 1.0, )"
                  R"("termination": "no_reachable_goal", "efficiency": {"observed_coverage": )"
                  R"({"t99_s": 1000.0, "distance_t99_m": 800.0}, "end_s": 1100.0}})");
  const std::string common =
      " --runs " + runs.string() + " --doc " + doc.string() + " --burrow " + burrow.string();
  // By default, every strategy; each mission is given its own, and its folder is named by it.
  auto r = run_targets("--set network:wheeled:1" + common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "3 missions to run")) << r.out;
  EXPECT_TRUE(has(r.out,
                  "network wheeled tour seed 1: no_reachable_goal, coverage 0.9950, T99 "
                  "observed 1000 s"))
      << r.out;
  for (const std::string strategy : {"paper", "nearest", "tour"}) {
    const auto d = runs / ("network-wheeled-" + strategy + "-s1-t20000");
    EXPECT_TRUE(has(slurp(d / "args.txt"), "--strategy " + strategy + " --seed 1")) << strategy;
    EXPECT_EQ(read_json(d / "targets.json")["strategy"], strategy);
    EXPECT_TRUE(
        has(read_json(d / "targets.json")["command"].get<std::string>(), "--strategy " + strategy));
  }

  // The paper's mission as a run before strategies left it: named without a strategy, which
  // neither its stamp nor its report names; and a failed one of that run.
  const auto paper = runs / "network-wheeled-paper-s1-t20000";
  const auto old = runs / "network-wheeled-s1-t20000";
  fs::rename(paper, old);
  for (const char* file : {"targets.json", "report.json"}) {
    auto j = read_json(old / file);
    j.erase("strategy");
    write_json(old / file, j);
  }
  write_json(runs / ".failed" / "network-wheeled-s2-t20000" / "targets.json",
             {{"world", "network"},
              {"robot", "wheeled"},
              {"seed", 2},
              {"max_sim_time_s", 20000.0},
              {"exit_code", 3}});
  // It counts as the paper's, in the table as it is...
  r = run_targets("--table-only" + common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::string t = slurp(doc);
  EXPECT_TRUE(has(t, "| network | wheeled | paper | 1 | 20000 | no_reachable_goal | 0.9950 |"))
      << t;
  EXPECT_TRUE(fs::exists(old)) << "--table-only renames nothing";
  // ... and when missions are run: renamed to the paper's name and kept, not run again.
  r = run_targets("--set network:wheeled:1" + common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out,
                  "network-wheeled-s1-t20000 ran the paper's strategy: renamed "
                  "network-wheeled-paper-s1-t20000"))
      << r.out;
  EXPECT_TRUE(has(r.out, "network-wheeled-paper-s1-t20000: done before with this binary, kept"))
      << r.out;
  EXPECT_TRUE(has(r.out, "0 missions to run")) << r.out;
  EXPECT_FALSE(fs::exists(old));
  EXPECT_EQ(read_json(paper / "report.json").count("strategy"), 0u);
  EXPECT_TRUE(fs::exists(runs / ".failed" / "network-wheeled-paper-s2-t20000" / "targets.json"));
  t = slurp(doc);
  EXPECT_TRUE(has(t, "| network | wheeled | paper | 1 | 20000 | no_reachable_goal | 0.9950 |"))
      << t;
  EXPECT_TRUE(has(t, "network-wheeled-paper-s2-t20000 (exit code 3")) << t;
  // The seed that failed, run again with --strategies: only the ones listed; the failure is
  // replaced.
  r = run_targets("--set network:wheeled:2 --strategies paper,tour,paper" + common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "2 missions to run")) << r.out;
  EXPECT_TRUE(fs::exists(runs / "network-wheeled-tour-s2-t20000"));
  EXPECT_FALSE(fs::exists(runs / "network-wheeled-nearest-s2-t20000"));
  EXPECT_FALSE(fs::exists(runs / ".failed" / "network-wheeled-paper-s2-t20000"));

  // A build whose report names another strategy than the one asked for (here: none, so the
  // paper's) ran another mission: failed, not kept as the one asked for.
  const auto older = fake_burrow(dir, "burrow-older",
                                 R"({"coverage": 0.995, "termination": "no_reachable_goal"})");
  r = run_targets("--set network:wheeled:3 --strategies tour,paper --runs " + runs.string() +
                  " --doc " + doc.string() + " --burrow " + older.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r.out, "network wheeled tour seed 3 FAILED (its report says strategy paper)"))
      << r.out;
  EXPECT_TRUE(fs::exists(runs / ".failed" / "network-wheeled-tour-s3-t20000"));
  EXPECT_TRUE(fs::exists(runs / "network-wheeled-paper-s3-t20000" / "report.json"));

  // --explore-args reach every mission and its stamp's command; a mission done before without
  // them is run again, and with the same ones again it is kept.
  const std::string extra = " --set network:wheeled:1 --strategies tour" + common;
  r = run_targets("--explore-args '--two-way --early-decision 1.1'" + extra);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "1 missions to run")) << r.out;
  const auto tour = runs / "network-wheeled-tour-s1-t20000";
  EXPECT_TRUE(has(slurp(tour / "args.txt"), "--two-way --early-decision 1.1 --out"))
      << slurp(tour / "args.txt");
  EXPECT_TRUE(has(read_json(tour / "targets.json")["command"].get<std::string>(),
                  "--two-way --early-decision 1.1"));
  r = run_targets("--explore-args '--two-way --early-decision 1.1'" + extra);
  EXPECT_TRUE(has(r.out, "0 missions to run")) << r.out;
  // One option alone, which looks like an option of the script's own, is its value too.
  r = run_targets("--explore-args --two-way" + extra);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "1 missions to run")) << r.out;
  EXPECT_TRUE(has(slurp(tour / "args.txt"), "--two-way --out")) << slurp(tour / "args.txt");
  r = run_targets(std::string("--explore-args '--out x'") + extra);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "--explore-args: --out is set by the script")) << r.out;
}

TEST(TargetsScript, RunsMissionsKeepsFinishedOnesAndSaysWhatItSkipped) {
  const auto dir = fresh_dir("targets_run");
  const auto runs = dir / "runs";
  const auto doc = dir / "targets.md";
  const std::string common = " --runs " + runs.string() + " --doc " + doc.string() +
                             " --worlds-dir " + (dir / "no-worlds").string();
  auto r = run_targets(
      "--set demo_tunnel:wheeled:3,3 --set pittsburgh_mine.dae:wheeled:1 "
      "--max-sim-time 40 --strategies tour,paper" +
      common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "demo_tunnel wheeled seed 3 is listed twice; run once")) << r.out;
  EXPECT_TRUE(has(r.out, "2 missions to run")) << r.out;
  EXPECT_TRUE(has(r.out, "skipped pittsburgh_mine.dae wheeled seed 1")) << r.out;
  // Each strategy's mission in its own folder, run with it.
  EXPECT_EQ(read_json(runs / "demo_tunnel-wheeled-paper-s3-t40" / "report.json")["strategy"],
            "paper");
  const auto mission = runs / "demo_tunnel-wheeled-tour-s3-t40";
  const auto rep = read_json(mission / "report.json");
  EXPECT_EQ(rep["termination"], "time_limit");
  EXPECT_EQ(rep["strategy"], "tour");
  const auto stamp = read_json(mission / "targets.json");
  EXPECT_EQ(stamp["exit_code"], 0);
  EXPECT_EQ(stamp["seed"], 3);
  EXPECT_EQ(stamp["strategy"], "tour");
  // A binary given with --burrow is named by its hash.
  EXPECT_EQ(stamp["build"], "binary " + stamp["binary"].get<std::string>());
  // The mission ran a private copy of the binary, named by its hash, and left nothing running.
  EXPECT_TRUE(fs::exists(runs / ".bin" / stamp["binary"].get<std::string>() / "burrow"));
  EXPECT_FALSE(fs::exists(runs / ".running" / "demo_tunnel-wheeled-tour-s3-t40"));
  std::string t = slurp(doc);
  EXPECT_TRUE(has(t, "| demo_tunnel | wheeled | tour | 3 | 40 | time_limit |")) << t;
  // Cut by its time limit at 40 s: no coverage at 3600 s; its planning times are the report's.
  {
    const auto at = t.find("| demo_tunnel | wheeled | tour | 3 | 40 |");
    ASSERT_NE(at, std::string::npos) << t;
    std::vector<std::string> cells;
    std::stringstream row(t.substr(at + 1, t.find('\n', at) - at - 1));
    for (std::string c; std::getline(row, c, '|');) cells.push_back(c.substr(1, c.size() - 2));
    ASSERT_GE(cells.size(), 18u) << t;
    EXPECT_EQ(cells[14], "-");  // coverage at 3600 s
    char p95[32];
    std::snprintf(p95, sizeof p95, "%.1f", rep["steps"]["planning"]["p95_ms"].get<double>());
    EXPECT_EQ(cells[15], p95);
    EXPECT_EQ(cells[17], "40");  // sim time s
  }
  EXPECT_TRUE(has(t, rep["map"]["checksum"].get<std::string>())) << t;
  EXPECT_TRUE(has(t, "Not run, their mesh was not found: pittsburgh_mine.dae seed 1.")) << t;

  // The same command again: kept, not run.
  const auto written = fs::last_write_time(mission / "report.json");
  r = run_targets("--set demo_tunnel:wheeled:3 --max-sim-time 40 --strategies tour" + common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "demo_tunnel-wheeled-tour-s3-t40: done before with this binary, kept"))
      << r.out;
  EXPECT_EQ(fs::last_write_time(mission / "report.json"), written);

  // Another binary is another build: run again, replacing the folder (an ELF with a byte
  // appended still runs).
  fs::copy_file(BURROW_CLI, dir / "burrow-other");
  std::ofstream(dir / "burrow-other", std::ios::app) << '\0';
  fs::permissions(dir / "burrow-other", fs::perms::owner_all);
  const std::string other = std::string(" --burrow ") + (dir / "burrow-other").string();
  r = run_targets("--set demo_tunnel:wheeled:3 --max-sim-time 40 --strategies tour" + common +
                  other);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(has(r.out, "kept")) << r.out;
  EXPECT_NE(read_json(mission / "targets.json")["binary"], stamp["binary"]);
  EXPECT_EQ(read_json(mission / "report.json")["map"]["checksum"], rep["map"]["checksum"]);

  // Another time limit is another mission, beside the first.
  r = run_targets("--set demo_tunnel:wheeled:3 --max-sim-time 41 --strategies tour" + common +
                  other);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(has(r.out, "kept")) << r.out;
  EXPECT_EQ(read_json(runs / "demo_tunnel-wheeled-tour-s3-t41" / "targets.json")["max_sim_time_s"],
            41.0);
  EXPECT_TRUE(fs::exists(mission / "report.json"));
  t = slurp(doc);
  EXPECT_TRUE(has(t, "| demo_tunnel | wheeled | tour | 3 | 40 |")) << t;
  EXPECT_TRUE(has(t, "| demo_tunnel | wheeled | tour | 3 | 41 |")) << t;
}

TEST(TargetsScript, AFailedMissionKeepsTheResultBeforeIt) {
  const auto dir = fresh_dir("targets_failed");
  const auto runs = dir / "runs";
  fake_mission(runs, {.seed = 1, .strategy = "tour"});
  // The paper's result, from a run before strategies.
  fake_mission(runs, "network", 1, 0.996, "no_reachable_goal");
  // A "binary" that fails the way a crashing burrow would.
  const auto bad = dir / "burrow-bad";
  std::ofstream(bad) << "#!/bin/sh\necho broken >&2\nexit 3\n";
  fs::permissions(bad, fs::perms::owner_all);
  const auto r =
      run_targets("--set network:wheeled:1 --strategies tour,paper --runs " + runs.string() +
                  " --doc " + (dir / "t.md").string() + " --burrow " + bad.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r.out, "network wheeled tour seed 1 FAILED (exit code 3)")) << r.out;
  EXPECT_TRUE(has(r.out, "network wheeled paper seed 1 FAILED (exit code 3)")) << r.out;
  EXPECT_EQ(read_json(runs / "network-wheeled-tour-s1-t20000" / "report.json")["coverage"], 0.995);
  EXPECT_EQ(read_json(runs / "network-wheeled-paper-s1-t20000" / "report.json")["coverage"], 0.996);
  EXPECT_TRUE(
      has(slurp(runs / ".failed" / "network-wheeled-tour-s1-t20000" / "log.txt"), "broken"));
  const std::string t = slurp(dir / "t.md");
  EXPECT_TRUE(has(t, "| network | wheeled | tour | 1 | 20000 | no_reachable_goal | 0.9950 |")) << t;
  EXPECT_TRUE(has(t, "| network | wheeled | paper | 1 | 20000 | no_reachable_goal | 0.9960 |"))
      << t;
  EXPECT_TRUE(has(t, "network-wheeled-tour-s1-t20000 (exit code 3")) << t;
  EXPECT_TRUE(has(t, "network-wheeled-paper-s1-t20000 (exit code 3")) << t;
}

TEST(TargetsScript, BadSetsAndOptionsExitWithCode2NamingTheProblem) {
  for (const auto& [args, says] : std::initializer_list<std::pair<const char*, const char*>>{
           {"--set network", "expected WORLD:ROBOT:SEEDS"},
           {"--set network:car:1", "the robot is wheeled or hexapod"},
           {"--set network:wheeled:5-2", "expected numbers and ranges"},
           {"--set network:wheeled:x", "expected numbers and ranges"},
           {"--set netwrok:wheeled:1", "no built-in world"},
           {"--jobs 0", "--jobs is at least 1"},
           {"--set a/m.dae:wheeled:1 --set b/m.dae:wheeled:2", "two meshes named m.dae"},
           {"--max-sim-time 0", "--max-sim-time is positive"},
           {"--strategies bogus",
            "--strategies 'bogus': 'bogus' is no strategy (the "
            "strategies: paper, nearest, tour)"},
           {"--strategies tour,", "'' is no strategy"},
       }) {
    const auto r = run_targets(std::string(args) + " --table-only --doc /nonexistent/t.md");
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << args << "\n" << r.out;
  }
}

}  // namespace
}  // namespace burrow::testing
