// Google Benchmark micro-benchmarks of the per-scan terrain processes on every storage: each
// process alone over the robot's default window (24 m: the D435's 10 m plus a 2 m margin each
// side) at a tunnel position of the 300 m scene, reading the map through the storage's view.
// Compare the storages within one run: build/release/bin/burrow_microbench
// --benchmark_filter='BM_(Traversability|GapBridging|Growing|CostMap|Frontiers)'
// --benchmark_repetitions=10
// --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include "burrow/map/cached_quadtree.h"
#include "burrow/map/dense_grid.h"
#include "burrow/map/quadtree.h"
#include "burrow/map/tiled_tree.h"
#include "burrow/sim/tunnel_scene.h"
#include "burrow/terrain/distance_transform.h"
#include "burrow/terrain/frontiers.h"
#include "burrow/terrain/obstacles.h"
#include "burrow/terrain/traversability.h"

namespace {

using namespace burrow;

const sim::TunnelScene& terrain_scene() {
  static const sim::TunnelScene s =
      sim::make_tunnel_scene({.size_m = 300.0, .tunnel_length_m = 1500.0, .seed = 7});
  return s;
}

// The storage filled with the scene, its window on a tunnel, and the layers of every process
// up to (not including) the one measured.
template <class S>
struct TerrainFixture {
  S storage;
  terrain::TerrainConfig config;
  terrain::TerrainLayers layers;
  terrain::DistanceTransform edt;

  TerrainFixture() : storage(terrain_scene().geometry, map::WindowConfig{12.0}) {
    const auto& s = terrain_scene();
    std::vector<map::CellMeasurement> m;
    for (std::size_t k = 0; k < s.cells.size(); ++k) {
      m.push_back({s.cells[k], {s.values[k].height, s.values[k].variance}});
    }
    storage.fuse_all(m);
    storage.update_window(s.geometry.index_of(s.tunnels.front()[s.tunnels.front().size() / 2]));
    const auto view = storage.view(storage.window());
    terrain::assess_traversability(view, config, layers);
    terrain::grow_obstacles(view, config, layers, edt);
    terrain::build_cost_map(view, config, layers);
    terrain::detect_frontiers(view, layers);
  }
  std::int64_t cells() const { return storage.window().cells(); }
};

template <class S>
void BM_Traversability(benchmark::State& state) {
  TerrainFixture<S> f;
  const auto view = f.storage.view(f.storage.window());
  for (auto _ : state) {
    terrain::assess_traversability(view, f.config, f.layers);
    benchmark::DoNotOptimize(f.layers.traversable.data());
  }
  state.SetItemsProcessed(state.iterations() * f.cells());
}

// Beyond the paper: traversability with gap bridging as missions set it for this g_max (0.45 m
// at 7.5 cm, 2.5 g_max); against BM_Traversability, what bridging adds.
template <class S>
void BM_GapBridging(benchmark::State& state) {
  TerrainFixture<S> f;
  f.config.bridge_max_gap_cells = 6;
  f.config.bridge_max_rise = 0.25;
  const auto view = f.storage.view(f.storage.window());
  for (auto _ : state) {
    terrain::assess_traversability(view, f.config, f.layers);
    benchmark::DoNotOptimize(f.layers.traversable.data());
  }
  state.SetItemsProcessed(state.iterations() * f.cells());
}

template <class S>
void BM_Growing(benchmark::State& state) {
  TerrainFixture<S> f;
  const auto view = f.storage.view(f.storage.window());
  for (auto _ : state) {
    terrain::grow_obstacles(view, f.config, f.layers, f.edt);
    benchmark::DoNotOptimize(f.layers.grown.data());
  }
  state.SetItemsProcessed(state.iterations() * f.cells());
}

template <class S>
void BM_CostMap(benchmark::State& state) {
  TerrainFixture<S> f;
  const auto view = f.storage.view(f.storage.window());
  for (auto _ : state) {
    terrain::build_cost_map(view, f.config, f.layers);
    benchmark::DoNotOptimize(f.layers.cost.data());
  }
  state.SetItemsProcessed(state.iterations() * f.cells());
}

template <class S>
void BM_Frontiers(benchmark::State& state) {
  TerrainFixture<S> f;
  const auto view = f.storage.view(f.storage.window());
  for (auto _ : state) {
    terrain::detect_frontiers(view, f.layers);
    benchmark::DoNotOptimize(f.layers.frontier.data());
  }
  state.SetItemsProcessed(state.iterations() * f.cells());
}

#define BURROW_TERRAIN_BENCH(fn)                                                               \
  BENCHMARK_TEMPLATE(fn, map::DenseGrid)->Name(#fn "/grid")->Unit(benchmark::kMicrosecond);    \
  BENCHMARK_TEMPLATE(fn, map::Quadtree)->Name(#fn "/quadtree")->Unit(benchmark::kMicrosecond); \
  BENCHMARK_TEMPLATE(fn, map::CachedQuadtree)                                                  \
      ->Name(#fn "/cached_quadtree")                                                           \
      ->Unit(benchmark::kMicrosecond);                                                         \
  BENCHMARK_TEMPLATE(fn, map::TiledTree)->Name(#fn "/tiled")->Unit(benchmark::kMicrosecond)

BURROW_TERRAIN_BENCH(BM_Traversability);
BURROW_TERRAIN_BENCH(BM_GapBridging);
BURROW_TERRAIN_BENCH(BM_Growing);
BURROW_TERRAIN_BENCH(BM_CostMap);
BURROW_TERRAIN_BENCH(BM_Frontiers);

}  // namespace
