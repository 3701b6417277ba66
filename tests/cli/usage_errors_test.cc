// Every subcommand answers a user's mistake the same way: a message on stderr (with the usage
// for a malformed command line), nothing on stdout, exit code 2, and no output files.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "burrow/io/npy.h"
#include "cli_helpers.h"

namespace burrow::testing {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string args;
  std::string must_mention;  // a word stderr must contain (the option or the file)
};

void expect_usage_errors(const std::vector<Case>& cases, bool usage_printed) {
  for (const Case& c : cases) {
    const auto r = run_burrow(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args << ": " << r.out;
    EXPECT_NE(r.err.find(c.must_mention), std::string::npos) << c.args << ": " << r.err;
    if (usage_printed) {
      EXPECT_NE(r.err.find("Usage"), std::string::npos) << c.args << r.err;
    }
  }
}

TEST(UsageErrors, UnknownOptionsMissingValuesAndBadNumbersInEverySubcommand) {
  const fs::path dir = fresh_dir("usage_errors");
  const std::string out = (dir / "out").string();
  std::vector<float> heights(16, 0.0f);
  const std::string e = (dir / "e.npy").string();
  io::write_npy(e, heights.data(), 4, 4);
  const std::string costmap = "costmap --resolution 0.1 --elevation " + e + " --out " + out;
  const std::string plan = "plan --resolution 0.1 --elevation " + e + " --from 1,1 --to 2,2";
  // Each option once: CLI11 refuses an option given twice, which would hide the case tested.
  const std::string explore_unlimited = "explore --out " + out;
  const std::string explore = explore_unlimited + " --max-sim-time 5";
  const std::string soak = "soak --out " + out;
  const std::string soak_demo = soak + " --world demo_tunnel";
  const std::string soak_short = soak_demo + " --distance-km 0.01";
  expect_usage_errors(
      {
          {"", "subcommand"},
          {"frobnicate", "subcommand"},
          {"bench", "subcommand"},
          {"bench access --quick --frobnicate", "frobnicate"},
          {"bench access --quick --size-m", "size-m"},
          {"bench access --quick --size-m lots", "size-m"},
          {"bench terrain --quick --frobnicate 3", "frobnicate"},
          {explore + " --frobnicate", "frobnicate"},
          {explore + " --seed", "seed"},
          {explore + " --seed many", "seed"},
          {explore + " --seed -1", "seed"},
          {explore + " --seed 1.5", "seed"},
          {explore_unlimited + " --max-sim-time 0", "max-sim-time"},
          {explore_unlimited + " --max-sim-time 1e9", "max-sim-time"},
          {explore_unlimited + " --max-sim-time nan", "max-sim-time"},
          {explore_unlimited + " --max-sim-time inf", "max-sim-time"},
          {explore + " --gmax -0.1", "gmax"},
          {explore + " --gmax nan", "gmax"},
          {explore + " --robot-radius inf", "robot-radius"},
          {explore + " --start 1,nan", "start"},
          {explore + " --autosave-period nan", "autosave-period"},
          {explore + " --fusion-conflict-sigmas -1", "fusion-conflict-sigmas"},
          {explore + " --fusion-conflict-sigmas nan", "fusion-conflict-sigmas"},
          {explore + " --approach-radius 0", "approach-radius"},
          {explore + " --approach-radius inf", "approach-radius"},
          {explore + " --approach-wide-radius -1", "approach-wide-radius"},
          {explore + " --approach-wide-radius nan", "approach-wide-radius"},
          {explore + " --robot-radius -2", "robot-radius"},
          {explore + " --robot", "robot"},
          {soak_short + " --frobnicate", "frobnicate"},
          {soak_demo + " --distance-km", "distance-km"},
          {soak_demo + " --distance-km far", "distance-km"},
          {soak_demo + " --distance-km 0", "distance-km"},
          {soak_demo + " --distance-km -3", "distance-km"},
          {soak_demo + " --distance-km nan", "distance-km"},
          {soak_demo + " --distance-km 5000", "distance-km"},
          {soak_short + " --max-sim-time 0", "max-sim-time"},
          {soak_short + " --max-sim-time inf", "max-sim-time"},
          {soak_short + " --seed -1", "seed"},
          {soak_short + " --robot cat", "robot"},
          {costmap + " --frobnicate", "frobnicate"},
          {costmap + " --gmax", "gmax"},
          {costmap + " --gmax steep", "gmax"},
          {"costmap --elevation " + e + " --out " + out, "resolution"},
          {plan + " --frobnicate", "frobnicate"},
          {plan + " --max-expansions", "max-expansions"},
          {plan + " --max-expansions many", "max-expansions"},
          {"plan --resolution 0.1 --elevation " + e + " --to 2,2", "from"},
      },
      true);
  // Broken files: the message names the file.
  {
    std::FILE* f = std::fopen((dir / "broken.obj").c_str(), "wb");
    std::fputs("v 0 0 0\nv 1 0\nf 1 2 9\n", f);
    std::fclose(f);
    f = std::fopen((dir / "truncated.npy").c_str(), "wb");
    std::fputs("\x93NUMPY\x01\x00\x76\x00{'descr': '<f4', 'fortran_order': False, 'sh", f);
    std::fclose(f);
  }
  expect_usage_errors(
      {
          {explore + " --world " + (dir / "broken.obj").string(), "broken.obj"},
          {soak + " --distance-km 0.01 --world " + (dir / "broken.obj").string(), "broken.obj"},
          {soak + " --distance-km 0.01 --world " + (dir / "missing.obj").string(), "missing.obj"},
          {"costmap --resolution 0.1 --elevation " + (dir / "truncated.npy").string() + " --out " +
               out,
           "truncated.npy"},
          {"plan --resolution 0.1 --elevation " + (dir / "truncated.npy").string() +
               " --from 1,1 --to 2,2",
           "truncated.npy"},
      },
      false);
  // Values that parse but make no sense: a clear message, exit code 2.
  expect_usage_errors(
      {
          {"bench access --quick --size-m -5", "size"},
          {"bench access --quick --storages grid,octree", "octree"},
          {explore + " --storage octree", "octree"},
          {soak_short + " --storage octree", "octree"},
          {explore + " --start 1", "start"},
          {"costmap --resolution -1 --elevation " + e + " --out " + out, "resolution"},
          {costmap + " --gmax -1", "g_max"},
          {plan + " --max-expansions -4", "expansions"},
      },
      false);
  EXPECT_FALSE(fs::exists(dir / "out" / "report.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "soak.json"));
}

}  // namespace
}  // namespace burrow::testing
