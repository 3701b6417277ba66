// scripts/strategy_plots as a user runs it: a PNG per world of the missions scripts/targets
// left, drawn by headless Chromium from the SVG page kept beside it, and bad input.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_helpers.h"

namespace burrow::testing {
// A named namespace: the unity build puts this file in one translation unit with the other CLI
// tests, whose helpers have the same names.
namespace strategy_plots_test {
namespace {

namespace fs = std::filesystem;

CommandResult run_plots(const std::string& args) {
  return run_command(std::string("python3 ") + BURROW_SOURCE_DIR + "/scripts/strategy_plots " +
                     args);
}

bool chromium_installed() {
  return run_command("command -v chromium").exit_code == 0;
}

void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// A mission folder as scripts/targets leaves it, with the fields the script reads.
void fake_mission(const fs::path& runs, const std::string& strategy, int seed,
                  const nlohmann::json& coverage_curve, const nlohmann::json& observed_curve) {
  const auto d = runs / ("network-wheeled-" + strategy + "-s" + std::to_string(seed) + "-t3600");
  const nlohmann::json stamp = {{"world", "network"},       {"robot", "wheeled"},
                                {"strategy", strategy},     {"seed", seed},
                                {"max_sim_time_s", 3600.0}, {"exit_code", 0}};
  const nlohmann::json report = {{"strategy", strategy},
                                 {"world", "network"},
                                 {"coverage_curve", coverage_curve},
                                 {"observed_coverage_curve", observed_curve},
                                 {"sim_time_s", 3600.0},
                                 {"termination", "time_limit"}};
  write_file(d / "targets.json", stamp.dump());
  write_file(d / "report.json", report.dump());
}

// Two missions on network, the paper's and the tour's; beside them, folders that are no
// missions (a running one, a damaged one).
fs::path fake_runs(const fs::path& dir) {
  const auto runs = dir / "runs";
  fake_mission(runs, "paper", 1, {{0.0, 0.0}, {1200.0, 0.4}, {3600.0, 0.8}},
               {{0.0, 0.0}, {1200.0, 0.45}, {3600.0, 0.85}});
  fake_mission(runs, "tour", 2, {{0.0, 0.0}, {1000.0, 0.6}, {3000.0, 0.995}},
               {{0.0, 0.0}, {1000.0, 0.65}, {3000.0, 1.0}});
  write_file(runs / ".running" / "network-wheeled-nearest-s1-t3600" / "log.txt", "explore: ...");
  write_file(runs / "network-wheeled-nearest-s3-t3600" / "targets.json", "{\"world\": ");
  return runs;
}

std::size_t count(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (auto i = text.find(part); i != std::string::npos; i = text.find(part, i + part.size())) ++n;
  return n;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::uint32_t big_endian(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

// The PNG's signature and its IHDR's width and height (bytes 16-23, big-endian).
void expect_png(const fs::path& png, std::uint32_t width, std::uint32_t height) {
  ASSERT_TRUE(fs::exists(png)) << png;
  const std::string bytes = slurp(png);
  ASSERT_GE(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(big_endian(bytes, 16), width);
  EXPECT_EQ(big_endian(bytes, 20), height);
}

TEST(StrategyPlots, DrawsAPngPerWorldWithACurvePerMissionColouredByStrategy) {
  if (!chromium_installed()) GTEST_SKIP() << "chromium is not installed (scripts/bootstrap)";
  const auto dir = fresh_dir("strategy_plots");
  const auto runs = fake_runs(dir);
  const auto out = dir / "plots";
  const auto r =
      run_plots("--runs " + runs.string() + " --out " + out.string() + " --width 640 --height 360");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto png = out / "network-wheeled-t3600.png";
  EXPECT_TRUE(has(r.out, png.string() + " (2 missions: paper 1, tour 1)")) << r.out;
  EXPECT_EQ(count(r.out, ".png"), 1u) << "one line per PNG\n" << r.out;
  // The damaged folder is named; the one in .running is no mission.
  EXPECT_TRUE(has(r.err, "left out network-wheeled-nearest-s3-t3600")) << r.err;
  EXPECT_FALSE(has(r.err, ".running")) << r.err;
  expect_png(png, 640, 360);

  // The page it was drawn from stays beside it: a polyline per mission in its strategy's colour.
  const std::string page = slurp(out / "network-wheeled-t3600.html");
  EXPECT_EQ(count(page, "<polyline"), 2u) << page;
  EXPECT_TRUE(has(page, R"(data-strategy="paper" data-seed="1" stroke="#0072b2")")) << page;
  EXPECT_TRUE(has(page, R"(data-strategy="tour" data-seed="2" stroke="#009e73")")) << page;
  for (const char* part : {"network, wheeled: coverage against time", "paper (seed 1)",
                           "tour (seed 2)", "one battery (3600 s)", "99 %", "sim time (min)",
                           "Made by: scripts/strategy_plots --runs "}) {
    EXPECT_TRUE(has(page, part)) << part << "\n" << page;
  }
  // Written under temporary names and renamed: nothing else is left in the folder.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    ++files;
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
  }
  EXPECT_EQ(files, 2u);
}

TEST(StrategyPlots, ObservedDrawsTheObservedCoverageIntoItsOwnFile) {
  if (!chromium_installed()) GTEST_SKIP() << "chromium is not installed (scripts/bootstrap)";
  const auto dir = fresh_dir("strategy_plots_observed");
  const auto runs = fake_runs(dir);
  const auto out = dir / "plots";
  const auto r = run_plots("--observed --runs " + runs.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  expect_png(out / "network-wheeled-t3600-observed.png", 900, 520);  // the default size
  EXPECT_FALSE(fs::exists(out / "network-wheeled-t3600.png"));
  const std::string page = slurp(out / "network-wheeled-t3600-observed.html");
  EXPECT_TRUE(has(page, "network, wheeled: observed coverage against time")) << page;
  EXPECT_TRUE(has(page, "--observed")) << page;
}

TEST(StrategyPlots, BadInputExitsWithCode2NamingTheProblem) {
  const auto dir = fresh_dir("strategy_plots_bad");
  const auto out = dir / "plots";
  // No runs folder.
  auto r = run_plots("--runs " + (dir / "none").string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_TRUE(has(r.err, "no runs folder at " + (dir / "none").string())) << r.err;
  // A runs folder without a mission that has a curve.
  const auto empty = dir / "empty";
  write_file(empty / ".failed" / "x" / "targets.json", "{}");
  r = run_plots("--runs " + empty.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_TRUE(has(r.err, "no mission with a coverage_curve")) << r.err;
  // Bad options.
  const auto runs = fake_runs(dir);
  for (const std::string args : {"--width 10", "--height 0", "--width x", "--bogus"}) {
    r = run_plots("--runs " + runs.string() + " --out " + out.string() + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
  }
  // No Chromium.
  r = run_plots("--runs " + runs.string() + " --out " + out.string() + " --chromium " +
                (dir / "no-chromium").string());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_TRUE(has(r.err, "no Chromium")) << r.err;
  EXPECT_FALSE(fs::exists(out / "network-wheeled-t3600.png"));
}

}  // namespace
}  // namespace strategy_plots_test
}  // namespace burrow::testing
