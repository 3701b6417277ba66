// The fusion's conflict rule (map/fusion.h) against closed forms and a scalar reference, and
// the same result from every storage.

#include "burrow/map/fusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "burrow/map/cached_quadtree.h"
#include "burrow/map/dense_grid.h"
#include "burrow/map/quadtree.h"
#include "burrow/map/tiled_tree.h"
#include "cell_test_util.h"

namespace burrow::map {
namespace {

TEST(FusionConflict, ClosedFormCases) {
  const Cell certain{0.0f, 1e-4f};
  // 0.5 m off, sqrt(1e-4 + 1e-2) = 0.1005 m: 4.97 sigmas.
  const HeightMeasurement far_off{0.5f, 1e-2f};
  EXPECT_TRUE(is_conflict(certain, far_off, 3.0));
  EXPECT_TRUE(is_conflict(certain, far_off, 4.9));
  EXPECT_FALSE(is_conflict(certain, far_off, 5.0));
  EXPECT_FALSE(is_conflict(certain, far_off, 0.0));  // 0: the rule is off
  // The measurement the more certain one: no conflict, whatever the distance.
  EXPECT_FALSE(is_conflict(Cell{0.0f, 1e-2f}, HeightMeasurement{5.0f, 1e-4f}, 3.0));
  EXPECT_FALSE(is_conflict(Cell{0.0f, 1e-2f}, HeightMeasurement{5.0f, 1e-2f}, 3.0));  // equal
  // Within the bound.
  EXPECT_FALSE(is_conflict(certain, HeightMeasurement{0.25f, 1e-2f}, 3.0));
  // Below the cell as above it.
  EXPECT_TRUE(is_conflict(certain, HeightMeasurement{-0.5f, 1e-2f}, 3.0));

  // A conflict moves the cell halfway: equal variances in equations (1)-(2).
  const Cell reset = conflict_prior(certain, far_off, 3.0);
  EXPECT_EQ(reset.height, 0.0f);
  EXPECT_EQ(reset.variance, 1e-2f);
  const Cell after = fuse(reset, far_off);
  EXPECT_FLOAT_EQ(after.height, 0.25f);
  EXPECT_FLOAT_EQ(after.variance, 0.5e-2f);
  // Without a conflict the prior is unchanged.
  EXPECT_EQ(conflict_prior(certain, HeightMeasurement{0.01f, 1e-2f}, 3.0), certain);
}

TEST(FusionConflict, ValidationNamesTheField) {
  validate(FusionConfig{});
  validate(FusionConfig{3.0});
  for (const double bad : {-1.0, std::nan(""), static_cast<double>(INFINITY)}) {
    try {
      validate(FusionConfig{bad});
      ADD_FAILURE() << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("fusion.conflict_sigmas"), std::string::npos);
    }
  }
}

// The failure the rule is for: a cell seen from afar many times (each far measurement noisy,
// together a small variance, and biased: the grazing rays hit a ledge 0.6 m above the floor),
// then from close by. The plain update stays near the far heights for dozens of near scans;
// with the rule the cell reaches the floor within a few.
TEST(FusionConflict, NearScansOvercomeManyBiasedFarScans) {
  const WindowConfig w{4.0};
  const CellIndex c{3, -2};
  auto run = [&](double k, int near_scans) {
    DenseGrid grid(MapGeometry{}, w);
    const FusionConfig f{k};
    const std::vector<CellMeasurement> far{{c, {0.6f, 0.09f}}};  // 0.3 m sigma
    for (int n = 0; n < 400; ++n) fuse_cloud(grid, far, f);
    const std::vector<CellMeasurement> near{{c, {0.0f, 4e-4f}}};  // 2 cm sigma
    std::size_t conflicts = 0;
    for (int n = 0; n < near_scans; ++n) conflicts += fuse_cloud(grid, near, f);
    return std::pair{*grid.find(c), conflicts};
  };
  // Plain: the far prior has variance 0.09 / 400 = 2.25e-4, less than a near measurement's,
  // so each near scan moves the cell by at most its share; after 5 the cell is still 0.1 m up.
  const auto [plain, none] = run(0.0, 5);
  EXPECT_EQ(none, 0u);
  EXPECT_GT(plain.height, 0.1f);
  // With 3 sigmas, each near scan that is still 3 sigmas off halves the distance (0.3, 0.15,
  // 0.075, ...); once within 3 sigmas the plain update finishes. Closed form of the first: 0.3.
  const auto [one, c1] = run(3.0, 1);
  EXPECT_EQ(c1, 1u);
  EXPECT_FLOAT_EQ(one.height, 0.3f);
  const auto [ruled, conflicts] = run(3.0, 5);
  EXPECT_GE(conflicts, 2u);
  EXPECT_LT(ruled.height, 0.05f);
  EXPECT_LT(ruled.height, plain.height / 2.0f);
}

// A scalar reference of fuse_cloud, written out from its definition: every prior is judged
// before any measurement of the batch is fused.
struct ConflictReference {
  std::map<std::pair<int, int>, std::pair<float, float>> cells;  // height, variance, as stored
  std::size_t fuse_cloud(const std::vector<CellMeasurement>& batch, double k) {
    std::size_t conflicts = 0;
    for (const CellMeasurement& m : batch) {
      auto it = cells.find({m.index.i, m.index.j});
      if (it == cells.end()) continue;
      auto& [h, v] = it->second;
      const double z = m.measurement.height, vz = m.measurement.variance;
      if (double{v} < vz && std::abs(double{h} - z) > k * std::sqrt(double{v} + vz)) {
        v = m.measurement.variance;
        ++conflicts;
      }
    }
    for (const CellMeasurement& m : batch) {
      auto [it, fresh] =
          cells.try_emplace({m.index.i, m.index.j}, m.measurement.height, m.measurement.variance);
      if (fresh) continue;
      // Equations (1)-(2) in double, rounded to float as a storage keeps the cell.
      const double z = m.measurement.height, vz = m.measurement.variance;
      const double h = it->second.first, v = it->second.second;
      it->second = {static_cast<float>((vz * h + v * z) / (vz + v)),
                    static_cast<float>((vz * v) / (vz + v))};
    }
    return conflicts;
  }
};

// One measurement per cell in a cloud, as the measurement builder gives; heights from two
// surfaces 0.4 m apart so that conflicts occur, variances spread over three decades.
std::vector<CellMeasurement> two_surface_cloud(std::mt19937_64& rng, CellIndex centre) {
  std::uniform_int_distribution<int> off(-12, 12), coin(0, 3);
  std::uniform_real_distribution<float> noise(-0.02f, 0.02f), log_var(-9.0f, -2.0f);
  std::map<std::pair<int, int>, HeightMeasurement> cells;
  const int n = std::uniform_int_distribution<int>(1, 300)(rng);
  for (int k = 0; k < n; ++k) {
    const CellIndex c{centre.i + off(rng), centre.j + off(rng)};
    const float h = (coin(rng) == 0 ? 0.4f : 0.0f) + noise(rng);
    cells[{c.i, c.j}] = {h, std::exp(log_var(rng))};
  }
  std::vector<CellMeasurement> cloud;
  for (const auto& [ij, m] : cells) cloud.push_back({{ij.first, ij.second}, m});
  std::shuffle(cloud.begin(), cloud.end(), rng);
  return cloud;
}

TEST(FusionConflict, EveryStorageMatchesTheScalarReference) {
  const WindowConfig w{2.0};  // 41 x 41 cells: clouds straddle the window's edge
  DenseGrid grid(MapGeometry{}, w);
  Quadtree tree(MapGeometry{}, w);
  CachedQuadtree cached(MapGeometry{}, w);
  TiledTree tiled(MapGeometry{}, w);
  ConflictReference reference;
  std::mt19937_64 rng(20261220);
  std::uniform_int_distribution<int> step(-3, 3);
  CellIndex robot{0, 0};
  std::size_t total = 0;
  for (int scan = 0; scan < 300; ++scan) {
    robot = {robot.i + step(rng), robot.j + step(rng)};
    const std::vector<CellMeasurement> cloud = two_surface_cloud(rng, robot);
    const std::size_t expected = reference.fuse_cloud(cloud, 3.0);
    total += expected;
    auto fuse_into = [&](auto& s) {
      s.update_window(robot);
      EXPECT_EQ(fuse_cloud(s, cloud, FusionConfig{3.0}), expected) << "scan " << scan;
    };
    fuse_into(grid);
    fuse_into(tree);
    fuse_into(cached);
    fuse_into(tiled);
  }
  ASSERT_GT(total, 100u) << "the clouds must give conflicts for this test to mean anything";
  ASSERT_EQ(grid.known_cells(), reference.cells.size());
  for (const auto& [ij, hv] : reference.cells) {
    const CellIndex c{ij.first, ij.second};
    const std::optional<Cell> g = grid.find(c);
    ASSERT_TRUE(g.has_value());
    ASSERT_EQ(g->height, hv.first) << c.i << "," << c.j;
    ASSERT_EQ(g->variance, hv.second) << c.i << "," << c.j;
    ASSERT_TRUE(test_util::same_bits(tree.find(c), g));
    ASSERT_TRUE(test_util::same_bits(cached.find(c), g));
    ASSERT_TRUE(test_util::same_bits(tiled.find(c), g));
  }
}

TEST(FusionConflict, OffIsThePlainUpdate) {
  const WindowConfig w{2.0};
  DenseGrid ruled_off(MapGeometry{}, w), plain(MapGeometry{}, w);
  std::mt19937_64 rng(7);
  for (int scan = 0; scan < 50; ++scan) {
    const std::vector<CellMeasurement> cloud = two_surface_cloud(rng, {0, 0});
    EXPECT_EQ(fuse_cloud(ruled_off, cloud, FusionConfig{0.0}), 0u);
    plain.fuse_all(cloud);
  }
  plain.for_each_known(
      [&](CellIndex c, const Cell& v) { ASSERT_TRUE(test_util::same_bits(ruled_off.find(c), v)); });
}

}  // namespace
}  // namespace burrow::map
