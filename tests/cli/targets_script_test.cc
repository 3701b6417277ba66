// scripts/targets as a user runs it: missions run and kept, the table's verdicts, bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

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

// A finished mission's folder as the script leaves it, with the report fields the table reads.
void fake_mission(const fs::path& runs, const std::string& world, int seed, double coverage,
                  const std::string& termination, double missed_observed = -1.0) {
  const auto d = runs / (world + "-wheeled-s" + std::to_string(seed) + "-t20000");
  write_json(d / "targets.json", {{"world", world},
                                  {"robot", "wheeled"},
                                  {"seed", seed},
                                  {"max_sim_time_s", 20000.0},
                                  {"build", "abc1234"},
                                  {"exit_code", 0},
                                  {"command", "burrow explore ..."}});
  nlohmann::json rep = {{"coverage", coverage},
                        {"observed_coverage", 1.0},
                        {"termination", termination},
                        {"sim_time_s", 100.0},
                        {"wall_time_s", 10.0},
                        {"distance_m", 50.0},
                        {"missed_area_m2", 1.5},
                        {"localization", {{"max_position_error_m", 0.5}}},
                        {"map", {{"checksum", "00000000000000aa"}}}};
  if (missed_observed >= 0.0) rep["missed_observed_area_m2"] = missed_observed;
  write_json(d / "report.json", rep);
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
  for (const char* part : {
           // Cut, not rounded: neither 0.98999 nor 0.9899996 may read as 0.9900.
           "| network | wheeled | 2 | 20000 | no_reachable_goal | 0.9899 | 1.0000 | **no** |",
           "| network | wheeled | 5 | 20000 | no_reachable_goal | 0.9899 | 1.0000 | **no** |",
           "| network | wheeled | 1 | 20000 | no_reachable_goal | 0.9950 | 1.0000 | yes |",
           "| outdoor | wheeled | 1 | 20000 | no_reachable_goal | 0.9900 | 1.0000 | yes |",
           "| network | wheeled | 3 | 20000 | time_limit | 0.9999 | 1.0000 | **no** |",
           "| network | wheeled | 4 | 20000 | stuck | 0.9990 | 1.0000 | **no** |",
           // The missed ground the sensor measured, where the report has it.
           "| 1.5 | 1.0 | 00000000000000aa | abc1234 |",
           "| 1.5 | - | 00000000000000aa | abc1234 |",
           "| network | wheeled | 20000 | 5 | 1 | 2 (0.9899, no_reachable_goal), 3 (0.9999, "
           "time_limit), 4 (0.9990, stuck), 5 (0.9899, no_reachable_goal) |",
           "| outdoor | wheeled | 20000 | 1 | 1 | - |",
           "| entrance | hexapod | 1 | 20000 | - | - | - | **no** |",
           "Missions ended `stuck`: 1 of 7.",
           "network-wheeled-s7-t20000 (its targets.json or report.json cannot be read)",
           "network-wheeled-s9-t20000 (exit code 3",
       }) {
    EXPECT_TRUE(has(t, part)) << part << "\n" << t;
  }
  EXPECT_FALSE(has(t, "| network | wheeled | 9 |")) << t;
}

