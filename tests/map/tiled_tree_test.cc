// TiledTree against independent references: DenseGrid (the paper's uniform grid) where its
// bounding box is affordable, a std::map of cells elsewhere (extreme and far-apart indices), and
// closed-form bounds for the quantised mode.

#include "burrow/map/tiled_tree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "burrow/map/checksum.h"
#include "burrow/map/dense_grid.h"

namespace burrow::map {
namespace {

// The simplest possible storage: an ordered map of known cells (fusion as DenseGrid does it).
struct ReferenceMap {
  std::map<CellIndex, Cell> cells;

  void set(CellIndex c, const Cell& v) { cells[c] = v; }
  void fuse(CellIndex c, const HeightMeasurement& z) {
    auto it = cells.find(c);
    if (it == cells.end()) {
      cells.emplace(c, first_measurement(z));
    } else {
      it->second = map::fuse(it->second, z);
    }
  }
  std::optional<Cell> find(CellIndex c) const {
    auto it = cells.find(c);
    if (it == cells.end()) return std::nullopt;
    return it->second;
  }
  template <class F>
  void for_each_known(F&& f) const {
    for (const auto& [c, v] : cells) f(c, v);
  }
  // Brute-force bounds, saturated at INT32_MAX like the storages'.
  std::optional<CellBox> bounds() const {
    if (cells.empty()) return std::nullopt;
    std::int64_t a = INT64_MAX, b = INT64_MAX, x = INT64_MIN, y = INT64_MIN;
    for (const auto& [c, v] : cells) {
      a = std::min<std::int64_t>(a, c.i);
      b = std::min<std::int64_t>(b, c.j);
      x = std::max<std::int64_t>(x, std::int64_t{c.i} + 1);
      y = std::max<std::int64_t>(y, std::int64_t{c.j} + 1);
    }
    auto sat = [](std::int64_t v) {
      return static_cast<std::int32_t>(std::min<std::int64_t>(v, INT32_MAX));
    };
    return CellBox{{sat(a), sat(b)}, {sat(x), sat(y)}};
  }
};

std::vector<CellMeasurement> random_cloud(std::mt19937_64& rng, CellIndex centre, int radius,
                                          int max_n) {
  std::uniform_int_distribution<int> off(-radius, radius);
  std::uniform_real_distribution<float> h(-3.0f, 3.0f);
  std::uniform_real_distribution<float> lv(-5.0f, -1.0f);
  std::vector<CellMeasurement> cloud;
  const int n = std::uniform_int_distribution<int>(1, max_n)(rng);
  for (int k = 0; k < n; ++k) {
    cloud.push_back(
        {{centre.i + off(rng), centre.j + off(rng)}, {h(rng), std::pow(10.0f, lv(rng))}});
  }
  return cloud;
}

// Every cell of `box` through sample(), every row through read_row() (whole, and a random
// sub-run so runs starting and ending inside a tile are covered).
template <class A, class B>
void expect_same_view(const A& want_storage, const B& got_storage, const CellBox& box,
                      std::mt19937_64& rng) {
  const auto want = want_storage.view(box);
  const auto got = got_storage.view(box);
  ASSERT_EQ(got.box(), box);
  const auto n = static_cast<std::int32_t>(box.cols());
  std::vector<float> hw(n), hg(n);
  std::vector<std::uint8_t> kw(n), kg(n);
  for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
    std::fill(hg.begin(), hg.end(), -7.0f);
    std::fill(kg.begin(), kg.end(), std::uint8_t{7});
    want.read_row(i, box.min.j, n, hw.data(), kw.data());
    got.read_row(i, box.min.j, n, hg.data(), kg.data());
    for (std::int32_t c = 0; c < n; ++c) {
      ASSERT_EQ(kg[c], kw[c]) << "row " << i << " col " << box.min.j + c;
      ASSERT_EQ(hg[c], hw[c]) << "row " << i << " col " << box.min.j + c;
      const CellIndex cell{i, box.min.j + c};
      const CellSample sw = want.sample(cell);
      const CellSample sg = got.sample(cell);
      ASSERT_EQ(sg.known, sw.known);
      ASSERT_EQ(sg.height, sw.height);
      ASSERT_EQ(sg.variance, sw.variance);
    }
    const std::int32_t a = std::uniform_int_distribution<std::int32_t>(0, n - 1)(rng);
    const std::int32_t len = std::uniform_int_distribution<std::int32_t>(1, n - a)(rng);
    want.read_row(i, box.min.j + a, len, hw.data(), kw.data());
    got.read_row(i, box.min.j + a, len, hg.data(), kg.data());
    for (std::int32_t c = 0; c < len; ++c) {
      ASSERT_EQ(kg[c], kw[c]);
      ASSERT_EQ(hg[c], hw[c]);
    }
  }
}

void expect_same_map(const DenseGrid& grid, const TiledTree& tiled) {
  EXPECT_EQ(tiled.known_cells(), grid.known_cells());
  EXPECT_EQ(tiled.known_bounds(), grid.known_bounds());
  EXPECT_EQ(content_checksum(tiled), content_checksum(grid));
  std::size_t visited = 0;
  tiled.for_each_known([&](CellIndex c, const Cell& v) {
    ++visited;
    ASSERT_EQ(grid.find(c), std::optional<Cell>(v)) << c.i << "," << c.j;
  });
  EXPECT_EQ(visited, grid.known_cells());
}

// ---- Building blocks -------------------------------------------------------------------------

TEST(ChunkedPool, IndicesAreDenseAndAddressesStable) {
  struct Item {
    std::uint32_t value;
    std::uint32_t pad[3];
  };
  ChunkedPool<Item, 2, 5> pool;  // chunks of 4, 4, 8, 16, then 32
  std::vector<const Item*> where;
  for (std::uint32_t k = 0; k < 1000; ++k) {
    ASSERT_EQ(pool.allocate(), k);
    EXPECT_EQ(pool.get(k)->value, 0u);  // value-initialised
    pool.get(k)->value = k * 3 + 1;
    where.push_back(pool.get(k));
  }
  ASSERT_EQ(pool.size(), 1000u);
  std::size_t expected_capacity = 0;
  for (std::size_t c = 0; expected_capacity < 1000; ++c)
    expected_capacity += pool.chunk_capacity(c);
  EXPECT_EQ(expected_capacity, 1024u);  // 4 + 4 + 8 + 16 + 31 * 32
  for (std::uint32_t k = 0; k < 1000; ++k) {
    ASSERT_EQ(pool.get(k), where[k]);  // never moved by later allocations
    ASSERT_EQ(pool.get(k)->value, k * 3 + 1);
    if (k > 0 && pool.get(k) != where[k - 1] + 1) {
      // A new chunk starts exactly where the sizes say.
      std::size_t first = 0, c = 0;
      while (first < k) first += pool.chunk_capacity(c++);
      ASSERT_EQ(first, k);
    }
  }
  const ChunkedPool<Item, 2, 5> copy(pool);
  for (std::uint32_t k = 0; k < 1000; ++k) ASSERT_EQ(copy.get(k)->value, k * 3 + 1);
  EXPECT_GE(pool.heap_bytes(), 1024 * sizeof(Item));
  pool.clear();
  EXPECT_EQ(pool.size(), 0u);
  EXPECT_EQ(pool.heap_bytes(), 0u);
}

TEST(IndexTable, AgreesWithStdMap) {
  std::mt19937_64 rng(29);
  IndexTable table;
  std::map<std::uint64_t, std::uint32_t> want;
  std::uniform_int_distribution<std::uint64_t> key(0, 5000);
  for (std::uint32_t k = 0; k < 3000; ++k) {
    const std::uint64_t a = key(rng) * 0x100000001ULL;  // keys like packed coordinates
    if (want.count(a) == 0) {
      ASSERT_EQ(table.find(a), IndexTable::kAbsent);
      table.insert(a, k);
      want[a] = k;
    }
    ASSERT_EQ(table.find(a), want[a]);
  }
  EXPECT_EQ(table.size(), want.size());
  std::size_t seen = 0;
  table.for_each([&](std::uint64_t k, std::uint32_t v) {
    ++seen;
    EXPECT_EQ(want.at(k), v);
  });
  EXPECT_EQ(seen, want.size());
}

TEST(TiledTree, EmptyMap) {
  TiledTree t;
  EXPECT_FALSE(t.find({0, 0}).has_value());
  EXPECT_FALSE(t.is_known({-1, 5}));
  EXPECT_EQ(t.known_cells(), 0u);
  EXPECT_FALSE(t.known_bounds().has_value());
  EXPECT_TRUE(t.window().empty());
  EXPECT_EQ(t.memory().bytes, sizeof(TiledTree));
  float h[5];
  std::uint8_t k[5];
  t.view(CellBox::around({0, 0}, 3)).read_row(0, -2, 5, h, k);
  for (int c = 0; c < 5; ++c) EXPECT_EQ(k[c], 0);
  int calls = 0;
  t.for_each_known([&](CellIndex, const Cell&) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(TiledTree, RandomSequencesMatchDenseGridExactly) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    const WindowConfig window{4.0};
    DenseGrid grid(MapGeometry{}, window);
    TiledTree tiled(MapGeometry{}, window);
    TiledTree::Accessor acc(tiled);
    CellIndex centre{-37, 21};
    std::uniform_int_distribution<int> step(-9, 9), coin(0, 99), near(-40, 40);
    std::uniform_real_distribution<float> hv(-5.0f, 5.0f), lv(-6.0f, 0.0f);
    for (int op = 0; op < 6000; ++op) {
      centre = {std::clamp(centre.i + step(rng), -700, 700),
                std::clamp(centre.j + step(rng), -700, 700)};
      const CellIndex c{centre.i + near(rng), centre.j + near(rng)};
      const int what = coin(rng);
      if (what < 25) {
        const Cell v{hv(rng), std::pow(10.0f, lv(rng))};
        grid.set(c, v);
        tiled.set(c, v);
      } else if (what < 50) {
        const HeightMeasurement z{hv(rng), std::pow(10.0f, lv(rng))};
        grid.fuse(c, z);
        tiled.fuse(c, z);
      } else if (what < 60) {
        const auto cloud = random_cloud(rng, centre, 30, 200);
        grid.fuse_all(cloud);
        tiled.fuse_all(cloud);
      } else if (what < 70) {  // through the accessor
        const HeightMeasurement z{hv(rng), std::pow(10.0f, lv(rng))};
        grid.fuse(c, z);
        acc.fuse(c, z);
        const Cell v{hv(rng), 0.5f};
        const CellIndex d{c.i + 1, c.j - 1};
        grid.set(d, v);
        acc.set(d, v);
      } else if (what < 75) {
        grid.update_window(centre);
        tiled.update_window(centre);
        ASSERT_EQ(tiled.window(), grid.window());
      }
      for (int r = 0; r < 4; ++r) {
        const CellIndex q{centre.i + near(rng), centre.j + near(rng)};
        ASSERT_EQ(tiled.find(q), grid.find(q));
        ASSERT_EQ(tiled.is_known(q), grid.is_known(q));
        ASSERT_EQ(acc.find(q), grid.find(q));
      }
      if (op % 1000 == 0) {
        ASSERT_EQ(tiled.known_cells(), grid.known_cells());
        ASSERT_EQ(tiled.known_bounds(), grid.known_bounds());
      }
    }
    expect_same_map(grid, tiled);
  }
}

TEST(TiledTree, FuseAllWithRepeatedCellsMatchesSequentialFusion) {
  std::mt19937_64 rng(7);
  DenseGrid grid;
  TiledTree tiled;
  std::vector<CellMeasurement> batch;
  std::uniform_real_distribution<float> h(-1.0f, 1.0f);
  for (int k = 0; k < 3000; ++k) {
    // Few distinct cells, so most measurements fuse into a known cell within the same batch.
    batch.push_back(
        {{k % 13 - 6, (k * 7) % 11 - 5}, {h(rng), 0.001f * static_cast<float>(1 + k % 5)}});
  }
  grid.fuse_all(batch);
  tiled.fuse_all(batch);
  expect_same_map(grid, tiled);
}

TEST(TiledTree, ExtremeIndicesAgreeWithReference) {
  TiledTree tiled;
  ReferenceMap ref;
  const std::int32_t lo = INT32_MIN, hi = INT32_MAX;
  std::vector<CellIndex> cells;
  for (std::int32_t a : {lo, lo + 1, lo + 7, lo + 8, lo + 9, -9, -8, -1, 0, 7, 8, hi - 9, hi - 8,
                         hi - 7, hi - 1, hi}) {
    for (std::int32_t b : {lo, lo + 8, -1, 0, hi - 8, hi}) cells.push_back({a, b});
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> h(-2.0f, 2.0f);
  for (int round = 0; round < 3; ++round) {
    for (const CellIndex c : cells) {
      if (round == 1) {
        const Cell v{h(rng), 0.25f};
        tiled.set(c, v);
        ref.set(c, v);
      } else {
        const HeightMeasurement z{h(rng), 0.01f};
        tiled.fuse(c, z);
        ref.fuse(c, z);
      }
    }
  }
  EXPECT_EQ(tiled.known_cells(), ref.cells.size());
  for (const CellIndex c : cells) {
    ASSERT_EQ(tiled.find(c), ref.find(c));
    for (const CellIndex d : {CellIndex{c.i, c.j ^ 1}, CellIndex{c.i ^ 2, c.j}}) {
      ASSERT_EQ(tiled.find(d), ref.find(d)) << d.i << "," << d.j;
    }
  }
  EXPECT_EQ(content_checksum(tiled), content_checksum(ref));
  // INT32_MAX cannot be the exclusive end of a box: the bounds saturate there.
  EXPECT_EQ(tiled.known_bounds(), ref.bounds());
  EXPECT_EQ(tiled.known_bounds(), (CellBox{{lo, lo}, {hi, hi}}));

  // A window at each corner of the index range stays inside it, and views there are exact.
  for (const CellIndex robot :
       {CellIndex{hi, hi}, CellIndex{lo, lo}, CellIndex{hi, lo}, CellIndex{lo, hi}}) {
    tiled.update_window(robot);
    const CellBox w = tiled.window();
    ASSERT_FALSE(w.empty());
    EXPECT_EQ(w.rows(), 2 * 160 + 1);
    EXPECT_TRUE(w.min.i == lo || w.max.i == hi);
    const CellBox box{{w.min.i, w.min.j}, {w.max.i, w.max.j}};
    const auto v = tiled.view(box);
    std::vector<float> row(box.cols());
    std::vector<std::uint8_t> kn(box.cols());
    for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
      v.read_row(i, box.min.j, static_cast<std::int32_t>(box.cols()), row.data(), kn.data());
      for (std::int64_t c = 0; c < box.cols(); ++c) {
        const CellIndex q{i, static_cast<std::int32_t>(box.min.j + c)};
        const auto want = ref.find(q);
        ASSERT_EQ(kn[c] != 0, want.has_value());
        ASSERT_EQ(row[c], want ? want->height : 0.0f);
        ASSERT_EQ(tiled.find(q), want);
      }
    }
    EXPECT_EQ(v.stats().descents, 0u);  // all through the window list
  }
}

TEST(TiledTree, GrowsInEveryDirection) {
  TiledTree tiled;
  ReferenceMap ref;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> h(-1.0f, 1.0f);
  for (int e = 0; e <= 30; ++e) {
    const std::int64_t d = std::int64_t{1} << e;
    for (int di = -1; di <= 1; ++di) {
      for (int dj = -1; dj <= 1; ++dj) {
        const CellIndex c{static_cast<std::int32_t>(di * d - (di > 0)),
                          static_cast<std::int32_t>(dj * d - (dj > 0))};
        const HeightMeasurement z{h(rng), 0.02f};
        tiled.fuse(c, z);
        ref.fuse(c, z);
        ASSERT_EQ(tiled.known_bounds(), ref.bounds());
      }
    }
  }
  EXPECT_EQ(tiled.known_cells(), ref.cells.size());
  EXPECT_EQ(content_checksum(tiled), content_checksum(ref));
  for (const auto& [c, v] : ref.cells) ASSERT_EQ(tiled.find(c), std::optional<Cell>(v));
}

TEST(TiledTree, KnownBoundsAreTight) {
  std::mt19937_64 rng(9);
  TiledTree tiled;
  ReferenceMap ref;
  std::normal_distribution<double> g(0.0, 300.0);
  for (int k = 0; k < 3000; ++k) {
    const CellIndex c{static_cast<std::int32_t>(g(rng)), static_cast<std::int32_t>(g(rng))};
    tiled.set(c, Cell{1.0f, 1.0f});
    ref.set(c, Cell{1.0f, 1.0f});
    if (k % 97 == 0) {
      ASSERT_EQ(tiled.known_bounds(), ref.bounds());
    }
  }
  EXPECT_EQ(tiled.known_bounds(), ref.bounds());
}

// The robot creeps and jumps; clouds land inside, across and outside the window; views over boxes
// inside, overlapping and outside the window must read exactly what DenseGrid reads, and those
// inside must come from the tile list alone.
TEST(TiledTree, WindowMovesKeepViewsExact) {
  for (const double half_m : {3.0, 12.0}) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(half_m * 10));
    const WindowConfig window{half_m};
    DenseGrid grid(MapGeometry{}, window);
    TiledTree tiled(MapGeometry{}, window);
    CellIndex robot{3, -4};
    std::uniform_int_distribution<int> creep(-3, 3), stride(-30, 30), jump(-1500, 1500), coin(0, 9);
    const int scans = half_m < 5 ? 300 : 60;
    for (int scan = 0; scan < scans; ++scan) {
      const int kind = coin(rng);
      if (kind == 0) {
        robot = {robot.i + jump(rng), robot.j + jump(rng)};
      } else if (kind < 4) {
        robot = {robot.i + stride(rng), robot.j + stride(rng)};
      } else {
        robot = {robot.i + creep(rng), robot.j + creep(rng)};
      }
      // Stay within a region DenseGrid can afford (its box covers everything ever touched).
      robot = {std::clamp(robot.i, -900, 900), std::clamp(robot.j, -900, 900)};
      grid.update_window(robot);
      tiled.update_window(robot);
      ASSERT_EQ(tiled.window(), grid.window());
      const CellBox w = tiled.window();
      const auto half = static_cast<int>(w.rows() / 2);
      // Inserts inside the window, straddling its border and well outside it.
      const auto inside = random_cloud(rng, robot, half, 300);
      const auto border = random_cloud(rng, {w.max.i, w.min.j}, 12, 100);
      const auto outside = random_cloud(rng, {robot.i + 3 * half, robot.j - 2 * half}, 10, 50);
      for (const auto* cloud : {&inside, &border, &outside}) {
        grid.fuse_all(*cloud);
        tiled.fuse_all(*cloud);
      }
      if (scan % 5 == 0) {
        const Cell v{0.5f, 0.125f};
        const CellIndex c{w.min.i - 1, w.max.j};  // just outside the window's corner
        grid.set(c, v);
        tiled.set(c, v);
      }
      // find() in the window reads the list: it must never be stale.
      std::uniform_int_distribution<int> wi(w.min.i, w.max.i - 1), wj(w.min.j, w.max.j - 1);
      for (int k = 0; k < 200; ++k) {
        const CellIndex q{wi(rng), wj(rng)};
        ASSERT_EQ(tiled.find(q), grid.find(q));
      }
      if (scan % (half_m < 5 ? 10 : 6) == 0) {
        std::uniform_int_distribution<int> size(1, 2 * half);
        const int a = size(rng) / 2, b = size(rng) / 2;
        const CellIndex ci{wi(rng), wj(rng)};
        const CellBox in_box =
            CellBox{{std::max(ci.i - a, w.min.i), std::max(ci.j - b, w.min.j)},
                    {std::min(ci.i + a + 1, w.max.i), std::min(ci.j + b + 1, w.max.j)}};
        ASSERT_TRUE(w.contains(in_box));
        expect_same_view(grid, tiled, in_box, rng);
        const auto v = tiled.view(in_box);
        float h[9];
        std::uint8_t k[9];
        v.read_row(in_box.min.i, in_box.min.j, 1, h, k);
        (void)v.sample(in_box.min);
        EXPECT_EQ(v.stats().descents, 0u);
        EXPECT_EQ(v.stats().slot_hits, 0u);

        const CellBox across = CellBox::around({w.max.i, w.min.j}, 20);
        expect_same_view(grid, tiled, across, rng);
        const CellBox away = CellBox::around({robot.i + 3 * half, robot.j - 2 * half}, 15);
        expect_same_view(grid, tiled, away, rng);
        expect_same_view(grid, tiled, w, rng);
      }
    }
    expect_same_map(grid, tiled);
  }
}

