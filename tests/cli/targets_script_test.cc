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

CommandResult run_targets(const std::string& args) {
  const auto dir = fs::temp_directory_path();
  const auto out = dir / ("targets_out_" + std::to_string(::getpid()));
  const std::string cmd = std::string("python3 ") + BURROW_SOURCE_DIR +
                          "/scripts/targets --burrow " + BURROW_CLI + " " + args + " >" +
                          out.string() + " 2>&1 </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  fs::remove(out);
  return r;
}

void write_json(const fs::path& p, const nlohmann::json& j) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << j.dump();
}

// A finished mission's folder as the script leaves it, with the report fields the table reads.
void fake_mission(const fs::path& runs, const std::string& world, int seed, double coverage,
                  const std::string& termination, double missed_observed = -1.0) {
  const auto d = runs / (world + "-wheeled-s" + std::to_string(seed));
  write_json(d / "targets.json", {{"world", world},
                                  {"robot", "wheeled"},
                                  {"seed", seed},
                                  {"max_sim_time_s", 20000.0},
                                  {"build", "abc1234"},
                                  {"exit_code", 0},
                                  {"command", "burrow explore ..."}});
  write_json(d / "report.json", {{"coverage", coverage},
                                 {"observed_coverage", 1.0},
                                 {"termination", termination},
                                 {"sim_time_s", 100.0},
                                 {"wall_time_s", 10.0},
                                 {"distance_m", 50.0},
                                 {"missed_area_m2", 1.5},
                                 {"localization", {{"max_position_error_m", 0.5}}},
                                 {"map", {{"checksum", "00000000000000aa"}}}});
  if (missed_observed >= 0.0) {
    auto rep = read_json(d / "report.json");
    rep["missed_observed_area_m2"] = missed_observed;
    write_json(d / "report.json", rep);
  }
}

