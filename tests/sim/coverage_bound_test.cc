#include "burrow/sim/coverage_bound.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <queue>
#include <random>
#include <stdexcept>
#include <vector>

#include "burrow/sim/builtin_worlds.h"
#include "burrow/sim/ground_truth.h"

namespace burrow::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Raster distances written out again (8 neighbours, corners cut) for the reference.
std::vector<double> distances_from(const CoverageRaster& r, std::size_t s, bool floor_too) {
  const std::size_t n = r.floor.size();
  std::vector<double> d(n, kInf);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  d[s] = 0.0;
  open.push({0.0, s});
  while (!open.empty()) {
    const auto [dist, at] = open.top();
    open.pop();
    if (dist > d[at]) continue;
    const int row = static_cast<int>(at) / r.cols, col = static_cast<int>(at) % r.cols;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int nr = row + dr, nc = col + dc;
        if ((dr == 0 && dc == 0) || nr < 0 || nc < 0 || nr >= r.rows || nc >= r.cols) continue;
        const auto m = static_cast<std::size_t>(nr * r.cols + nc);
        const bool ok = r.reachable[m] > 0 || (floor_too && r.floor[m] != 0);
        if (!ok) continue;
        const double nd = dist + r.cell_m * ((dr != 0 && dc != 0) ? std::numbers::sqrt2 : 1.0);
        if (nd < d[m]) {
          d[m] = nd;
          open.push({nd, m});
        }
      }
    }
  }
  return d;
}

// The shortest walk from the start over reachable cells (centre to centre) after which the
// cells seen (floor distance at most `reach` from a cell the walk stood on) hold `coverage` of
// the reachable cells: Dijkstra over (cell, cells seen), all subsets. Up to ~16 reachable cells.
double shortest_covering_walk(const CoverageRaster& r, double reach, double coverage) {
  std::vector<std::size_t> cells;
  for (std::size_t c = 0; c < r.reachable.size(); ++c) {
    if (r.reachable[c] > 0) cells.push_back(c);
  }
  const std::size_t k = cells.size();
  std::vector<int> slot(r.reachable.size(), -1);
  for (std::size_t a = 0; a < k; ++a) slot[cells[a]] = static_cast<int>(a);
  std::vector<std::uint32_t> sees(k, 0);
  std::vector<std::vector<double>> step(k);
  for (std::size_t a = 0; a < k; ++a) {
    const std::vector<double> f = distances_from(r, cells[a], true);
    for (std::size_t b = 0; b < k; ++b) {
      if (f[cells[b]] <= reach) sees[a] |= 1u << b;
    }
    step[a] = distances_from(r, cells[a], false);
  }
  const double total = static_cast<double>(r.reachable_cells());
  const auto enough = [&](std::uint32_t seen) {
    double held = 0.0;
    for (std::size_t b = 0; b < k; ++b) {
      if (seen & (1u << b)) held += static_cast<double>(r.reachable[cells[b]]);
    }
    return held >= coverage * total;
  };
  const std::size_t states = k << k;
  std::vector<double> best(states, kInf);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const auto s0 = static_cast<std::size_t>(slot[r.start]);
  const std::size_t first = (s0 << k) | sees[s0];
  best[first] = 0.0;
  open.push({0.0, first});
  while (!open.empty()) {
    const auto [d, state] = open.top();
    open.pop();
    if (d > best[state]) continue;
    const std::size_t at = state >> k;
    const auto seen = static_cast<std::uint32_t>(state & ((std::size_t{1} << k) - 1));
    if (enough(seen)) return d;
    for (std::size_t b = 0; b < k; ++b) {
      const double len = step[at][cells[b]];
      if (b == at || !std::isfinite(len)) continue;
      const std::size_t next = (b << k) | (seen | sees[b]);
      if (d + len < best[next]) {
        best[next] = d + len;
        open.push({d + len, next});
      }
    }
  }
  return kInf;
}

// A random raster of 3 x 12 cells: 8-14 reachable cells laid by a random walk from the start
// (long shapes with branches, so that legs are longer than the bound's slack), random
// reachable counts, and a few floor-only cells.
CoverageRaster random_raster(std::mt19937& rng, double cell_m) {
  CoverageRaster r;
  r.rows = 3;
  r.cols = 12;
  r.cell_m = cell_m;
  const std::size_t n = 36;
  r.floor.assign(n, 0);
  r.reachable.assign(n, 0);
  std::uniform_int_distribution<int> count(1, 60);
  std::uniform_int_distribution<int> move(-1, 1);
  std::uniform_int_distribution<int> target(8, 14);
  std::uniform_int_distribution<int> cell(0, static_cast<int>(n) - 1);
  int row = 1, col = std::uniform_int_distribution<int>(0, 11)(rng);
  r.start = static_cast<std::size_t>(row * r.cols + col);
  r.reachable[r.start] = count(rng);
  const int want = target(rng);
  for (int added = 1; added < want;) {
    row = std::clamp(row + move(rng), 0, r.rows - 1);
    col = std::clamp(col + move(rng), 0, r.cols - 1);
    const auto c = static_cast<std::size_t>(row * r.cols + col);
    if (r.reachable[c] > 0) continue;
    r.reachable[c] = count(rng);
    ++added;
  }
  for (int f = 0; f < 4; ++f) r.floor[static_cast<std::size_t>(cell(rng))] = 1;
  return r;
}

