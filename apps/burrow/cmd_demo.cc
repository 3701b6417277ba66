// `burrow demo`: maps a small built-in tunnel scene from simulated depth clouds and renders it.
// Needs no files; the same seed gives the same map (report.json's checksum).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>

#include "commands.h"
#include "io/map_export.h"
#include "io/map_render.h"
#include "map/checksum.h"
#include "map/storage_kind.h"
#include "sensor/cloud_to_measurements.h"
#include "sim/tunnel_world.h"

namespace burrow::cli {
namespace {

struct DemoOptions {
  std::string out = "out/demo";
  std::string storage = "tiled";
  std::uint64_t seed = 1;
  double distance_m = 120.0;
  double scan_spacing_m = 1.0;
};

// Sensor pose on the robot at arc length s of the polyline: 0.3 m above the floor, looking along
// the tunnel, pitched 20 degrees down.
sensor::Pose pose_along(const std::vector<map::Point2>& line, std::size_t k,
                        const sim::TunnelWorld& world) {
  const map::Point2 a = line[k];
  const map::Point2 b = line[std::min(k + 1, line.size() - 1)];
  const double yaw = std::atan2(b.y - a.y, b.x - a.x);
  const double floor = world.floor_height(a.x, a.y).value_or(0.0);
  sensor::Pose pose = sensor::Pose::Identity();
  pose.translate(Eigen::Vector3d(a.x, a.y, floor + 0.3));
  pose.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  pose.rotate(Eigen::AngleAxisd(20.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitY()));
  return pose;
}

void run_demo(const DemoOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  const map::StorageKind kind = map::parse_storage_kind(o.storage);
  std::filesystem::create_directories(o.out);
  const std::filesystem::path out(o.out);

  const sim::TunnelScene scene =
      sim::make_tunnel_scene({.size_m = 160.0, .tunnel_length_m = 400.0, .seed = o.seed});
  const sim::TunnelWorld world(scene);
  const sim::DepthCameraModel camera;
  const auto& line = scene.tunnels.front();

  map::with_storage(kind, scene.geometry, map::WindowConfig{}, [&](auto& storage) {
    sensor::SurfaceFilterConfig filter;
    filter.sensor_height_m = 0.3;
    sensor::HeightMeasurementBuilder builder(scene.geometry, sensor::RgbdNoiseModel{}, filter);
    sensor::MeasurementStats total;
    std::vector<map::Point2> trajectory;
    const auto scans = static_cast<std::size_t>(
        std::min<double>(o.distance_m / o.scan_spacing_m, static_cast<double>(line.size() - 1)));
    for (std::size_t k = 0; k < scans; ++k) {
      const std::size_t at = static_cast<std::size_t>(static_cast<double>(k) * o.scan_spacing_m);
      const sensor::Pose pose = pose_along(line, at, world);
      const auto cloud = world.scan(pose, camera, o.seed * 1000003u + k);
      const auto& batch = builder.build(cloud, pose, storage);
      storage.update_window(scene.geometry.index_of(line[at]));
      storage.fuse_all(batch.measurements);
      trajectory.push_back(line[at]);
      total.points_in += batch.stats.points_in;
      total.points_used += batch.stats.points_used;
      total.above_clearance += batch.stats.above_clearance;
      total.above_cell_floor += batch.stats.above_cell_floor;
      total.above_map_surface += batch.stats.above_map_surface;
      total.cells_measured += batch.stats.cells_measured;
    }

    const io::MapLayers layers = io::extract_layers(storage);
    io::write_layers_npy(layers, out / "map.npy", out / "variance.npy");
    io::RenderOptions render;
    render.pixels_per_cell = 2;
    io::RgbImage image = io::render_hillshade(layers, render);
    // Trajectory in red (picture convention of map_render.h: x = i, y up = j).
    for (std::size_t k = 1; k < trajectory.size(); ++k) {
      auto px = [&](map::Point2 p) {
        const map::CellIndex c = scene.geometry.index_of(p);
        return std::pair<int, int>{(c.i - layers.box.min.i) * 2 + 1,
                                   (layers.box.max.j - 1 - c.j) * 2 + 1};
      };
      const auto [x0, y0] = px(trajectory[k - 1]);
      const auto [x1, y1] = px(trajectory[k]);
      image.draw_line(x0, y0, x1, y1, io::Rgb{220, 30, 30});
    }
    io::write_png(out / "map.png", image);

    const map::MemoryUsage mem = storage.memory();
    char checksum[32];
    std::snprintf(checksum, sizeof checksum, "%016llx",
                  static_cast<unsigned long long>(map::content_checksum(storage)));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    nlohmann::json report = {{"storage", o.storage},
                             {"seed", o.seed},
                             {"scans", scans},
                             {"distance_m", static_cast<double>(scans) * o.scan_spacing_m},
                             {"points",
                              {{"in", total.points_in},
                               {"used", total.points_used},
                               {"above_clearance", total.above_clearance},
                               {"above_cell_floor", total.above_cell_floor},
                               {"above_map_surface", total.above_map_surface}}},
                             {"map",
                              {{"known_cells", storage.known_cells()},
                               {"memory_bytes", mem.bytes},
                               {"bytes_per_known_cell", mem.bytes_per_known_cell()},
                               {"checksum", checksum}}},
                             {"wall_time_s", wall}};
    std::ofstream(out / "report.json") << report.dump(2) << "\n";
    std::cout << "demo: " << scans << " clouds, " << storage.known_cells() << " known cells ("
              << mem.bytes_per_known_cell() << " B/cell, " << o.storage << "), checksum "
              << checksum << " -> " << (out / "map.png").string() << std::endl;
  });
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  auto* demo = app.add_subcommand("demo", "Map a built-in tunnel scene from simulated clouds");
  demo->add_option("--out", o->out, "Output folder")->capture_default_str();
  demo->add_option("--storage", o->storage,
                   "grid, quadtree, cached_quadtree, tiled or tiled_quantised")
      ->capture_default_str();
  demo->add_option("--seed", o->seed, "Scene and sensor-noise seed")->capture_default_str();
  demo->add_option("--distance", o->distance_m, "Metres driven along the first tunnel")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  demo->callback([o] { run_demo(*o); });
}

}  // namespace burrow::cli
