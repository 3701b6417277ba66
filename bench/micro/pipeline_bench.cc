// Google Benchmark micro-benchmarks of the per-cloud mapping steps that every storage shares,
// on the workload of `burrow bench paper`'s Table 1: the hexapod on the `outdoor` world with the
// D435's 424 x 240 depth mode (about 90 000 points a cloud), after a short walk from the start
// (kWalkClouds clouds mapped), so the map and the frontier layer look as they do mid-mission.
//   BM_BuildMeasurements  cloud -> one height measurement per cell (the surface filter), the
//                         part of `insert` before the storage's fuse_all
//   BM_BuildMeasurementsLidar/0-3  the same for the wheeled robot's 16 x 1024 lidar at the
//                         start of `network` (0, 1) and a 64 x 2048 one (2, 3), without and
//                         with test (d), free space below a point, which the wheeled robot runs
//   BM_InsertCloud/0-6    measurement building and fusion into a TiledTree: the RGB-D cloud,
//                         then both lidar scans without and with test (d), and with it but
//                         without their layout (scripts/insert_bench)
//   BM_ClusterFrontiers   frontier clustering over the window's frontier layer
//   BM_Integrate<S>       the explorer's whole integrate (window, insert, terrain processes,
//                         frontiers, clusters, memory) per storage: Table 1's total
// build/release/bin/burrow_microbench
// --benchmark_filter='BM_(BuildMeasurements|BuildMeasurementsLidar|ClusterFrontiers|Integrate)'

#include <benchmark/benchmark.h>

#include <cmath>
#include <variant>
#include <vector>

#include "burrow/explore/explorer.h"
#include "burrow/map/cached_quadtree.h"
#include "burrow/map/dense_grid.h"
#include "burrow/map/fusion.h"
#include "burrow/map/quadtree.h"
#include "burrow/map/tiled_tree.h"
#include "burrow/mission/mission.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/sim/builtin_worlds.h"
#include "burrow/sim/robot_motion.h"
#include "burrow/sim/sim_sensors.h"
#include "burrow/terrain/frontiers.h"

namespace {

using namespace burrow;

constexpr int kWalkClouds = 40;

// The floor under (x, y): the first surface below a point 2 m above the world's start height
// (the start height when there is none within 10 m).
double floor_height(const sim::World& world, double x, double y) {
  const double z0 = world.start().z.value_or(0.0);
  const Eigen::Vector3d above(x, y, z0 + 2.0);
  const auto hit = world.raycast(above, Eigen::Vector3d(0, 0, -1), 10.0);
  return hit ? above.z() - hit->distance : z0;
}

struct Scan {
  sensor::PointCloud cloud;
  sensor::Pose sensor_pose;
  control::Pose2 robot;
};

// The walk: kWalkClouds clouds 0.1 m apart, turning slowly, from the world's start.
struct Workload {
  explore::ExplorerConfig config;
  std::vector<Scan> scans;