TEST(CoverageBound, NeverAboveTheShortestCoveringWalk) {
  std::mt19937 rng(7);
  int positive = 0;
  for (int trial = 0; trial < 120; ++trial) {
    // Coarse cells of 3 m, so that a leg of a few cells is longer than the bound's slack.
    const CoverageRaster r = random_raster(rng, 3.0);
    std::uniform_real_distribution<double> reach(0.0, 2.0);
    std::uniform_real_distribution<double> share(0.9, 1.0);
    const CoverageBoundConfig config{reach(rng), share(rng), 400};
    const double walk = shortest_covering_walk(r, config.sensor_reach_m, config.coverage);
    const CoverageBound b = coverage_distance_bound(r, config);
    ASSERT_TRUE(std::isfinite(walk));
    EXPECT_LE(b.distance_m, walk + 1e-9) << "trial " << trial;
    EXPECT_GE(b.distance_m, 0.0);
    if (b.distance_m > 0.0) ++positive;
  }
  EXPECT_GT(positive, 10);  // the comparison is not only against a bound of 0 (16 here)
}

// A straight corridor one cell wide, the start at one end: to see `coverage` of it the robot
// must bring the sensor within reach of the cell at coverage x length, so the shortest walk is
// coverage x length - reach; the bound lies below it by at most its scale and slack.
TEST(CoverageBound, StraightCorridorClosedForm) {
  CoverageRaster r;
  r.rows = 1;
  r.cols = 2000;
  r.cell_m = 0.5;
  r.floor.assign(2000, 0);
  r.reachable.assign(2000, 10);
  r.start = 0;
  const double length = 1000.0;
  for (const double reach : {5.0, 30.0}) {
    const double optimum = 0.99 * length - reach;
    const CoverageBound b = coverage_distance_bound(r, {reach, 0.99, 400});
    EXPECT_LE(b.distance_m, optimum) << reach;
    const double scale = std::cos(std::numbers::pi / 8.0);
    // What the bound gives away: the leg's slack, the reach's slack and scale, Q's last cell.
    const double slack = 2.0 * std::numbers::sqrt2 * r.cell_m;
    EXPECT_GE(b.distance_m, scale * optimum - 2.0 * slack - (1.0 - scale) * reach - r.cell_m)
        << reach;
  }
}

// Two corridors from the start, 300 m and 100 m: both ends must be seen, so the walk goes to
// the nearer end and back and then on (the tree counts each leg once: at least the two legs).
TEST(CoverageBound, TwoBranchesBothCount) {
  CoverageRaster r;
  r.rows = 1;
  r.cols = 801;
  r.cell_m = 0.5;
  r.floor.assign(801, 0);
  r.reachable.assign(801, 10);
  r.start = 200;  // 100 m from one end, 300 m from the other
  const double reach = 10.0;
  const CoverageBound b = coverage_distance_bound(r, {reach, 0.99, 400});
  EXPECT_GE(b.witnesses.size(), 2u);
  // Each end's last 1 % of the cells (4 m) must come within reach: at least both legs.
  const double legs = (300.0 - 4.0 - reach) + (100.0 - 4.0 - reach);
  EXPECT_LE(b.distance_m, legs + 1e-9);
  EXPECT_GE(b.distance_m, std::cos(std::numbers::pi / 8.0) * legs - 20.0);
}

TEST(CoverageBound, BadInputIsAnError) {
  CoverageRaster r;
  r.rows = 1;
  r.cols = 3;
  r.floor.assign(3, 0);
  r.reachable = {1, 1, 0};
  EXPECT_THROW(coverage_distance_bound(r, {-1.0, 0.99, 10}), std::invalid_argument);
  EXPECT_THROW(coverage_distance_bound(r, {1.0, 0.0, 10}), std::invalid_argument);
  EXPECT_THROW(coverage_distance_bound(r, {1.0, 1.5, 10}), std::invalid_argument);
  EXPECT_THROW(coverage_distance_bound(r, {1.0, 0.99, 0}), std::invalid_argument);
  r.start = 2;  // not reachable
  EXPECT_THROW(coverage_distance_bound(r, {1.0, 0.99, 10}), std::invalid_argument);
  r.start = 0;
  r.reachable.pop_back();
  EXPECT_THROW(coverage_distance_bound(r, {1.0, 0.99, 10}), std::invalid_argument);
}

TEST(CoverageBound, RasterOfAGroundTruthKeepsItsReachableCells) {
  const World world = make_builtin_world("demo_tunnel", 1);
  GroundTruthConfig gtc;
  gtc.robot_radius = 0.5;
  gtc.g_max = 0.08;
  const GroundTruth truth = compute_ground_truth(world, gtc);
  const CoverageRaster r = coverage_raster(truth, 8);
  EXPECT_EQ(r.reachable_cells(), truth.reachable_cells());
  EXPECT_GT(r.reachable[r.start], 0);
  EXPECT_DOUBLE_EQ(r.cell_m, 8 * truth.geometry().resolution());
  const CoverageBound b = coverage_distance_bound(r, {30.0, 0.99, 400});
  EXPECT_GE(b.distance_m, 0.0);
  EXPECT_THROW(coverage_raster(truth, 0), std::invalid_argument);
}

}  // namespace
}  // namespace burrow::sim