TEST(TiledTree, UpdateWindowIsANoOpForTheSameCell) {
  TiledTree tiled(MapGeometry{}, WindowConfig{3.0});
  tiled.update_window({100, 100});
  const CellBox w = tiled.window();
  tiled.set({100, 100}, Cell{1.0f, 1.0f});
  tiled.update_window({100, 100});
  EXPECT_EQ(tiled.window(), w);
  EXPECT_EQ(tiled.window(), CellBox::around({100, 100}, 40));
  EXPECT_EQ(tiled.find({100, 100}), (Cell{1.0f, 1.0f}));
}

// The accessor keeps the 8 most recently used tiles; a 3 x 3 stencil swept over a tile corner
// touches 4 tiles and must walk the tree only once per tile.
TEST(TiledTree, AccessorSlotsAtTileBorders) {
  TiledTree tiled;  // no window: every lookup goes through the accessor's slots
  DenseGrid grid;
  for (std::int32_t i = -16; i < 16; ++i) {
    for (std::int32_t j = -16; j < 16; ++j) {
      const Cell v{static_cast<float>(i * 100 + j), 0.5f};
      tiled.set({i, j}, v);
      grid.set({i, j}, v);
    }
  }
  {
    TiledTree::Accessor acc(tiled);
    // Stencil centres around the tile corner at (0, 0): all 3 x 3 neighbourhoods lie in the four
    // tiles (-1..0) x (-1..0).
    for (int sweep = 0; sweep < 3; ++sweep) {
      for (std::int32_t ci = -6; ci <= 5; ++ci) {
        for (std::int32_t cj = -6; cj <= 5; ++cj) {
          for (int di = -1; di <= 1; ++di) {
            for (int dj = -1; dj <= 1; ++dj) {
              const CellIndex q{ci + di, cj + dj};
              ASSERT_EQ(acc.find(q), grid.find(q));
            }
          }
        }
      }
    }
    EXPECT_EQ(acc.stats().descents, 4u);
    EXPECT_EQ(acc.stats().window_hits, 0u);
    EXPECT_GT(acc.stats().slot_hits, 3000u);
  }
  // Exactly 8 tiles in turn: all stay cached.
  std::vector<CellIndex> tiles;
  for (std::int32_t ti = -2; ti < 2; ++ti) {
    for (std::int32_t tj = -1; tj < 1; ++tj) tiles.push_back({ti * 8 + 3, tj * 8 + 4});
  }
  ASSERT_EQ(tiles.size(), 8u);
  ASSERT_EQ(TiledTree::Accessor::kSlots, 8);
  {
    TiledTree::Accessor acc(tiled);
    for (int round = 0; round < 10; ++round) {
      for (const CellIndex c : tiles) ASSERT_EQ(acc.find(c), grid.find(c));
    }
    EXPECT_EQ(acc.stats().descents, 8u);
  }
  // LRU: after A and 7 others A is still cached; after A and 8 others it has been evicted.
  {
    TiledTree::Accessor acc(tiled);
    const CellIndex ninth{-12, 12};  // tile (-2, 1)
    for (const CellIndex c : tiles) (void)acc.find(c);
    (void)acc.find(tiles[0]);  // most recent again
    EXPECT_EQ(acc.stats().descents, 8u);
    (void)acc.find(ninth);  // evicts the least recent: tiles[1]
    EXPECT_EQ(acc.stats().descents, 9u);
    (void)acc.find(tiles[0]);
    EXPECT_EQ(acc.stats().descents, 9u);
    (void)acc.find(tiles[1]);
    EXPECT_EQ(acc.stats().descents, 10u);
  }
  // Missing tiles are not cached but answered without harm, and a write creates them.
  {
    TiledTree::Accessor acc(tiled);
    EXPECT_FALSE(acc.find({1000, 1000}).has_value());
    EXPECT_FALSE(acc.is_known({1000, 1000}));
    acc.set({1000, 1000}, Cell{2.0f, 3.0f});
    EXPECT_EQ(acc.find({1000, 1000}), (Cell{2.0f, 3.0f}));
    EXPECT_EQ(tiled.find({1000, 1000}), (Cell{2.0f, 3.0f}));
    acc.fuse({1000, 1001}, HeightMeasurement{1.0f, 1.0f});
    EXPECT_EQ(tiled.find({1000, 1001}), (Cell{1.0f, 1.0f}));
    // The accessor survives clear() of its tree.
    tiled.clear();
    EXPECT_FALSE(acc.find({1000, 1000}).has_value());
    acc.set({1000, 1000}, Cell{4.0f, 1.0f});
    EXPECT_EQ(tiled.find({1000, 1000}), (Cell{4.0f, 1.0f}));
    EXPECT_EQ(tiled.known_cells(), 1u);
  }
}

