// Google Benchmark micro-benchmarks of the 3D occupancy map: one synthetic tunnel scan (87 040
// points on a 3 m radius, 20 m long cylinder, the sensor on its axis) inserted at 5, 7.5 and
// 10 cm into TiledOccupancyMap directly, through a BrickWindow, into DenseVoxelGrid and into
// octomap::OcTree (insertPointCloud, lazy_eval and discretize off), in one binary so that the
// ratios come from one run. Ours reuse one CloudUpdate (the cloud's voxel lists) across
// iterations, as a stream of scans would (insert_point_cloud's scratch). The second argument: 0
// inserts into a new map each iteration, 1 into a map that already holds the scan (the steady
// per-scan cost; the voxels touched are the same). Run: build/release/bin/burrow_microbench
// --benchmark_filter=Map3d. BM_Map3dSurfaces finds the standable surfaces of the scanned tunnel.

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <octomap/OcTree.h>

#include <memory>
#include <vector>

#include "burrow/map3d/brick_window.h"
#include "burrow/map3d/dense_voxel_grid.h"
#include "burrow/map3d/insert.h"
#include "burrow/map3d/surfaces.h"
#include "burrow/map3d/tiled_occupancy_map.h"
#include "map3d_test_util.h"
#include "octomap_util.h"

namespace {

using namespace burrow;

// The map3d tests' tunnel scan (tests/map3d/map3d_test_util.h), built once.
const std::vector<Eigen::Vector3f>& tunnel_scan() {
  static const std::vector<Eigen::Vector3f> cloud = map3d::test::tunnel_cloud();
  return cloud;
}
const Eigen::Vector3f kOrigin = map3d::test::tunnel_origin();

map3d::OccupancyParams params_for(const benchmark::State& state) {
  map3d::OccupancyParams p;
  p.resolution = static_cast<double>(state.range(0)) * 1e-3;
  return p;
}

// The tunnel's box of voxels with a margin, for the dense grid.
map3d::DenseVoxelGrid dense_grid(const map3d::OccupancyParams& p) {
  const double inv = 1.0 / p.resolution;
  const auto lo = *map3d::key_of(Eigen::Vector3f(-10.5f, -3.5f, -3.5f), inv);
  const auto hi = *map3d::key_of(Eigen::Vector3f(10.5f, 3.5f, 3.5f), inv);
  return map3d::DenseVoxelGrid(p, lo, {hi.x - lo.x + 1, hi.y - lo.y + 1, hi.z - lo.z + 1});
}

// Bytes the heap holds after build() minus before (glibc's count of the bytes in use, so the
// same measure for OctoMap's nodes as for our pools), divided by the voxels known: the counter
// heap_bytes_per_voxel, beside each map's own figure (bytes_per_voxel: memory_bytes() for ours,
// memoryUsage() for OctoMap's).
template <class Build>
double heap_bytes_per_voxel(Build&& build) {
  const std::size_t before = mallinfo2().uordblks;
  const auto [known, keep] = build();
  const std::size_t after = mallinfo2().uordblks;
  return static_cast<double>(after - before) / static_cast<double>(known);
}

void set_counters(benchmark::State& state, std::size_t known, std::size_t bytes) {
  state.counters["known_voxels"] = static_cast<double>(known);
  state.counters["bytes_per_voxel"] = static_cast<double>(bytes) / static_cast<double>(known);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(tunnel_scan().size()));
}

void BM_Map3dCloudUpdate(benchmark::State& state) {
  // The ray casting and the free/occupied sets alone (what every storage below shares).
  const auto p = params_for(state);
  map3d::CloudUpdate u;
  for (auto _ : state) {
    map3d::compute_cloud_update(kOrigin, tunnel_scan(), p, u);
    benchmark::DoNotOptimize(u.free.data());
  }
  state.counters["free"] = static_cast<double>(u.free.size());
  state.counters["occupied"] = static_cast<double>(u.occupied.size());
}

