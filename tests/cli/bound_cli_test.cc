// `burrow bound` as a user runs it: the bound is no more than what a mission drove to the same
// coverage, and bad input is a usage error.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_helpers.h"

namespace burrow::testing {
namespace {

TEST(BoundCli, NoMoreThanTheDemoMissionDroveToT99) {
  const CommandResult b = run_burrow("bound --world demo_tunnel --robot wheeled --json");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const nlohmann::json j = nlohmann::json::parse(b.out);
  EXPECT_EQ(j["world"], "demo_tunnel");
  EXPECT_EQ(j["robot"], "wheeled");
  EXPECT_EQ(j["coverage"], 0.99);
  EXPECT_GT(j["reachable_area_m2"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(j["sensor_reach_m"].get<double>(), 30.0);  // the lidar, mounted centrally
  const double bound = j["distance_bound_m"].get<double>();
  EXPECT_GT(bound, 0.0);

  const auto dir = fresh_dir("bound_cli_demo");
  const CommandResult m = run_burrow(
      "explore --world demo_tunnel --robot wheeled --strategy tour "
      "--max-sim-time 600 --out " +
      dir.string());
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const nlohmann::json rep = nlohmann::json::parse(slurp(dir / "report.json"));
  const auto& driven = rep["efficiency"]["observed_coverage"]["distance_t99_m"];
  ASSERT_TRUE(driven.is_number()) << rep["efficiency"].dump();
  EXPECT_LE(bound, driven.get<double>());

  const CommandResult text = run_burrow("bound --world demo_tunnel --robot wheeled");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("no walk from the start"), std::string::npos) << text.out;
  std::filesystem::remove_all(dir);
}

TEST(BoundCli, BadInputIsAUsageError) {
  for (const char* args :
       {"bound --coverage 0", "bound --coverage 1.5", "bound --coverage nan", "bound --robot tank",
        "bound --world no_such_world", "bound --up sideways"}) {
    const CommandResult r = run_burrow(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
  }
}

}  // namespace
}  // namespace burrow::testing