TEST(TiledTree, AccessorUsesTheWindowList) {
  TiledTree tiled(MapGeometry{}, WindowConfig{3.0});
  tiled.update_window({0, 0});
  tiled.set({5, 5}, Cell{1.0f, 1.0f});
  TiledTree::Accessor acc(tiled);
  EXPECT_TRUE(acc.is_known({5, 5}));
  EXPECT_FALSE(acc.is_known({-20, 30}));
  EXPECT_EQ(acc.stats().window_hits, 2u);
  EXPECT_EQ(acc.stats().descents, 0u);
  acc.set({-20, 30}, Cell{2.0f, 1.0f});  // creates a tile in the window: listed at once
  EXPECT_EQ(tiled.find({-20, 30}), (Cell{2.0f, 1.0f}));
  EXPECT_EQ(acc.stats().descents, 0u);
}

TEST(TiledTree, CopyAndMove) {
  std::mt19937_64 rng(3);
  TiledTree a(MapGeometry{}, WindowConfig{3.0});
  DenseGrid grid(MapGeometry{}, WindowConfig{3.0});
  a.update_window({10, 10});
  grid.update_window({10, 10});
  for (int k = 0; k < 20; ++k) {
    const auto cloud = random_cloud(rng, {10 + 5 * k, 10}, 50, 300);
    a.fuse_all(cloud);
    grid.fuse_all(cloud);
  }
  auto b = std::make_unique<TiledTree>(a);
  expect_same_map(grid, *b);
  b->set({11, 11}, Cell{9.0f, 9.0f});  // the copy is independent
  EXPECT_NE(a.find({11, 11}), b->find({11, 11}));
  b->set({11, 11}, *grid.find({11, 11}));
  TiledTree c(std::move(*b));
  b.reset();  // the moved-to tree must not point into the destroyed one
  expect_same_map(grid, c);
  expect_same_view(grid, c, c.window(), rng);
  TiledTree d;
  d = c;
  c.clear();
  expect_same_map(grid, d);
  expect_same_view(grid, d, d.window(), rng);
  EXPECT_EQ(d.window(), grid.window());
  TiledTree e;
  e = std::move(d);
  expect_same_map(grid, e);
  EXPECT_EQ(d.known_cells(), 0u);  // NOLINT(bugprone-use-after-move): moved-from is empty
  d.set({1, 1}, Cell{1.0f, 1.0f});
  EXPECT_EQ(d.known_cells(), 1u);
}

