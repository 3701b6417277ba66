#include "burrow/io/map_render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <tuple>

#include "burrow/map/dense_grid.h"

namespace burrow::io {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

MapLayers layers_of(std::size_t rows, std::size_t cols, double resolution = 0.1) {
  return make_unknown_layers(
      map::CellBox{{-3, -7}, {static_cast<int>(rows) - 3, static_cast<int>(cols) - 7}}, resolution);
}

double d(std::size_t v) {
  return static_cast<double>(v);
}

void set(MapLayers& m, std::size_t r, std::size_t c, float h) {
  m.height[m.offset(r, c)] = h;
  m.variance[m.offset(r, c)] = 0.01f;
}

// The colour the renderer's documented model gives a cell: ramp colour of t, times
// ambient + (1 - ambient) * max(0, n . sun), for surface normal n of slopes (dzdx, dzdy).
Rgb expected_colour(double t, double dzdx, double dzdy, double ambient = 0.35) {
  const double az = 315.0 * std::numbers::pi / 180.0, alt = 45.0 * std::numbers::pi / 180.0;
  const double sun[3] = {std::cos(alt) * std::sin(az), std::cos(alt) * std::cos(az), std::sin(alt)};
  const double n = std::sqrt(dzdx * dzdx + dzdy * dzdy + 1.0);
  const double lit = std::max(0.0, (-dzdx * sun[0] - dzdy * sun[1] + sun[2]) / n);
  const double s = ambient + (1.0 - ambient) * lit;
  const Rgb c = height_colour(t);
  return {static_cast<std::uint8_t>(std::lround(c.r * s)),
          static_cast<std::uint8_t>(std::lround(c.g * s)),
          static_cast<std::uint8_t>(std::lround(c.b * s))};
}

TEST(MapRender, SizeFollowsTheBoxAndTheScaleFactors) {
  MapLayers m = layers_of(10, 7);
  RgbImage img = render_hillshade(m);
  EXPECT_EQ(img.width(), 10);  // i runs right
  EXPECT_EQ(img.height(), 7);  // j runs up
  RenderOptions o;
  o.pixels_per_cell = 3;
  img = render_hillshade(m, o);
  EXPECT_EQ(img.width(), 30);
  EXPECT_EQ(img.height(), 21);
  o.pixels_per_cell = 1;
  o.cells_per_pixel = 4;
  img = render_hillshade(m, o);
  EXPECT_EQ(img.width(), 3);
  EXPECT_EQ(img.height(), 2);
  EXPECT_TRUE(render_hillshade(layers_of(0, 0)).empty());
  o.cells_per_pixel = 0;
  EXPECT_THROW(render_hillshade(m, o), std::invalid_argument);
  EXPECT_EQ(cells_per_pixel_to_fit(13334, 200, 4096), 4);
  EXPECT_EQ(cells_per_pixel_to_fit(4096, 4096, 4096), 1);
  EXPECT_EQ(cells_per_pixel_to_fit(4097, 1, 4096), 2);
}

TEST(MapRender, UnknownCellsAreGreyAndOrientationPutsLargeJAtTheTop) {
  MapLayers m = layers_of(6, 4);
  const RgbImage blank = render_hillshade(m);
  for (int y = 0; y < blank.height(); ++y) {
    for (int x = 0; x < blank.width(); ++x) EXPECT_EQ(blank.at(x, y), (Rgb{128, 128, 128}));
  }
  // Two isolated known cells: (r 0, c 0) is the bottom-left pixel, (r 5, c 3) the top-right.
  set(m, 0, 0, 1.0f);
  set(m, 5, 3, 2.0f);
  const RgbImage img = render_hillshade(m);
  const Rgb grey{128, 128, 128};
  int known_pixels = 0;
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) known_pixels += img.at(x, y) != grey;
  }
  EXPECT_EQ(known_pixels, 2);
  // Isolated cells are flat; heights 1 and 2 are the ends of the auto range.
  EXPECT_EQ(img.at(0, 3), expected_colour(0.0, 0, 0));
  EXPECT_EQ(img.at(5, 0), expected_colour(1.0, 0, 0));
}

TEST(MapRender, DifferentHeightsGetDifferentColours) {
  // Three flat terraces; their interiors are flat, so only the height sets the colour.
  MapLayers m = layers_of(30, 5);
  for (std::size_t r = 0; r < 30; ++r) {
    for (std::size_t c = 0; c < 5; ++c) set(m, r, c, r < 10 ? 0.0f : r < 20 ? 1.0f : 4.0f);
  }
  const RgbImage img = render_hillshade(m);
  const Rgb low = img.at(5, 2), mid = img.at(15, 2), high = img.at(25, 2);
  EXPECT_EQ(low, expected_colour(0.0, 0, 0));
  EXPECT_EQ(mid, expected_colour(0.25, 0, 0));
  EXPECT_EQ(high, expected_colour(1.0, 0, 0));
  EXPECT_NE(low, mid);
  EXPECT_NE(mid, high);
  EXPECT_NE(low, high);
}

