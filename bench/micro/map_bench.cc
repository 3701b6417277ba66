// Google Benchmark micro-benchmarks of the map's hot paths on every storage, over a smaller
// tunnel scene than `burrow bench access` (300 m square, 1.5 km of tunnels) so a run is short.
// Run: build/release/bin/burrow_microbench [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <random>

#include "burrow/map/cached_quadtree.h"
#include "burrow/map/dense_grid.h"
#include "burrow/map/fusion.h"
#include "burrow/map/quadtree.h"
#include "burrow/map/tiled_tree.h"
#include "burrow/sim/tunnel_scene.h"
#include "stencil.h"

namespace {

using namespace burrow;

const sim::TunnelScene& scene() {
  static const sim::TunnelScene s =
      sim::make_tunnel_scene({.size_m = 300.0, .tunnel_length_m = 1500.0, .seed = 7});
  return s;
}

std::vector<map::CellMeasurement> measurements() {
  std::vector<map::CellMeasurement> m;
  const auto& s = scene();
  for (std::size_t k = 0; k < s.cells.size(); ++k) {
    m.push_back({s.cells[k], {s.values[k].height, s.values[k].variance}});
  }
  return m;
}

template <class S>
S filled() {
  S s(scene().geometry, map::WindowConfig{10.0});
  s.fuse_all(measurements());
  return s;
}

template <class S>
void BM_Insert(benchmark::State& state) {
  const auto m = measurements();
  for (auto _ : state) {
    S s(scene().geometry, map::WindowConfig{10.0});
    s.fuse_all(m);
    benchmark::DoNotOptimize(s.known_cells());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(m.size()));
}

template <class S>
void BM_RandomRead(benchmark::State& state) {
  const S s = filled<S>();
  std::mt19937_64 rng(3);
  std::vector<map::CellIndex> reads;
  std::uniform_int_distribution<std::size_t> pick(0, scene().cells.size() - 1);
  for (int k = 0; k < 4096; ++k) reads.push_back(scene().cells[pick(rng)]);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.find(reads[k++ & 4095]));
  }
  state.SetItemsProcessed(state.iterations());
}

template <class S>
void BM_WindowUpdate(benchmark::State& state) {
  S s = filled<S>();
  const auto& line = scene().tunnels.front();
  std::size_t k = 0;
  for (auto _ : state) {
    s.update_window(scene().geometry.index_of(line[k++ % line.size()]));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * s.window().cells());
}

template <class S>
void BM_WindowStencil(benchmark::State& state) {
  S s = filled<S>();
  s.update_window(scene().geometry.index_of(scene().tunnels.front()[50]));
  bench::StencilBuffers buf;
  std::int64_t cells = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bench::max_height_difference(s.view(s.window()), buf, cells));
  }
  state.SetItemsProcessed(state.iterations() * cells);
}

// One cloud's fusion (map::fuse_cloud) into the filled map, inside the window: the known cells
// of a 16 m square around a point on a tunnel. Arg 0: the paper's update alone; 1: with the
// conflict rule (3 sigmas) and measurements at the map's heights, so only the test is paid;
// 2: with the rule and every measurement 0.5 m above or below (alternately, so it stays a
// conflict), so each one also resets its cell.
template <class S>
void BM_FuseCloud(benchmark::State& state) {
  S s = filled<S>();
  const map::CellIndex centre = scene().geometry.index_of(scene().tunnels.front()[50]);
  s.update_window(centre);
  std::vector<map::CellMeasurement> cloud;
  const int half = static_cast<int>(8.0 / scene().geometry.resolution());
  for (int i = -half; i <= half; ++i) {
    for (int j = -half; j <= half; ++j) {
      const map::CellIndex c{centre.i + i, centre.j + j};
      if (const auto v = s.find(c)) cloud.push_back({c, {v->height, 4e-4f}});
    }
  }
  const map::FusionConfig rule{state.range(0) == 0 ? 0.0 : 3.0};
  std::size_t conflicts = 0;
  float offset = 0.5f;
  for (auto _ : state) {
    if (state.range(0) == 2) {
      state.PauseTiming();
      for (auto& m : cloud) m.measurement.height += offset;
      offset = offset > 0.0f ? -1.0f : 1.0f;  // +0.5, -0.5, +0.5, ... around the start
      state.ResumeTiming();
    }
    conflicts += map::fuse_cloud(s, cloud, rule);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cloud.size()));
  state.counters["conflicts_per_cloud"] =
      static_cast<double>(conflicts) / static_cast<double>(state.iterations());
}

// Registers fn for every storage; anything after the unit (e.g. ->DenseRange(0, 2)) is appended
// to each registration.
#define BURROW_STORAGE_BENCH(fn, unit, ...)                                             \
  BENCHMARK_TEMPLATE(fn, map::DenseGrid)->Name(#fn "/grid")->Unit(unit) __VA_ARGS__;    \
  BENCHMARK_TEMPLATE(fn, map::Quadtree)->Name(#fn "/quadtree")->Unit(unit) __VA_ARGS__; \
  BENCHMARK_TEMPLATE(fn, map::CachedQuadtree)                                           \
      ->Name(#fn "/cached_quadtree")                                                    \
      ->Unit(unit) __VA_ARGS__;                                                         \
  BENCHMARK_TEMPLATE(fn, map::TiledTree)->Name(#fn "/tiled")->Unit(unit) __VA_ARGS__

BURROW_STORAGE_BENCH(BM_Insert, benchmark::kMillisecond);
BURROW_STORAGE_BENCH(BM_RandomRead, benchmark::kNanosecond);
BURROW_STORAGE_BENCH(BM_WindowUpdate, benchmark::kMicrosecond);
BURROW_STORAGE_BENCH(BM_WindowStencil, benchmark::kMicrosecond);
BURROW_STORAGE_BENCH(BM_FuseCloud, benchmark::kMicrosecond, ->DenseRange(0, 2));

}  // namespace

BENCHMARK_MAIN();