TEST(TiledTree, ClearDropsEverythingButTheWindow) {
  TiledTree t(MapGeometry{}, WindowConfig{3.0});
  t.update_window({0, 0});
  for (int i = -50; i < 50; ++i) t.set({i, i}, Cell{1.0f, 1.0f});
  const CellBox w = t.window();
  t.clear();
  EXPECT_EQ(t.known_cells(), 0u);
  EXPECT_FALSE(t.known_bounds().has_value());
  EXPECT_FALSE(t.find({0, 0}).has_value());
  EXPECT_EQ(t.window(), w);
  EXPECT_EQ(t.tile_count(), 0u);
  t.set({1, 2}, Cell{3.0f, 4.0f});
  EXPECT_EQ(t.find({1, 2}), (Cell{3.0f, 4.0f}));
  EXPECT_EQ(t.known_bounds(), CellBox::single({1, 2}));
}

// ---- Quantised mode -------------------------------------------------------------------------

double ulp(float x) {
  return std::nextafter(std::fabs(x), std::numeric_limits<float>::infinity()) - std::fabs(x);
}

TEST(TiledTreeQuantised, SetReadsBackWithinHalfAStep) {
  TiledTree t(MapGeometry{}, WindowConfig{}, TiledTree::Options{.quantised = true});
  const double r = TiledTree::variance_step_ratio();
  EXPECT_NEAR(r, std::pow(1e10, 1.0 / 255.0), 1e-12);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> lv(-8.0, 2.0), off(-30.0, 30.0);
  ReferenceMap want;
  for (int k = 0; k < 20000; ++k) {
    // Within a tile heights lie within 60 m of each other, so nothing needs clamping.
    const CellIndex c{k % 200, (k / 200) % 100};
    const double tile_centre = std::floor(c.i / 8) * 37.0 - std::floor(c.j / 8) * 11.0;
    const auto h = static_cast<float>(tile_centre + off(rng));
    const auto v = static_cast<float>(std::pow(10.0, lv(rng)));
    t.set(c, Cell{h, v});
    want.set(c, Cell{h, v});
  }
  for (const auto& [c, v] : want.cells) {
    const auto got = t.find(c);
    ASSERT_TRUE(got.has_value());
    ASSERT_LE(std::fabs(static_cast<double>(got->height) - v.height), 0.5e-3 + ulp(v.height))
        << v.height << " -> " << got->height;
    const double ratio = static_cast<double>(got->variance) / v.variance;
    ASSERT_LE(ratio, std::sqrt(r) * (1 + 1e-6));
    ASSERT_GE(ratio, 1.0 / std::sqrt(r) * (1 - 1e-6));
  }
  EXPECT_EQ(t.quantisation_stats().height_clamps, 0u);
  EXPECT_EQ(t.quantisation_stats().variance_clamps, 0u);
}

