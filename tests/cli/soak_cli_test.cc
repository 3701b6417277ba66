// The short soak in CI: `burrow soak` for a few hundred metres on demo_tunnel (the tour crosses
// it several times, so the robot re-enters mapped tunnels) and its series checked for
// completeness and consistency. Nothing here depends on how fast the machine is: the verdict's
// latency figures are wall-clock and only their presence is checked.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_helpers.h"

namespace burrow::testing {
namespace {

// Under AddressSanitizer the binary's resident memory holds the allocator's quarantine of freed
// blocks (hundreds of MiB), so it says nothing about the program's own memory.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

// Index of a named field in a "<name>_fields" array.
std::size_t field(const nlohmann::json& fields, const std::string& name) {
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (fields[k] == name) return k;
  }
  ADD_FAILURE() << "no field " << name;
  return 0;
}

TEST(SoakCli, ShortTourSeriesIsCompleteAndConsistent) {
  const auto dir = fresh_dir("soak_cli");
  const auto r = run_burrow("soak --world demo_tunnel --distance-km 0.2 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("verdict:"), std::string::npos) << r.out;
  const nlohmann::json rep = read_json(dir / "soak.json");
  EXPECT_EQ(rep["config"]["world"], "demo_tunnel");
  EXPECT_EQ(rep["config"]["storage"], "tiled");
  EXPECT_EQ(rep["config"]["robot"], "wheeled");
  const auto& totals = rep["totals"];
  EXPECT_EQ(totals["termination"], "distance");
  const double distance = totals["distance_m"].get<double>();
  EXPECT_GE(distance, 200.0);
  EXPECT_LT(distance, 201.0);  // it stops once the distance is driven
  EXPECT_GE(totals["legs"].get<int>(), 2);

  const auto& f = rep["series_fields"];
  const auto& series = rep["series"];
  const std::size_t t_ = field(f, "sim_time_s"), d_ = field(f, "distance_m"),
                    known_ = field(f, "known_cells"), bytes_ = field(f, "map_bytes"),
                    bpc_ = field(f, "bytes_per_known_cell"), rss_ = field(f, "resident_bytes"),
                    cov_ = field(f, "coverage"), scans_ = field(f, "window_scans"),
                    p50_ = field(f, "step_ms_p50"), p99_ = field(f, "step_ms_p99"),
                    max_ = field(f, "step_ms_max"), cpu_ = field(f, "cpu_ms_p99");
  // A row every 2 s of sim time from 0, and one at the end.
  const double sim_time = totals["sim_time_s"].get<double>();
  ASSERT_GE(series.size(), 10u);
  EXPECT_EQ(series.size(), static_cast<std::size_t>(std::floor(sim_time / 2.0 + 1e-6)) + 2);
  EXPECT_DOUBLE_EQ(series.front()[t_].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(series.front()[d_].get<double>(), 0.0);
  EXPECT_NEAR(series.back()[t_].get<double>(), sim_time, 1e-9);
  EXPECT_NEAR(series.back()[d_].get<double>(), distance, 1e-9);
  EXPECT_EQ(series.back()[known_], totals["map"]["known_cells"]);
  EXPECT_EQ(series.back()[bytes_], totals["map"]["memory_bytes"]);

  std::int64_t scans = 0;
  const double rss0 = series.front()[rss_].get<double>();
  double rss_max = rss0;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& b = series[k];
    const auto known = b[known_].get<std::size_t>();
    const auto bytes = b[bytes_].get<std::size_t>();
    ASSERT_GT(known, 0u) << k;
    EXPECT_NEAR(b[bpc_].get<double>(), static_cast<double>(bytes) / static_cast<double>(known),
                1e-9)
        << k;
    EXPECT_GT(b[rss_].get<std::size_t>(), 0u) << k;
    rss_max = std::max(rss_max, b[rss_].get<double>());
    EXPECT_GE(b[cov_].get<double>(), 0.0);
    EXPECT_LE(b[cov_].get<double>(), 1.0);
    const auto n = b[scans_].get<std::int64_t>();
    scans += n;
    if (n > 0) {
      EXPECT_GT(b[p50_].get<double>(), 0.0) << k;
      EXPECT_LE(b[p50_].get<double>(), b[p99_].get<double>()) << k;
      EXPECT_LE(b[p99_].get<double>(), b[max_].get<double>()) << k;
      EXPECT_GT(b[cpu_].get<double>(), 0.0) << k;
    }
    if (k == 0) continue;
    const auto& a = series[k - 1];
    if (k + 1 < series.size()) {
      EXPECT_NEAR(b[t_].get<double>() - a[t_].get<double>(), 2.0, 1e-6) << k;
    }
    EXPECT_GE(b[d_].get<double>(), a[d_].get<double>()) << k;  // distance grows
    EXPECT_GE(known, a[known_].get<std::size_t>()) << k;       // cells are never forgotten
    // The map's memory grows only with new known cells.
    if (known == a[known_].get<std::size_t>()) {
      EXPECT_EQ(bytes, a[bytes_].get<std::size_t>()) << k;
    } else {
      EXPECT_GE(bytes, a[bytes_].get<std::size_t>()) << k;
    }
  }
  EXPECT_EQ(scans, totals["scans"].get<std::int64_t>());  // every scan in one window
  EXPECT_GT(series.back()[d_].get<double>(), series[series.size() / 2][d_].get<double>());
  // Resident memory bounded: what the map added plus a margin for the explorer's own state.
  const double map_growth = series.back()[bytes_].get<double>() - series[0][bytes_].get<double>();
  if (kAddressSanitizer) {
    std::printf("resident memory bound not checked under AddressSanitizer (quarantine)\n");
  } else {
    EXPECT_LT(rss_max - rss0, map_growth + 64.0 * 1024 * 1024);
  }

  // Ten tenths of the distance, every scan in one of them.
  const auto& tf = rep["tenths_fields"];
  const auto& tenths = rep["tenths"];
  ASSERT_EQ(tenths.size(), 10u);
  std::int64_t tenth_scans = 0;
  for (std::size_t k = 0; k < tenths.size(); ++k) {
    const auto& b = tenths[k];
    EXPECT_EQ(b[field(tf, "tenth")].get<std::size_t>(), k);
    EXPECT_GE(b[field(tf, "from_m")].get<double>(), 20.0 * static_cast<double>(k) - 1e-9);
    EXPECT_LE(b[field(tf, "from_m")].get<double>(), b[field(tf, "to_m")].get<double>());
    EXPECT_LE(b[field(tf, "step_ms_p50")].get<double>(), b[field(tf, "step_ms_p99")].get<double>());
    tenth_scans += b[field(tf, "scans")].get<std::int64_t>();
    if (k > 0) {
      EXPECT_GE(b[field(tf, "known_cells")].get<std::size_t>(),
                tenths[k - 1][field(tf, "known_cells")].get<std::size_t>());
    }
  }
  EXPECT_EQ(tenth_scans, totals["scans"].get<std::int64_t>());
  EXPECT_NEAR(tenths.back()[field(tf, "to_m")].get<double>(), distance, 1e-9);
  // The tour re-enters what it mapped: demo_tunnel is mapped within the first 100 m, and the
  // last tenth adds little.
  const auto known_at = [&](std::size_t k) {
    return tenths[k][field(tf, "known_cells")].get<double>();
  };
  EXPECT_GT(totals["coverage"].get<double>(), 0.9);
  // What the sensor measured, placed with the true pose, and the drift the map was drawn with.
  EXPECT_GT(totals["observed_coverage"].get<double>(), 0.9);
  EXPECT_LE(totals["observed_coverage"].get<double>(), 1.0);
  const auto& loc = totals["localization"];
  EXPECT_GT(loc["position_error_m"].get<double>(), 0.0);
  EXPECT_GE(loc["max_position_error_m"].get<double>(), loc["position_error_m"].get<double>());
  EXPECT_TRUE(std::isfinite(loc["yaw_error_rad"].get<double>()));
  EXPECT_LT(known_at(9) - known_at(8), 0.1 * known_at(9));

  // The verdict: every criterion judged (whether it holds depends on the machine's load).
  const auto& v = rep["verdict"];
  EXPECT_TRUE(v["flat"].is_boolean());
  EXPECT_TRUE(v["bytes_per_known_cell"]["flat"].is_boolean());
  EXPECT_TRUE(v["resident_memory"]["ok"].is_boolean());
  EXPECT_TRUE(v["p99_latency"]["flat"].is_boolean());
  EXPECT_EQ(v["map_growth_without_new_cells_rows"].get<int>(), 0);
  EXPECT_EQ(rep["verdict_lines"].size(), 5u);

  // soak.csv: the same series.
  std::ifstream csv(dir / "soak.csv");
  std::string header;
  std::getline(csv, header);
  std::string expected;
  for (const auto& name : f) {
    if (!expected.empty()) expected += ',';
    expected += name.get<std::string>();
  }
  EXPECT_EQ(header, expected);
  std::size_t lines = 0;
  for (std::string line; std::getline(csv, line);) {
    std::stringstream ss(line);
    std::string first;
    std::getline(ss, first, ',');
    EXPECT_NEAR(std::stod(first), series[lines][t_].get<double>(), 1e-6) << lines;
    ++lines;
  }
  EXPECT_EQ(lines, series.size());
}

TEST(SoakCli, SameSeedSameRun) {
  auto run = [](const std::string& name, int seed) {
    const auto dir = fresh_dir(name);
    const auto r = run_burrow("soak --world demo_tunnel --distance-km 0.04 --seed " +
                              std::to_string(seed) + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return read_json(dir / "soak.json")["totals"];
  };
  const auto a = run("soak_seed_a", 3);
  const auto b = run("soak_seed_b", 3);
  EXPECT_EQ(a["map"]["checksum"], b["map"]["checksum"]);
  EXPECT_EQ(a["sim_time_s"], b["sim_time_s"]);
  EXPECT_EQ(a["distance_m"], b["distance_m"]);
  EXPECT_EQ(a["scans"], b["scans"]);
  EXPECT_EQ(a["planned_m"], b["planned_m"]);
}

// Without drift the map is drawn where the sensor measured: both coverages are one number.
TEST(SoakCli, PerfectLocalizationObservesWhatTheMapKnows) {
  const auto dir = fresh_dir("soak_perfect");
  const auto r = run_burrow(
      "soak --world demo_tunnel --distance-km 0.04 --perfect-localization --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto totals = read_json(dir / "soak.json")["totals"];
  EXPECT_GT(totals["coverage"].get<double>(), 0.0);
  EXPECT_EQ(totals["observed_coverage"].get<double>(), totals["coverage"].get<double>());
  EXPECT_EQ(totals["localization"]["max_position_error_m"].get<double>(), 0.0);
  EXPECT_EQ(totals["localization"]["yaw_error_rad"].get<double>(), 0.0);
}

}  // namespace
}  // namespace burrow::testing
