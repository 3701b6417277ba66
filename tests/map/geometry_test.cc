#include "burrow/map/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "burrow/map/cell.h"
#include "burrow/map/dense_grid.h"

namespace burrow::map {
namespace {

TEST(MapGeometry, IndexAndCentreRoundTripAtNegativeAndLargeCoordinates) {
  const MapGeometry g(0.075);
  for (double x : {-10000.0, -1234.5678, -0.075, -1e-9, 0.0, 0.0749, 0.075, 9999.99, 10000.0}) {
    for (double y : {-10000.0, -0.01, 0.0, 5000.123}) {
      const CellIndex c = g.index_of(x, y);
      const Point2 p = g.centre_of(c);
      // The centre is within half a cell of the position, and maps back to the same cell.
      EXPECT_LE(std::abs(p.x - x), 0.0375 + 1e-9) << x;
      EXPECT_LE(std::abs(p.y - y), 0.0375 + 1e-9) << y;
      EXPECT_EQ(g.index_of(p), c);
    }
  }
  EXPECT_EQ(g.index_of(-1e-9, 0.0), (CellIndex{-1, 0}));  // floor, not truncation
  EXPECT_EQ(g.index_of(-0.075, 0.0), (CellIndex{-1, 0}));
  EXPECT_EQ(g.index_of(-0.0751, 0.0), (CellIndex{-2, 0}));
  // +-10 km at 7.5 cm is far inside the index range.
  EXPECT_EQ(g.index_of(10000.0, -10000.0), (CellIndex{133333, -133334}));
}

TEST(MapGeometry, RejectsUnaddressablePositionsAndBadResolution) {
  const MapGeometry g(0.075);
  EXPECT_FALSE(g.try_index_of(std::numeric_limits<double>::quiet_NaN(), 0.0));
  EXPECT_FALSE(g.try_index_of(0.0, std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(g.try_index_of(1e12, 0.0));  // beyond 2^31 cells
  EXPECT_THROW(g.index_of(-1e12, 0.0), std::out_of_range);
  const double edge = 2147483647.0 * 0.075;
  EXPECT_TRUE(g.try_index_of(edge, -edge));
  EXPECT_THROW(MapGeometry(0.0), std::invalid_argument);
  EXPECT_THROW(MapGeometry(-0.1), std::invalid_argument);
  EXPECT_THROW(MapGeometry(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

// try_index_of's own floor against std::floor: random positions over many scales, positions
// on and one ulp either side of cell borders, and the ends of the index range.
TEST(MapGeometry, TryIndexOfIsFloorOfTheQuotient) {
  const auto reference = [](const MapGeometry& g, double x, double y) -> std::optional<CellIndex> {
    const double fi = std::floor(x / g.resolution());
    const double fj = std::floor(y / g.resolution());
    const double lo = -2147483648.0, hi = 2147483647.0;
    if (!(fi >= lo && fi <= hi && fj >= lo && fj <= hi)) return std::nullopt;
    return CellIndex{static_cast<std::int32_t>(fi), static_cast<std::int32_t>(fj)};
  };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-12, 34);
  std::size_t checked = 0;
  for (const double res : {0.075, 0.05, 0.1, 1.0, 0.3}) {
    const MapGeometry g(res);
    std::vector<double> xs;
    for (int k = 0; k < 20000; ++k) xs.push_back(unit(rng) * std::ldexp(1.0, exponent(rng)));
    for (const double cell : {0.0, 1.0, -1.0, 7.0, -7.0, 133333.0, -133334.0, 2147483647.0,
                              -2147483648.0, 2147483648.0, -2147483649.0}) {
      const double x = cell * res;
      xs.push_back(x);
      xs.push_back(std::nextafter(x, -INFINITY));
      xs.push_back(std::nextafter(x, INFINITY));
    }
    // Every border of the cells around the origin and far out, where the product by the
    // inverse and the quotient can fall on different sides.
    for (std::int64_t k = -3000; k <= 3000; ++k) {
      for (const std::int64_t base :
           {std::int64_t{0}, std::int64_t{1} << 20, -(std::int64_t{1} << 28)}) {
        const double x = static_cast<double>(base + k) * res;
        xs.push_back(x);
        xs.push_back(std::nextafter(x, -INFINITY));
        xs.push_back(std::nextafter(x, INFINITY));
      }
    }
    for (const double x : xs) {
      for (const double y : {0.0, -0.0, 1e-300, -1e-300, x}) {
        ASSERT_EQ(g.try_index_of(x, y), reference(g, x, y)) << res << " " << x << " " << y;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 500000u);
}

TEST(Fusion, MatchesEquationsOneAndTwo) {
  const Cell prior{2.0f, 0.04f};
  const HeightMeasurement z{1.0f, 0.01f};
  const Cell c = fuse(prior, z);
  EXPECT_NEAR(c.height, (0.01 * 2.0 + 0.04 * 1.0) / 0.05, 1e-7);
  EXPECT_NEAR(c.variance, 0.01 * 0.04 / 0.05, 1e-9);
  EXPECT_TRUE(is_valid(z));
  EXPECT_FALSE(is_valid({1.0f, 0.0f}));
  EXPECT_FALSE(is_valid({std::numeric_limits<float>::quiet_NaN(), 1.0f}));
}

TEST(DenseGrid, GrowsInEveryDirectionAndKeepsCells) {
  DenseGrid g;
  const CellIndex cells[] = {{0, 0}, {-500, 3}, {400, -700}, {-20, 900}, {3, 3}};
  float h = 0.0f;
  for (const auto& c : cells) g.set(c, {h += 1.0f, 0.5f});
  h = 0.0f;
  for (const auto& c : cells) {
    const auto v = g.find(c);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->height, h += 1.0f);
  }
  EXPECT_EQ(g.known_cells(), 5u);
  EXPECT_EQ(*g.known_bounds(), (CellBox{{-500, -700}, {401, 901}}));
  EXPECT_FALSE(g.find({1, 1}));
  g.shrink_to_fit();
  EXPECT_EQ(g.allocated_box(), *g.known_bounds());
  EXPECT_EQ(g.memory().bytes, sizeof(DenseGrid) + 9u * 901u * 1601u);
  EXPECT_EQ(g.find({400, -700})->height, 3.0f);
}

}  // namespace
TEST(MapGeometry, CellsForSaturatesInsteadOfOverflowing) {
  // Found by map_file_fuzz: a file's resolution of 1e-62 m made a window of 12 m 1.2e63 cells,
  // converted to int32 (undefined behaviour). The count saturates at the index range instead.
  const MapGeometry fine(1e-62);
  EXPECT_EQ(fine.cells_for(12.0), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(fine.cells_for(-12.0), std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(fine.cells_for(std::numeric_limits<double>::quiet_NaN()), 0);
  const MapGeometry normal(0.1);
  EXPECT_EQ(normal.cells_for(1.0), 10);
  EXPECT_EQ(normal.cells_for(1.05), 11);
  EXPECT_EQ(normal.cells_for(0.0), 0);
}

}  // namespace burrow::map