  Workload() {
    mission::MissionConfig mc;
    mc.world = "outdoor";
    mc.robot = "hexapod";
    robot::RobotProfile profile = robot::robot_profile(mc.robot);
    auto& camera = std::get<robot::RgbdCameraSpec>(profile.sensor);
    camera.columns = 424;
    camera.rows = 240;
    mc.sensor = profile.sensor;
    config = mission::explorer_config(mc);
    const sim::World world = sim::make_builtin_world(mc.world, mc.seed);
    const sim::Scanner scanner(profile.sensor);
    const sim::StartPose& start = world.start();
    sim::RobotState s;
    s.x = start.x;
    s.y = start.y;
    s.yaw = start.yaw;
    for (int k = 0; k < kWalkClouds; ++k) {
      s.z = floor_height(world, s.x, s.y);
      const sensor::Pose pose = sim::sensor_pose(s, profile);
      scans.push_back({scanner.scan(world, pose, 1000 + static_cast<std::uint64_t>(k)), pose,
                       control::Pose2{s.x, s.y, s.yaw}});
      s.x += 0.1 * std::cos(s.yaw);
      s.y += 0.1 * std::sin(s.yaw);
      s.yaw += 0.02;
    }
  }
};

const Workload& workload() {
  static const Workload w;
  return w;
}

// An explorer that has mapped every cloud of the walk but the last.
explore::Explorer walked_explorer(map::StorageKind kind = map::StorageKind::kTiled) {
  const Workload& w = workload();
  explore::Explorer e(w.config, kind);
  for (std::size_t k = 0; k + 1 < w.scans.size(); ++k) {
    e.integrate(w.scans[k].cloud, w.scans[k].sensor_pose, w.scans[k].robot,
                0.2 * static_cast<double>(k));
  }
  return e;
}

void BM_BuildMeasurements(benchmark::State& state) {
  const Workload& w = workload();
  const auto e = walked_explorer();
  const auto& tiled = e.map().as<map::TiledTree>();
  sensor::HeightMeasurementBuilder builder(e.map().geometry(), w.config.noise,
                                           w.config.surface_filter);
  const Scan& last = w.scans.back();
  for (auto _ : state) {
    const auto& batch = builder.build(last.cloud, last.sensor_pose, tiled);
    benchmark::DoNotOptimize(batch.measurements.data());
  }
  const sensor::MeasurementStats& st = builder.build(last.cloud, last.sensor_pose, tiled).stats;
  state.counters["points"] = static_cast<double>(last.cloud.size());
  state.counters["cells"] = static_cast<double>(st.cells_measured);
  // Where the points go, for reading the profile: each test is a branch in the binning loop.
  state.counters["out_of_range"] = static_cast<double>(st.out_of_range + st.non_finite);
  state.counters["above_clearance"] = static_cast<double>(st.above_clearance);
  state.counters["above_floor"] = static_cast<double>(st.above_cell_floor);
  state.counters["above_map"] = static_cast<double>(st.above_map_surface);
}
BENCHMARK(BM_BuildMeasurements)->Unit(benchmark::kMicrosecond);

// One scan of the wheeled robot's lidar at the start of `network`: its 16 x 1024 beams, or a
// 64 x 2048 one (an Ouster OS1-64's finest mode); with or without test (d); organised (as the
// simulated lidar delivers it: test (d) takes its firings for columns) or without its layout
// (as a recorded scan can come: test (d) takes azimuth columns).
struct LidarScan {
  explore::ExplorerConfig config;
  sensor::PointCloud cloud;
  sensor::Pose pose;
  control::Pose2 robot;
};

LidarScan lidar_scan(bool dense, bool free_space_test, bool organised = true) {
  mission::MissionConfig mc;
  mc.world = "network";
  mc.robot = "wheeled";
  robot::RobotProfile profile = robot::robot_profile(mc.robot);
  if (dense) {
    auto& lidar = std::get<robot::LidarSpec>(profile.sensor);
    lidar.beams = 64;
    lidar.vertical_fov_deg = 45.0;
    lidar.azimuth_steps = 2048;
    mc.sensor = profile.sensor;
  }
  LidarScan scan;
  scan.config = mission::explorer_config(mc);
  if (!free_space_test) scan.config.surface_filter.free_space_below.reset();
  const sim::World world = sim::make_builtin_world(mc.world, mc.seed);
  const sim::StartPose& start = world.start();
  sim::RobotState s;
  s.x = start.x;
  s.y = start.y;
  s.yaw = start.yaw;
  s.z = floor_height(world, s.x, s.y);
  scan.pose = sim::sensor_pose(s, profile);
  scan.robot = control::Pose2{s.x, s.y, s.yaw};
  scan.cloud = sim::Scanner(profile.sensor).scan(world, scan.pose, 1000);
  if (!organised) scan.cloud.layout = {};
  return scan;
}

// Arg 0/1: the 16-beam scan without / with test (d); 2/3: the 64-beam one.
void BM_BuildMeasurementsLidar(benchmark::State& state) {
  const LidarScan scan = lidar_scan(state.range(0) >= 2, state.range(0) % 2 == 1);
  sensor::HeightMeasurementBuilder builder(map::MapGeometry(scan.config.terrain.resolution),
                                           scan.config.noise, scan.config.surface_filter);
  for (auto _ : state) {
    const auto& batch = builder.build(scan.cloud, scan.pose);
    benchmark::DoNotOptimize(batch.measurements.data());
  }
  const sensor::MeasurementStats& st = builder.build(scan.cloud, scan.pose).stats;
  state.counters["points"] = static_cast<double>(scan.cloud.size());
  state.counters["cells"] = static_cast<double>(st.cells_measured);
  state.counters["over_free_space"] = static_cast<double>(st.over_free_space);
}
BENCHMARK(BM_BuildMeasurementsLidar)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

// The explorer's insert (Explorer::integrate's measurement building and fusion into the default
// TiledTree, window already in place): Arg 0 the RGB-D cloud of BM_BuildMeasurements into the
// walked map; 1/2 the 16-beam lidar scan without / with test (d); 3/4 the 64-beam one; 5/6 the
// 16-beam and the 64-beam scan with test (d), without their layout. The counter ns_per_point is
// the figure scripts/insert_bench compares.
void BM_InsertCloud(benchmark::State& state) {
  const int arg = static_cast<int>(state.range(0));
  explore::ExplorerConfig config;
  const sensor::PointCloud* cloud = nullptr;
  sensor::Pose pose;
  control::Pose2 robot;
  LidarScan scan;
  if (arg == 0) {
    const Workload& w = workload();
    config = w.config;
    cloud = &w.scans.back().cloud;
    pose = w.scans.back().sensor_pose;
    robot = w.scans.back().robot;
  } else {
    scan = arg <= 4 ? lidar_scan(arg >= 3, arg % 2 == 0) : lidar_scan(arg == 6, true, false);
    config = scan.config;
    cloud = &scan.cloud;
    pose = scan.pose;
    robot = scan.robot;
  }
  map::TiledTree storage =
      arg == 0 ? walked_explorer().map().as<map::TiledTree>()
               : map::TiledTree(map::MapGeometry(config.terrain.resolution), config.window);
  storage.update_window(storage.geometry().index_of(robot.x, robot.y));
  sensor::HeightMeasurementBuilder builder(storage.geometry(), config.noise, config.surface_filter);
  for (auto _ : state) {
    const auto& batch = builder.build(*cloud, pose, storage);
    benchmark::DoNotOptimize(map::fuse_cloud(storage, batch.measurements, config.fusion));
  }
  const auto points = static_cast<double>(cloud->size());
  state.counters["points"] = points;
  state.counters["ns_per_point"] = benchmark::Counter(
      points * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_InsertCloud)->DenseRange(0, 6)->Unit(benchmark::kMicrosecond);

void BM_ClusterFrontiers(benchmark::State& state) {
  const Workload& w = workload();
  auto e = walked_explorer();
  const Scan& last = w.scans.back();
  e.integrate(last.cloud, last.sensor_pose, last.robot, 0.2 * kWalkClouds);
  const terrain::TerrainLayers& layers = e.core().layers();
  std::size_t frontier_cells = 0;
  for (const auto f : layers.frontier) frontier_cells += f != 0;
  for (auto _ : state) {
    auto clusters = terrain::cluster_frontiers(layers, w.config.terrain);
    benchmark::DoNotOptimize(clusters.data());
  }
  state.counters["frontier_cells"] = static_cast<double>(frontier_cells);
  state.counters["clusters"] =
      static_cast<double>(terrain::cluster_frontiers(layers, w.config.terrain).size());
}
BENCHMARK(BM_ClusterFrontiers)->Unit(benchmark::kMicrosecond);

template <class S>
void BM_Integrate(benchmark::State& state) {
  const Workload& w = workload();
  auto e = walked_explorer(map::ElevationMap(S{}).kind());
  const Scan& last = w.scans.back();
  double t = 0.2 * kWalkClouds;
  for (auto _ : state) {
    t += 0.2;
    benchmark::DoNotOptimize(e.integrate(last.cloud, last.sensor_pose, last.robot, t));
  }
}
BENCHMARK(BM_Integrate<map::TiledTree>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Integrate<map::DenseGrid>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Integrate<map::CachedQuadtree>)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Integrate<map::Quadtree>)->Unit(benchmark::kMicrosecond);

}  // namespace