void BM_Map3dTree(benchmark::State& state) {
  const auto p = params_for(state);
  auto map = std::make_unique<map3d::TiledOccupancyMap>(p);
  if (state.range(1) == 1) map3d::insert_point_cloud(*map, kOrigin, tunnel_scan(), p);
  map3d::CloudUpdate scratch;
  for (auto _ : state) {
    if (state.range(1) == 0) {
      state.PauseTiming();
      map = std::make_unique<map3d::TiledOccupancyMap>(p);
      state.ResumeTiming();
    }
    map3d::insert_point_cloud(*map, kOrigin, tunnel_scan(), p, scratch);
  }
  set_counters(state, map->known_voxels(), map->memory_bytes());
  state.counters["heap_bytes_per_voxel"] = heap_bytes_per_voxel([&] {
    auto m = std::make_unique<map3d::TiledOccupancyMap>(p);
    map3d::insert_point_cloud(*m, kOrigin, tunnel_scan(), p);
    return std::pair{m->known_voxels(), std::move(m)};
  });
}

void BM_Map3dWindow(benchmark::State& state) {
  const auto p = params_for(state);
  auto map = std::make_unique<map3d::TiledOccupancyMap>(p);
  auto window = std::make_unique<map3d::BrickWindow>(*map, kOrigin.cast<double>());
  if (state.range(1) == 1) map3d::insert_point_cloud(*window, kOrigin, tunnel_scan(), p);
  map3d::CloudUpdate scratch;
  for (auto _ : state) {
    if (state.range(1) == 0) {
      state.PauseTiming();
      window.reset();
      map = std::make_unique<map3d::TiledOccupancyMap>(p);
      state.ResumeTiming();
      // Setting up the window (24 m x 24 m x 8 m of brick slots) is part of the cost.
      window = std::make_unique<map3d::BrickWindow>(*map, kOrigin.cast<double>());
    }
    map3d::insert_point_cloud(*window, kOrigin, tunnel_scan(), p, scratch);
  }
  set_counters(state, map->known_voxels(), map->memory_bytes());
  state.counters["window_bytes"] = static_cast<double>(window->memory_bytes());
}

void BM_Map3dDense(benchmark::State& state) {
  const auto p = params_for(state);
  auto grid = std::make_unique<map3d::DenseVoxelGrid>(dense_grid(p));
  if (state.range(1) == 1) map3d::insert_point_cloud(*grid, kOrigin, tunnel_scan(), p);
  map3d::CloudUpdate scratch;
  for (auto _ : state) {
    if (state.range(1) == 0) {
      state.PauseTiming();
      grid = std::make_unique<map3d::DenseVoxelGrid>(dense_grid(p));
      state.ResumeTiming();
    }
    map3d::insert_point_cloud(*grid, kOrigin, tunnel_scan(), p, scratch);
  }
  set_counters(state, grid->known_voxels(), grid->memory_bytes());
}

void BM_Map3dOctoMap(benchmark::State& state) {
  const double res = static_cast<double>(state.range(0)) * 1e-3;
  const octomap::Pointcloud cloud = map3d::test::octo_cloud(tunnel_scan());
  const octomap::point3d origin(kOrigin.x(), kOrigin.y(), kOrigin.z());
  auto tree = std::make_unique<octomap::OcTree>(res);
  if (state.range(1) == 1) tree->insertPointCloud(cloud, origin, -1.0, false, false);
  for (auto _ : state) {
    if (state.range(1) == 0) {
      state.PauseTiming();
      tree = std::make_unique<octomap::OcTree>(res);
      state.ResumeTiming();
    }
    tree->insertPointCloud(cloud, origin, -1.0, false, false);
  }
  set_counters(state, map3d::test::octo_known_voxels(*tree), tree->memoryUsage());
  state.counters["heap_bytes_per_voxel"] = heap_bytes_per_voxel([&] {
    auto t = std::make_unique<octomap::OcTree>(res);
    t->insertPointCloud(cloud, origin, -1.0, false, false);
    return std::pair{map3d::test::octo_known_voxels(*t), std::move(t)};
  });
}