TEST(MapRender, HillshadeOfPlanesMatchesTheClosedForm) {
  // Planes h = a x + b y: every interior cell sees the same slopes (a, b).
  const double res = 0.2;
  for (auto [a, b] : {std::pair{0.5, 0.0}, std::pair{-0.5, 0.0}, std::pair{0.0, 1.0},
                      std::pair{0.7, -0.7}, std::pair{-2.0, 3.0}}) {
    MapLayers m = layers_of(9, 9, res);
    for (std::size_t r = 0; r < 9; ++r) {
      for (std::size_t c = 0; c < 9; ++c) {
        set(m, r, c, static_cast<float>(a * d(r) * res + b * d(c) * res));
      }
    }
    RenderOptions o;
    o.min_height = -100.0;
    o.max_height = 100.0;
    const RgbImage img = render_hillshade(m, o);
    for (std::size_t r = 0; r < 9; ++r) {
      for (std::size_t c = 0; c < 9; ++c) {
        const double t = (m.height[m.offset(r, c)] + 100.0) / 200.0;
        // Single precision heights: allow the slope's rounding to move a channel by one.
        const Rgb want = expected_colour(t, a, b);
        const Rgb got = img.at(static_cast<int>(r), static_cast<int>(8 - c));
        EXPECT_NEAR(got.r, want.r, 1) << a << "," << b << " at " << r << "," << c;
        EXPECT_NEAR(got.g, want.g, 1) << a << "," << b << " at " << r << "," << c;
        EXPECT_NEAR(got.b, want.b, 1) << a << "," << b << " at " << r << "," << c;
      }
    }
  }
  // A slope facing the north-west sun is brighter than one facing away.
  MapLayers toward = layers_of(5, 5), away = layers_of(5, 5);
  for (std::size_t r = 0; r < 5; ++r) {
    for (std::size_t c = 0; c < 5; ++c) {
      set(toward, r, c, static_cast<float>(0.1 * d(r) - 0.1 * d(c)));  // normal points to -x, +y
      set(away, r, c, static_cast<float>(-0.1 * d(r) + 0.1 * d(c)));
    }
  }
  RenderOptions o;
  o.min_height = 0.0;
  o.max_height = 0.0;  // zero span: every known cell gets the middle colour
  const Rgb lit = render_hillshade(toward, o).at(2, 2);
  const Rgb dark = render_hillshade(away, o).at(2, 2);
  EXPECT_GT(lit.r + lit.g + lit.b, dark.r + dark.g + dark.b + 100);
}

TEST(MapRender, DownSamplingAveragesKnownCellsOfEachBlock) {
  MapLayers fine = layers_of(4, 4, 0.1);
  MapLayers coarse = layers_of(2, 2, 0.2);
  // Block (0, 0): all four known; block (1, 0): two known; block (0, 1): none; (1, 1): one.
  const float v[4][4] = {
      {1, 2, kNaN, kNaN}, {3, 4, kNaN, kNaN}, {5, kNaN, kNaN, kNaN}, {kNaN, 7, kNaN, 9}};
  for (std::size_t r = 0; r < 4; ++r) {
    for (std::size_t c = 0; c < 4; ++c) {
      if (!std::isnan(v[r][c])) set(fine, r, c, v[r][c]);
    }
  }
  set(coarse, 0, 0, 2.5f);
  set(coarse, 1, 0, 6.0f);
  set(coarse, 1, 1, 9.0f);
  RenderOptions o;
  o.cells_per_pixel = 2;
  EXPECT_EQ(render_hillshade(fine, o), render_hillshade(coarse));
}

TEST(MapRender, ColourRampEndsAndBrightensMonotonically) {
  EXPECT_EQ(height_colour(-1.0), height_colour(0.0));
  EXPECT_EQ(height_colour(2.0), height_colour(1.0));
  double last = -1.0;
  std::set<std::tuple<int, int, int>> distinct;
  for (int k = 0; k <= 100; ++k) {
    const Rgb c = height_colour(k / 100.0);
    const double luma = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    EXPECT_GT(luma, last) << k;
    last = luma;
    distinct.insert({c.r, c.g, c.b});
  }
  EXPECT_EQ(distinct.size(), 101u);
}

TEST(MapRender, RendersAnExportedDenseGrid) {
  map::DenseGrid g(map::MapGeometry(0.075));
  for (int i = -20; i < -5; ++i) {
    for (int j = 3; j < 9; ++j) g.set({i, j}, map::Cell{0.01f * static_cast<float>(i * j), 0.1f});
  }
  const MapLayers m = extract_layers(g);
  const RgbImage img = render_hillshade(m);
  EXPECT_EQ(img.width(), 15);
  EXPECT_EQ(img.height(), 6);
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 15; ++x) EXPECT_NE(img.at(x, y), (Rgb{128, 128, 128}));
  }
}

}  // namespace
}  // namespace burrow::io