TEST(TargetsScript, RunsMissionsKeepsFinishedOnesAndSaysWhatItSkipped) {
  const auto dir = fresh_dir("targets_run");
  const auto runs = dir / "runs";
  const auto doc = dir / "targets.md";
  const std::string common = " --runs " + runs.string() + " --doc " + doc.string() +
                             " --worlds-dir " + (dir / "no-worlds").string();
  auto r = run_targets(
      "--set demo_tunnel:wheeled:3,3 --set pittsburgh_mine.dae:wheeled:1 "
      "--max-sim-time 40" +
      common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "demo_tunnel wheeled seed 3 is listed twice; run once")) << r.out;
  EXPECT_TRUE(has(r.out, "1 missions to run")) << r.out;
  EXPECT_TRUE(has(r.out, "skipped pittsburgh_mine.dae wheeled seed 1")) << r.out;
  const auto mission = runs / "demo_tunnel-wheeled-s3-t40";
  const auto rep = read_json(mission / "report.json");
  EXPECT_EQ(rep["termination"], "time_limit");
  const auto stamp = read_json(mission / "targets.json");
  EXPECT_EQ(stamp["exit_code"], 0);
  EXPECT_EQ(stamp["seed"], 3);
  // A binary given with --burrow is named by its hash.
  EXPECT_EQ(stamp["build"], "binary " + stamp["binary"].get<std::string>());
  // The mission ran a private copy of the binary, named by its hash, and left nothing running.
  EXPECT_TRUE(fs::exists(runs / ".bin" / stamp["binary"].get<std::string>() / "burrow"));
  EXPECT_FALSE(fs::exists(runs / ".running" / "demo_tunnel-wheeled-s3-t40"));
  std::string t = slurp(doc);
  EXPECT_TRUE(has(t, "| demo_tunnel | wheeled | 3 | 40 | time_limit |")) << t;
  EXPECT_TRUE(has(t, rep["map"]["checksum"].get<std::string>())) << t;
  EXPECT_TRUE(has(t, "Not run, their mesh was not found: pittsburgh_mine.dae seed 1.")) << t;

  // The same command again: kept, not run.
  const auto written = fs::last_write_time(mission / "report.json");
  r = run_targets("--set demo_tunnel:wheeled:3 --max-sim-time 40" + common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "done before with this binary, kept")) << r.out;
  EXPECT_EQ(fs::last_write_time(mission / "report.json"), written);

  // Another binary is another build: run again, replacing the folder (an ELF with a byte
  // appended still runs).
  fs::copy_file(BURROW_CLI, dir / "burrow-other");
  std::ofstream(dir / "burrow-other", std::ios::app) << '\0';
  fs::permissions(dir / "burrow-other", fs::perms::owner_all);
  const std::string other = std::string(" --burrow ") + (dir / "burrow-other").string();
  r = run_targets("--set demo_tunnel:wheeled:3 --max-sim-time 40" + common + other);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(has(r.out, "kept")) << r.out;
  EXPECT_NE(read_json(mission / "targets.json")["binary"], stamp["binary"]);
  EXPECT_EQ(read_json(mission / "report.json")["map"]["checksum"], rep["map"]["checksum"]);

  // Another time limit is another mission, beside the first.
  r = run_targets("--set demo_tunnel:wheeled:3 --max-sim-time 41" + common + other);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(has(r.out, "kept")) << r.out;
  EXPECT_EQ(read_json(runs / "demo_tunnel-wheeled-s3-t41" / "targets.json")["max_sim_time_s"],
            41.0);
  EXPECT_TRUE(fs::exists(mission / "report.json"));
  t = slurp(doc);
  EXPECT_TRUE(has(t, "| demo_tunnel | wheeled | 3 | 40 |")) << t;
  EXPECT_TRUE(has(t, "| demo_tunnel | wheeled | 3 | 41 |")) << t;
}

TEST(TargetsScript, AFailedMissionKeepsTheResultBeforeIt) {
  const auto dir = fresh_dir("targets_failed");
  const auto runs = dir / "runs";
  fake_mission(runs, "network", 1, 0.995, "no_reachable_goal");
  // A "binary" that fails the way a crashing burrow would.
  const auto bad = dir / "burrow-bad";
  std::ofstream(bad) << "#!/bin/sh\necho broken >&2\nexit 3\n";
  fs::permissions(bad, fs::perms::owner_all);
  const auto r = run_targets("--set network:wheeled:1 --runs " + runs.string() + " --doc " +
                             (dir / "t.md").string() + " --burrow " + bad.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r.out, "FAILED (exit code 3)")) << r.out;
  EXPECT_EQ(read_json(runs / "network-wheeled-s1-t20000" / "report.json")["coverage"], 0.995);
  EXPECT_TRUE(has(slurp(runs / ".failed" / "network-wheeled-s1-t20000" / "log.txt"), "broken"));
  const std::string t = slurp(dir / "t.md");
  EXPECT_TRUE(has(t, "| network | wheeled | 1 | 20000 | no_reachable_goal | 0.9950 |")) << t;
  EXPECT_TRUE(has(t, "network-wheeled-s1-t20000 (exit code 3")) << t;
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
       }) {
    const auto r = run_targets(std::string(args) + " --table-only --doc /nonexistent/t.md");
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << args << "\n" << r.out;
  }
}

}  // namespace
}  // namespace burrow::testing