TEST(TiledTreeQuantised, RebasingIsLosslessAndClampsAreCounted) {
  TiledTree t(MapGeometry{}, WindowConfig{}, TiledTree::Options{.quantised = true});
  const CellIndex a{0, 0}, b{0, 1}, c{0, 2}, d{0, 3}, e{7, 7};
  t.set(a, Cell{0.0f, 1e-3f});
  t.set(b, Cell{30.0004f, 1e-3f});  // within reach of the base (a's height)
  EXPECT_EQ(t.quantisation_stats().rebases, 0u);
  t.set(c, Cell{40.0f, 1e-3f});  // 40 m above the base: rebased, the span is 40 m
  EXPECT_EQ(t.quantisation_stats().rebases, 1u);
  t.set(d, Cell{-20.0f, 1e-3f});  // span 60 m: rebased again
  EXPECT_EQ(t.quantisation_stats().rebases, 2u);
  EXPECT_EQ(t.quantisation_stats().height_clamps, 0u);
  EXPECT_NEAR(t.find(a)->height, 0.0, 1e-9);
  EXPECT_NEAR(t.find(b)->height, 30.0, 1e-5);  // 30.0004 rounds to 30.000 m
  EXPECT_NEAR(t.find(c)->height, 40.0, 1e-5);
  EXPECT_NEAR(t.find(d)->height, -20.0, 1e-5);
  // 100 m in a tile spanning -20 .. 40 m cannot be held: clamped to the top of the range
  // (-20 + 65.534 m), the others untouched.
  t.set(e, Cell{100.0f, 1e-3f});
  EXPECT_EQ(t.quantisation_stats().height_clamps, 1u);
  EXPECT_NEAR(t.find(e)->height, -20.0 + 65.534, 1e-5);
  EXPECT_NEAR(t.find(a)->height, 0.0, 1e-9);
  EXPECT_NEAR(t.find(b)->height, 30.0, 1e-5);
  EXPECT_NEAR(t.find(c)->height, 40.0, 1e-5);
  EXPECT_NEAR(t.find(d)->height, -20.0, 1e-5);
  // Below the range likewise (40 - 65.534 m).
  t.set(e, Cell{-100.0f, 1e-3f});
  EXPECT_EQ(t.quantisation_stats().height_clamps, 2u);
  EXPECT_NEAR(t.find(e)->height, 40.0 - 65.534, 1e-5);
  EXPECT_NEAR(t.find(c)->height, 40.0, 1e-5);
  EXPECT_NEAR(t.find(d)->height, -20.0, 1e-5);
  // The cell being overwritten does not count against the span: c moves from 40 m to -35 m,
  // within 65.534 m of the others (-25.534 .. 30 m).
  t.set(c, Cell{-35.0f, 1e-3f});
  EXPECT_EQ(t.quantisation_stats().height_clamps, 2u);
  EXPECT_NEAR(t.find(c)->height, -35.0, 1e-5);
  EXPECT_NEAR(t.find(b)->height, 30.0, 1e-5);
  // A lone cell can be anywhere; non-finite values and out-of-range variances are clamped.
  t.set({800, 800}, Cell{1.0e6f, 1e-3f});
  EXPECT_NEAR(t.find({800, 800})->height, 1.0e6, 0.07);  // float ulp at 1e6 m is 0.06 m
  t.set({900, 900}, Cell{std::numeric_limits<float>::quiet_NaN(), 1e-12f});
  EXPECT_EQ(t.quantisation_stats().height_clamps, 3u);
  EXPECT_EQ(t.quantisation_stats().variance_clamps, 1u);
  EXPECT_EQ(t.find({900, 900})->variance, static_cast<float>(TiledTree::kVarianceMin));
  t.set({900, 901}, Cell{1.0f, 1e9f});
  EXPECT_EQ(t.quantisation_stats().variance_clamps, 2u);
  EXPECT_NEAR(t.find({900, 901})->variance, TiledTree::kVarianceMax, 1e-3);
}

