// The short soak: a mission's report.json carries a time series of known cells, map memory,
// resident memory and per-scan latency; over a mission the map's memory grows only with what it
// knows (the long run's figures are in docs/reliability.md).

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"

namespace burrow::testing {
namespace {

TEST(SoakSeries, MapMemoryGrowsOnlyWithKnownCells) {
  const auto dir = fresh_dir("soak_series");
  const auto r = run_burrow("explore --storage tiled --max-sim-time 30 --autosave-period 0 --out " +
                            dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "report.json");
  const nlohmann::json rep = nlohmann::json::parse(in);
  const auto& series = rep["series"];
  // One row per coverage sample (every 2 s of sim time, and at the end).
  ASSERT_EQ(series.size(), rep["coverage_curve"].size());
  ASSERT_GE(series.size(), 10u);
  const auto& last = series.back();
  EXPECT_EQ(last[1].get<std::size_t>(), rep["map"]["known_cells"].get<std::size_t>());
  EXPECT_EQ(last[2].get<std::size_t>(), rep["map"]["memory_bytes"].get<std::size_t>());
  for (std::size_t k = 1; k < series.size(); ++k) {
    const auto& a = series[k - 1];
    const auto& b = series[k];
    EXPECT_GE(b[0].get<double>(), a[0].get<double>()) << k;
    // Cells are never forgotten.
    EXPECT_GE(b[1].get<std::size_t>(), a[1].get<std::size_t>()) << k;
    // No new known cell, no new memory: nothing in the map grows with time alone.
    if (b[1].get<std::size_t>() == a[1].get<std::size_t>()) {
      EXPECT_EQ(b[2].get<std::size_t>(), a[2].get<std::size_t>()) << k;
    } else {
      EXPECT_GE(b[2].get<std::size_t>(), a[2].get<std::size_t>()) << k;
    }
    EXPECT_GE(b[4].get<double>(), 0.0);
    EXPECT_GT(b[3].get<std::size_t>(), 0u);  // resident memory read from /proc/self/statm
  }
}

}  // namespace
}  // namespace burrow::testing
