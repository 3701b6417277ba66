#include "burrow/io/map_export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "burrow/io/npy.h"
#include "burrow/map/dense_grid.h"
#include "temp_dir.h"

namespace burrow::io {
namespace {

using map::Cell;
using map::CellBox;
using map::CellIndex;
using map::DenseGrid;
using testing::TempDir;

// A grid with scattered known cells around the origin, many at negative indices.
DenseGrid make_grid(std::uint32_t seed, int count) {
  DenseGrid g(map::MapGeometry(0.1));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> idx(-40, 25);
  std::uniform_real_distribution<float> h(-3.0f, 5.0f), v(0.001f, 0.5f);
  for (int k = 0; k < count; ++k) g.set({idx(rng), idx(rng)}, Cell{h(rng), v(rng)});
  return g;
}

// Brute-force reference: every cell of the box, looked up one by one.
void expect_matches(const DenseGrid& g, const CellBox& box, const MapLayers& m) {
  ASSERT_EQ(m.box, box);
  ASSERT_EQ(m.rows, static_cast<std::size_t>(box.rows()));
  ASSERT_EQ(m.cols, static_cast<std::size_t>(box.cols()));
  ASSERT_EQ(m.height.size(), m.rows * m.cols);
  ASSERT_EQ(m.variance.size(), m.rows * m.cols);
  std::size_t known = 0;
  for (std::size_t r = 0; r < m.rows; ++r) {
    for (std::size_t c = 0; c < m.cols; ++c) {
      const CellIndex cell{box.min.i + static_cast<int>(r), box.min.j + static_cast<int>(c)};
      const auto v = g.find(cell);
      const std::size_t k = r * m.cols + c;
      if (v) {
        ++known;
        EXPECT_EQ(m.height[k], v->height) << r << "," << c;
        EXPECT_EQ(m.variance[k], v->variance) << r << "," << c;
        EXPECT_TRUE(m.is_known(r, c));
      } else {
        EXPECT_TRUE(std::isnan(m.height[k])) << r << "," << c;
        EXPECT_TRUE(std::isnan(m.variance[k])) << r << "," << c;
        EXPECT_FALSE(m.is_known(r, c));
      }
    }
  }
  EXPECT_EQ(m.known, known);
}

TEST(MapExport, BoxesAtNegativeIndicesMatchCellByCell) {
  const DenseGrid g = make_grid(3, 400);
  const CellBox boxes[] = {
      {{-40, -40}, {26, 26}},    // everything: fewer known cells than box cells (scan path)
      {{-10, -30}, {-2, -25}},   // small, all negative (lookup path)
      {{-45, 20}, {-35, 30}},    // partly outside the known area
      {{100, 100}, {103, 104}},  // nowhere near: all unknown
      CellBox::single({-7, -3}),
  };
  for (const auto& box : boxes) expect_matches(g, box, extract_layers(g, box));
}

TEST(MapExport, WholeMapIsTheKnownBoundsAndBothPathsAgree) {
  DenseGrid g(map::MapGeometry(0.25));
  g.set({-5, -9}, Cell{1.5f, 0.1f});
  g.set({2, 3}, Cell{-2.0f, 0.2f});
  g.set({-5, 3}, Cell{0.25f, 0.3f});
  const MapLayers m = extract_layers(g);
  EXPECT_EQ(m.box, (CellBox{{-5, -9}, {3, 4}}));
  EXPECT_EQ(m.resolution, 0.25);
  expect_matches(g, m.box, m);
  EXPECT_EQ(m.known, 3u);
  // Element [r][c] is cell (min.i + r, min.j + c).
  EXPECT_EQ(m.height[0 * m.cols + 0], 1.5f);
  EXPECT_EQ(m.height[7 * m.cols + 12], -2.0f);
  EXPECT_EQ(m.height[0 * m.cols + 12], 0.25f);

  // A dense grid: the per-cell lookup path; the same cells must come out.
  DenseGrid full(map::MapGeometry(0.25));
  for (int i = -3; i < 3; ++i) {
    for (int j = -2; j < 2; ++j) full.set({i, j}, Cell{static_cast<float>(i * 10 + j), 1.0f});
  }
  expect_matches(full, CellBox{{-3, -2}, {3, 2}}, extract_layers(full, CellBox{{-3, -2}, {3, 2}}));
  expect_matches(full, CellBox{{-4, -3}, {4, 3}}, extract_layers(full, CellBox{{-4, -3}, {4, 3}}));
}

TEST(MapExport, EmptyMapAndEmptyBoxGiveZeroByZero) {
  const DenseGrid empty;
  const MapLayers m = extract_layers(empty);
  EXPECT_EQ(m.rows, 0u);
  EXPECT_EQ(m.cols, 0u);
  EXPECT_TRUE(m.height.empty());
  const DenseGrid g = make_grid(5, 10);
  const MapLayers e = extract_layers(g, CellBox{{3, 3}, {3, 9}});
  EXPECT_EQ(e.rows * e.cols, 0u);
  EXPECT_THROW(make_unknown_layers(CellBox{{-100000, -100000}, {100000, 100000}}, 0.1),
               std::length_error);
}

TEST(MapExport, NpyFilesHoldHeightAndVarianceInRowMajorOrder) {
  TempDir dir;
  const DenseGrid g = make_grid(9, 150);
  const CellBox box{{-20, -35}, {5, -10}};
  export_npy(g, box, dir / "h.npy", dir / "v.npy");
  const NpyArray h = read_npy(dir / "h.npy");
  const NpyArray v = read_npy(dir / "v.npy");
  for (const NpyArray* a : {&h, &v}) {
    EXPECT_EQ(a->dtype, DType::kFloat32);
    EXPECT_EQ(a->shape, (std::vector<std::size_t>{25, 25}));
  }
  int known = 0;
  for (std::size_t r = 0; r < 25; ++r) {
    for (std::size_t c = 0; c < 25; ++c) {
      const auto cell = g.find({box.min.i + static_cast<int>(r), box.min.j + static_cast<int>(c)});
      const std::size_t k = r * 25 + c;
      if (cell) {
        ++known;
        EXPECT_EQ(h.at(k), cell->height);
        EXPECT_EQ(v.at(k), cell->variance);
      } else {
        EXPECT_TRUE(std::isnan(h.at(k)));
        EXPECT_TRUE(std::isnan(v.at(k)));
      }
    }
  }
  EXPECT_GT(known, 5);
}

}  // namespace
}  // namespace burrow::io