// Each fusion is map::fuse() of the dequantised prior, requantised: within 0.5 mm in height and
// one variance step.
TEST(TiledTreeQuantised, EachFusionIsTheExactUpdateOfTheStoredPrior) {
  TiledTree t(MapGeometry{}, WindowConfig{}, TiledTree::Options{.quantised = true});
  const double r = TiledTree::variance_step_ratio();
  std::mt19937_64 rng(17);
  std::uniform_int_distribution<int> cell(-20, 20);
  std::uniform_real_distribution<float> h(-2.0f, 2.0f), lv(-6.0f, -1.0f);
  for (int k = 0; k < 20000; ++k) {
    const CellIndex c{cell(rng), cell(rng)};
    const HeightMeasurement z{h(rng), std::pow(10.0f, lv(rng))};
    const auto prior = t.find(c);
    const Cell want = prior ? map::fuse(*prior, z) : first_measurement(z);
    if (k % 2 == 0) {
      t.fuse(c, z);
    } else {
      const CellMeasurement m{c, z};
      t.fuse_all(std::span<const CellMeasurement>(&m, 1));
    }
    const auto got = t.find(c);
    ASSERT_TRUE(got.has_value());
    ASSERT_LE(std::fabs(static_cast<double>(got->height) - want.height), 0.5e-3 + ulp(want.height));
    const double ratio = static_cast<double>(got->variance) / want.variance;
    ASSERT_LT(ratio, r * (1 + 1e-6));
    ASSERT_GT(ratio, 1.0 / r * (1 - 1e-6));
  }
  EXPECT_EQ(t.quantisation_stats().height_clamps, 0u);
  EXPECT_EQ(t.quantisation_stats().variance_clamps, 0u);
}