TEST(TargetsScript, TableJudgesEveryMissionByCoverageAndTermination) {
  const auto dir = fresh_dir("targets_table");
  fake_mission(dir / "runs", "network", 1, 0.995, "no_reachable_goal", 1.0);
  fake_mission(dir / "runs", "network", 2, 0.98999, "no_reachable_goal");  // just below
  fake_mission(dir / "runs", "network", 3, 0.9999, "time_limit");
  fake_mission(dir / "runs", "network", 4, 0.999, "stuck");
  fake_mission(dir / "runs", "outdoor", 1, 0.99, "no_reachable_goal");  // exactly the target
  // A mission burrow failed on leaves its stamp and no report: named, not judged.
  write_json(dir / "runs" / "network-wheeled-s9" / "targets.json",
             {{"world", "network"}, {"robot", "wheeled"}, {"seed", 9}, {"exit_code", 3}});
  const auto doc = dir / "targets.md";
  const auto r =
      run_targets("--table-only --runs " + (dir / "runs").string() + " --doc " + doc.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string t = slurp(doc);
  // 0.98999 must not be printed as 0.9900, which would read as a hit.
  EXPECT_NE(t.find("| network | wheeled | 2 | no_reachable_goal | 0.989990 | 1.0000 | **no** |"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("| network | wheeled | 1 | no_reachable_goal | 0.9950 | 1.0000 | yes |"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("| network | wheeled | 3 | time_limit | 0.9999 | 1.0000 | **no** |"),
            std::string::npos)
      << t;
  // The missed ground the sensor measured, where the report has it.
  EXPECT_NE(t.find("| 1.5 | 1.0 | 00000000000000aa | abc1234 |"), std::string::npos) << t;
  EXPECT_NE(t.find("| 1.5 | - | 00000000000000aa | abc1234 |"), std::string::npos) << t;
  EXPECT_NE(t.find("| network | wheeled | 4 | stuck | 0.9990 | 1.0000 | **no** |"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("| network | wheeled | 4 | 1 | 2 (0.989990, no_reachable_goal), 3 (0.9999, "
                   "time_limit), 4 (0.9990, stuck) |"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("| outdoor | wheeled | 1 | 1 | - |"), std::string::npos) << t;
  EXPECT_NE(t.find("Missions ended `stuck`: 1 of 5."), std::string::npos) << t;
  EXPECT_NE(t.find("Failed (no report): network-wheeled-s9 (exit code 3"), std::string::npos) << t;
  EXPECT_EQ(t.find("| network | wheeled | 9 |"), std::string::npos) << t;
}

TEST(TargetsScript, RunsMissionsKeepsFinishedOnesAndSaysWhatItSkipped) {
  const auto dir = fresh_dir("targets_run");
  const auto runs = dir / "runs";
  const auto doc = dir / "targets.md";
  const std::string common = " --runs " + runs.string() + " --doc " + doc.string() +
                             " --worlds-dir " + (dir / "no-worlds").string();
  auto r = run_targets(
      "--set demo_tunnel:wheeled:3 --set pittsburgh_mine.dae:wheeled:1 "
      "--max-sim-time 40" +
      common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("skipped pittsburgh_mine.dae wheeled seed 1"), std::string::npos) << r.out;
  const auto mission = runs / "demo_tunnel-wheeled-s3";
  const auto rep = read_json(mission / "report.json");
  EXPECT_EQ(rep["termination"], "time_limit");
  const auto stamp = read_json(mission / "targets.json");
  EXPECT_EQ(stamp["exit_code"], 0);
  EXPECT_EQ(stamp["seed"], 3);
  // The mission ran a private copy of the binary, named by its hash.
  EXPECT_TRUE(fs::exists(runs / ".bin" / stamp["binary"].get<std::string>() / "burrow"));
  std::string t = slurp(doc);
  EXPECT_NE(t.find("| demo_tunnel | wheeled | 3 | time_limit |"), std::string::npos) << t;
  EXPECT_NE(t.find(rep["map"]["checksum"].get<std::string>()), std::string::npos) << t;
  EXPECT_NE(t.find("Not run, their mesh was not found: pittsburgh_mine.dae seed 1."),
            std::string::npos)
      << t;

  // The same command again: kept, not run.
  const auto written = fs::last_write_time(mission / "report.json");
  r = run_targets("--set demo_tunnel:wheeled:3 --max-sim-time 40" + common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("done before, kept"), std::string::npos) << r.out;
  EXPECT_EQ(fs::last_write_time(mission / "report.json"), written);

  // Another binary is another build: run again (an ELF with a byte appended still runs).
  fs::copy_file(BURROW_CLI, dir / "burrow-other");
  std::ofstream(dir / "burrow-other", std::ios::app) << '\0';
  fs::permissions(dir / "burrow-other", fs::perms::owner_all);
  const std::string other = std::string(" --burrow ") + (dir / "burrow-other").string();
  r = run_targets("--set demo_tunnel:wheeled:3 --max-sim-time 40" + common + other);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("done before, kept"), std::string::npos) << r.out;
  EXPECT_NE(fs::last_write_time(mission / "report.json"), written);

  // Another time limit is another mission: run again.
  r = run_targets("--set demo_tunnel:wheeled:3 --max-sim-time 41" + common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("done before, kept"), std::string::npos) << r.out;
  EXPECT_EQ(read_json(mission / "targets.json")["max_sim_time_s"], 41.0);
}

TEST(TargetsScript, BadSetsAndOptionsExitWithCode2NamingTheProblem) {
  for (const auto& [args, says] : std::initializer_list<std::pair<const char*, const char*>>{
           {"--set network", "expected WORLD:ROBOT:SEEDS"},
           {"--set network:car:1", "the robot is wheeled or hexapod"},
           {"--set network:wheeled:5-2", "expected numbers and ranges"},
           {"--set network:wheeled:x", "expected numbers and ranges"},
           {"--set netwrok:wheeled:1", "no built-in world"},
           {"--jobs 0", "--jobs is at least 1"},
           {"--max-sim-time 0", "--max-sim-time is positive"},
       }) {
    const auto r = run_targets(std::string(args) + " --table-only --doc /nonexistent/t.md");
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << args << "\n" << r.out;
  }
}

}  // namespace
}  // namespace burrow::testing