// The storages' own part alone: one precomputed CloudUpdate (the scan's voxel lists) applied to
// a map that already holds the scan, so what is timed is the per-voxel lookup and update (the
// tree hashing its root for every voxel, the window indexing its array, the grid its box).
template <class Target>
void apply(Target& t, const map3d::CloudUpdate& u, const map3d::OccupancyParams& p) {
  for (const auto& k : u.free) t.update(k, p.miss);
  for (const auto& k : u.occupied) t.update(k, p.hit);
}

void BM_Map3dApply(benchmark::State& state) {
  const auto p = params_for(state);
  map3d::CloudUpdate u;
  map3d::compute_cloud_update(kOrigin, tunnel_scan(), p, u);
  map3d::TiledOccupancyMap map(p);
  map3d::BrickWindow window(map, kOrigin.cast<double>());
  auto grid = dense_grid(p);
  const int storage = static_cast<int>(state.range(1));
  const auto once = [&] {
    if (storage == 0) apply(map, u, p);
    if (storage == 1) apply(window, u, p);
    if (storage == 2) apply(grid, u, p);
  };
  once();
  for (auto _ : state) once();
  state.counters["voxels"] = static_cast<double>(u.free.size() + u.occupied.size());
  state.SetLabel(storage == 0 ? "tree" : storage == 1 ? "window" : "dense");
}

void resolutions(benchmark::internal::Benchmark* b) {
  for (const int mm : {50, 75, 100}) {
    for (const int steady : {0, 1}) b->Args({mm, steady});
  }
  b->ArgNames({"res_mm", "steady"})->Unit(benchmark::kMillisecond);
}

void BM_Map3dSurfaces(benchmark::State& state) {
  // The standable surfaces of the tunnel's columns (its floor, 1.5 m of room above): the box of
  // the dense grid, read brick by brick from the tree.
  const auto p = params_for(state);
  map3d::TiledOccupancyMap map(p);
  map3d::insert_point_cloud(map, kOrigin, tunnel_scan(), p);
  const double inv = 1.0 / p.resolution;
  const auto lo = *map3d::key_of(Eigen::Vector3f(-10.5f, -3.5f, -3.5f), inv);
  const auto hi = *map3d::key_of(Eigen::Vector3f(10.5f, 3.5f, 3.5f), inv);
  const int clearance = map3d::clearance_voxels(1.5, p.resolution);
  std::size_t surfaces = 0;
  for (auto _ : state) {
    const map3d::SurfaceColumns s = map3d::find_surfaces(map, lo, hi, clearance);
    surfaces = s.size();
    benchmark::DoNotOptimize(surfaces);
  }
  state.counters["surfaces"] = static_cast<double>(surfaces);
  state.counters["columns"] = static_cast<double>(hi.x - lo.x + 1) * (hi.y - lo.y + 1);
}

BENCHMARK(BM_Map3dCloudUpdate)
    ->Arg(50)
    ->Arg(75)
    ->Arg(100)
    ->ArgName("res_mm")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Map3dApply)
    ->ArgsProduct({{50, 75, 100}, {0, 1, 2}})
    ->ArgNames({"res_mm", "storage"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Map3dTree)->Apply(resolutions);
BENCHMARK(BM_Map3dWindow)->Apply(resolutions);
BENCHMARK(BM_Map3dDense)->Apply(resolutions);
BENCHMARK(BM_Map3dOctoMap)->Apply(resolutions);
BENCHMARK(BM_Map3dSurfaces)
    ->Arg(50)
    ->Arg(75)
    ->Arg(100)
    ->ArgName("res_mm")
    ->Unit(benchmark::kMillisecond);

}  // namespace