// Long fusion sequences: heights stay in the millimetre hull of the measurements and the
// variance follows the exact 1 / sum(1 / v) without sticking (unbiased in log scale, spread as
// documented: about 0.045 sqrt(k / 3) in natural log units after k fusions).
TEST(TiledTreeQuantised, FusedSequencesStayWithinTheDocumentedBounds) {
  TiledTree t(MapGeometry{}, WindowConfig{}, TiledTree::Options{.quantised = true});
  TiledTree exact;
  std::mt19937_64 rng(19);
  std::normal_distribution<float> noise(0.0f, 0.02f);
  constexpr int kCells = 400, kFusions = 100;
  std::vector<float> zmin(kCells, 1e9f), zmax(kCells, -1e9f);
  for (int k = 0; k < kFusions; ++k) {
    for (int c = 0; c < kCells; ++c) {
      const HeightMeasurement z{1.5f + noise(rng), 4e-4f};
      zmin[c] = std::min(zmin[c], z.height);
      zmax[c] = std::max(zmax[c], z.height);
      t.fuse({c / 20, c % 20}, z);
      exact.fuse({c / 20, c % 20}, z);
    }
  }
  double sum_log = 0.0, sum_log2 = 0.0, se_quantised = 0.0, se_exact = 0.0;
  for (int c = 0; c < kCells; ++c) {
    const Cell q = *t.find({c / 20, c % 20});
    const Cell e = *exact.find({c / 20, c % 20});
    ASSERT_GE(q.height, std::floor(zmin[c] * 1000.0) / 1000.0 - 1e-6);
    ASSERT_LE(q.height, std::ceil(zmax[c] * 1000.0) / 1000.0 + 1e-6);
    const double l = std::log(static_cast<double>(q.variance) / e.variance);
    sum_log += l;
    sum_log2 += l * l;
    se_quantised += std::pow(q.height - 1.5, 2);
    se_exact += std::pow(e.height - 1.5, 2);
  }
  const double mean = sum_log / kCells;
  const double rms = std::sqrt(sum_log2 / kCells);
  const double predicted = 0.045 * std::sqrt(kFusions / 3.0);  // ~0.26
  const double rms_quantised = std::sqrt(se_quantised / kCells);
  const double rms_exact = std::sqrt(se_exact / kCells);
  std::printf(
      "quantised, %d fusions: log variance error mean %.3f rms %.3f (predicted <= %.3f); "
      "height error to the truth: rms %.2f mm (unquantised %.2f mm)\n",
      kFusions, mean, rms, predicted, rms_quantised * 1e3, rms_exact * 1e3);
  EXPECT_LT(std::fabs(mean),
            0.1);  // no drift: rounding to nearest would stick, ~4.5x too large here
  EXPECT_LT(rms, 1.5 * predicted);
  // The quantised estimate is nearly as good as the unquantised one.
  EXPECT_LT(rms_quantised, 1.5 * rms_exact + 0.5e-3);
}

