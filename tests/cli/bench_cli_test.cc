#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"

namespace burrow::testing {
namespace {

TEST(BenchAccessCli, QuickJsonHasEveryStorageAndIdenticalChecksums) {
  const auto r = run_burrow("bench access --quick --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("storages"));
  std::string checksum;
  for (const char* name : {"grid", "quadtree", "cached_quadtree", "tiled"}) {
    ASSERT_TRUE(j["storages"].contains(name)) << name;
    const auto& s = j["storages"][name];
    for (const char* field : {"bytes_per_known_cell", "insert_ns_per_cell", "random_read_ns",
                              "window_stencil_ns_per_cell", "window_update_ns_per_cell"}) {
      ASSERT_TRUE(s.contains(field)) << name << " " << field;
      EXPECT_GE(s[field].get<double>(), 0.0) << name << " " << field;
    }
    EXPECT_GT(s["bytes_per_known_cell"].get<double>(), 0.0);
    EXPECT_GT(s["known_cells"].get<std::size_t>(), 10000u);
    if (checksum.empty()) checksum = s["checksum"];
    EXPECT_EQ(s["checksum"], checksum) << name;
    EXPECT_EQ(s["known_cells"], j["storages"]["grid"]["known_cells"]);
  }
  EXPECT_TRUE(j["checksums_identical"].get<bool>());
}

TEST(BenchAccessCli, BadInputIsAUsageErrorWithExitCode2) {
  auto r = run_burrow("bench access --storages grid,octree --quick");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("octree"), std::string::npos) << r.err;
  r = run_burrow("bench access --size-m -5");
  EXPECT_EQ(r.exit_code, 2);
  r = run_burrow("bench access --no-such-option");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no-such-option"), std::string::npos) << r.err;
  r = run_burrow("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace burrow::testing

namespace burrow::testing {
namespace {

TEST(BenchTerrainCli, QuickRunGivesTheSameResultsOnEveryStorage) {
  const auto r = run_burrow("bench terrain --quick --repeats 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["repeats"], 2);
  ASSERT_EQ(j["rows"].size(), 8u);  // four storages x two windows
  std::map<double, std::string> digest;
  for (const auto& row : j["rows"]) {
    const double side = row["window_side_m"];
    for (const char* f : {"cache_update_ms", "traversability_ms", "growing_ms", "cost_map_ms",
                          "frontiers_ms", "total_ms", "goal_astar_ms", "goal_dijkstra_ms"}) {
      EXPECT_GE(row[f].get<double>(), 0.0) << f;
    }
    EXPECT_GT(row["total_ms"].get<double>(), 0.0);
    EXPECT_GT(row["clusters"].get<int>(), 0);
    if (!digest.count(side)) digest[side] = row["result_digest"];
    EXPECT_EQ(row["result_digest"], digest[side]) << row["storage"] << " " << side;
  }
}

TEST(BenchTerrainCli, RepeatsOutOfRangeIsAUsageError) {
  const auto r = run_burrow("bench terrain --quick --repeats 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--repeats"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace burrow::testing