TEST(TiledTreeQuantised, ViewsAndIterationAgreeWithFind) {
  TiledTree t(MapGeometry{}, WindowConfig{3.0}, TiledTree::Options{.quantised = true});
  std::mt19937_64 rng(23);
  t.update_window({0, 0});
  for (int k = 0; k < 30; ++k) {
    const auto cloud = random_cloud(rng, {k * 3, -k}, 45, 300);
    t.fuse_all(cloud);
    if (k % 7 == 0) t.update_window({k * 3, -k});
  }
  ReferenceMap copy;
  t.for_each_known([&](CellIndex c, const Cell& v) { copy.set(c, v); });
  EXPECT_EQ(copy.cells.size(), t.known_cells());
  const CellBox box = CellBox::around({40, -15}, 90);
  const auto v = t.view(box);
  std::vector<float> h(box.cols());
  std::vector<std::uint8_t> k(box.cols());
  for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
    v.read_row(i, box.min.j, static_cast<std::int32_t>(box.cols()), h.data(), k.data());
    for (std::int64_t c = 0; c < box.cols(); ++c) {
      const CellIndex q{i, static_cast<std::int32_t>(box.min.j + c)};
      const auto want = copy.find(q);
      ASSERT_EQ(k[c] != 0, want.has_value());
      ASSERT_EQ(h[c], want ? want->height : 0.0f);
      ASSERT_EQ(t.find(q), want);
    }
  }
}

// ---- Memory ----------------------------------------------------------------------------------

// A few hundred metres of winding tunnel 4-6 m wide at the paper's 7.5 cm, explored with the
// robot's window following the centre line.
template <class Storage>
void build_tunnel(Storage& s, double length_m) {
  const MapGeometry& g = s.geometry();
  double x = 0.0, y = 0.0;
  const double ds = 0.25;
  for (double t = 0.0; t < length_m; t += ds) {
    const double heading = 1.1 * std::sin(t / 37.0) + 0.5 * std::sin(t / 11.0 + 1.0);
    x += ds * std::cos(heading);
    y += ds * std::sin(heading);
    const double radius = 0.5 * (5.0 + std::sin(t / 23.0));
    const CellIndex centre = g.index_of(x, y);
    s.update_window(centre);
    const std::int32_t rc = g.cells_for(radius) + 1;
    for (std::int32_t i = centre.i - rc; i <= centre.i + rc; ++i) {
      for (std::int32_t j = centre.j - rc; j <= centre.j + rc; ++j) {
        const Point2 p = g.centre_of({i, j});
        if (std::hypot(p.x - x, p.y - y) > radius || s.is_known({i, j})) continue;
        s.set({i, j}, Cell{static_cast<float>(0.01 * std::sin(p.x) + 0.002 * p.y), 1e-4f});
      }
    }
  }
}

TEST(TiledTree, TunnelMapCostsAtMostTenBytesPerKnownCell) {
  TiledTree plain;
  TiledTree quantised(MapGeometry{}, WindowConfig{}, TiledTree::Options{.quantised = true});
  build_tunnel(plain, 400.0);
  build_tunnel(quantised, 400.0);
  ASSERT_EQ(plain.known_cells(), quantised.known_cells());
  const double fill = static_cast<double>(plain.known_cells()) /
                      (static_cast<double>(plain.tile_count()) * TiledTree::kTileCells);
  const MemoryUsage m = plain.memory();
  const MemoryUsage q = quantised.memory();
  std::printf("tunnel: %zu known cells, %zu tiles, %.1f %% of their cells known\n", m.known_cells,
              plain.tile_count(), 100.0 * fill);
  std::printf("plain: %zu B, %.3f B/cell; quantised: %zu B, %.3f B/cell\n", m.bytes,
              m.bytes_per_known_cell(), q.bytes, q.bytes_per_known_cell());
  // The scenario the target is stated for: 85-90 % of the touched tiles' cells known.
  EXPECT_GT(fill, 0.84);
  EXPECT_LT(fill, 0.91);
  EXPECT_GT(m.known_cells, 250000u);
  EXPECT_LE(m.bytes_per_known_cell(), 10.0);
  EXPECT_LE(q.bytes_per_known_cell(), 4.5);
  // Compare with what the tiles alone must cost.
  EXPECT_GE(m.bytes_per_known_cell(), 520.0 / 64 / fill);
}

}  // namespace
}  // namespace burrow::map
