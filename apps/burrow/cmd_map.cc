// `burrow map`: a map built offline from recorded data (clouds + poses, or depth images), with
// the outputs of a mission (see src/offline/offline_map.h).

#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>

#include "burrow/io/npy.h"
#include "burrow/map/fusion.h"
#include "burrow/offline/offline_map.h"
#include "burrow/recording/file_sources.h"
#include "commands.h"
#include "progress.h"
#ifdef BURROW_WITH_ROS
#include "burrow/ros/bridge/bag_cloud_source.h"
#endif

namespace burrow::cli {
namespace {

struct MapOptions {
  // Sources (exactly one).
  std::string clouds;  // with poses
  std::string poses;
  std::string depth;
  std::string bag;  // a rosbag: PointCloud2 on cloud_topic, poses from its tf
  std::string cloud_topic = "/points";
  std::string map_frame = "map";
  // Depth images.
  double depth_scale = 1000.0;
  double max_depth = 10.0;
  int pixel_stride = 1;
  // The recording's frame.
  std::string up = "+z";
  // Mapping.
  std::string storage = "tiled";
  std::string robot;  // default by source
  std::string noise;  // default: the robot's sensor
  double resolution = map::kDefaultResolution;
  double g_max = 0.0;
  double robot_radius = -1.0;
  double fusion_conflict_sigmas = map::kDefaultConflictSigmas;
  double sensor_height = std::numeric_limits<double>::quiet_NaN();
  double clearance = std::numeric_limits<double>::quiet_NaN();
  bool skip_bad = false;
  std::string out = "out/map";
};

struct Source {
  std::unique_ptr<sensor::CloudSource> stream;
  std::optional<std::size_t> frames;
  std::string default_robot;
  // After the run: what the source has to add to the summary (clouds it dropped).
  std::function<std::string()> summary;
};

// One function per kind of recording; a new kind (a rosbag) adds its options and a branch here.
Source open_source(const MapOptions& o) {
  const int kinds =
      (o.clouds.empty() ? 0 : 1) + (o.depth.empty() ? 0 : 1) + (o.bag.empty() ? 0 : 1);
  if (kinds != 1) {
    throw UserError(
        "give exactly one source: --clouds DIR --poses FILE, --depth DIR, or --bag FILE");
  }
  Source s;
  try {
    if (!o.bag.empty()) {
#ifdef BURROW_WITH_ROS
      if (!o.poses.empty()) throw UserError("--poses goes with --clouds, not --bag");
      ros::BagSourceOptions options;
      options.cloud_topic = o.cloud_topic;
      options.map_frame = o.map_frame;
      std::unique_ptr<ros::BagCloudSource> bag;
      try {
        bag = std::make_unique<ros::BagCloudSource>(o.bag, options);
      } catch (const std::runtime_error& e) {
        throw UserError(e.what());
      }
      s.frames = static_cast<std::size_t>(bag->clouds_in_bag());
      const ros::BagCloudSource* b = bag.get();
      s.summary = [b] {
        return std::to_string(b->dropped_without_tf()) + " clouds dropped without a transform";
      };
      s.stream = std::move(bag);
      s.default_robot = "wheeled";  // the simulator's bags are lidar; --robot for others
#else
      throw UserError("--bag: this burrow was built without ROS support");
#endif
    } else if (!o.clouds.empty()) {
      if (o.poses.empty()) throw UserError("--clouds needs --poses FILE");
      auto folder = std::make_unique<recording::CloudFolderSource>(o.clouds, o.poses);
      s.frames = folder->frames();
      s.stream = std::move(folder);
      s.default_robot = "wheeled";  // a lidar
    } else {
      if (!o.poses.empty()) throw UserError("--poses goes with --clouds, not --depth");
      recording::DepthConversion conversion;
      conversion.units_per_metre = o.depth_scale;
      conversion.max_depth_m = o.max_depth;
      conversion.stride = o.pixel_stride;
      auto folder = std::make_unique<recording::DepthFolderSource>(o.depth, conversion);
      s.frames = folder->frames();
      s.stream = std::move(folder);
      s.default_robot = "hexapod";  // an RGB-D camera
    }
  } catch (const io::FormatError& e) {
    throw UserError(e.what());
  }
  const auto up = recording::up_axis_rotation(o.up);
  if (!up) throw UserError("--up must be +x, -x, +y, -y, +z or -z, got '" + o.up + "'");
  if (!up->isApprox(sensor::Pose::Identity())) {
    s.stream = std::make_unique<recording::ReframedSource>(std::move(s.stream), *up);
  }
  return s;
}

// The frame count and cells so far: a bar on a terminal, a line now and then in a log.
void print_progress(ProgressPrinter& printer, const offline::Progress& p) {
  char line[160];
  double fraction = 0.0;
  if (p.frames_total) {
    std::snprintf(line, sizeof line, "frame %zu/%zu  points %zu  cells %zu", p.frames_done,
                  *p.frames_total, p.points, p.known_cells);
    if (*p.frames_total > 0) {
      fraction = static_cast<double>(p.frames_done) / static_cast<double>(*p.frames_total);
    }
  } else {
    std::snprintf(line, sizeof line, "frame %zu  points %zu  cells %zu", p.frames_done, p.points,
                  p.known_cells);
  }
  printer(fraction, line);
}

void run_map(const MapOptions& o) {
  Source source = open_source(o);
  offline::MapConfig c;
  c.storage = map::parse_storage_kind(o.storage);
  c.options.resolution = o.resolution;
  c.robot = o.robot.empty() ? source.default_robot : o.robot;
  if (o.g_max > 0.0) c.options.g_max = o.g_max;
  if (o.robot_radius >= 0.0) c.options.robot_radius = o.robot_radius;
  if (o.noise == "rgbd") c.options.noise = sensor::RgbdNoiseModel{};
  if (o.noise == "lidar") c.options.noise = sensor::LidarNoiseModel{};
  if (!std::isnan(o.sensor_height)) c.options.sensor_height_m = o.sensor_height;
  if (!std::isnan(o.clearance)) c.options.clearance_m = o.clearance;
  c.skip_bad_frames = o.skip_bad;
  c.options.fusion_conflict_sigmas = o.fusion_conflict_sigmas;
  nlohmann::json rep;
  try {
    ProgressPrinter printer("map");
    rep = offline::build_map(*source.stream, c, o.out, source.frames,
                             [&](const offline::Progress& p) { print_progress(printer, p); });
  } catch (const io::FormatError& e) {
    throw UserError(e.what());
  }
  for (const auto& s : rep["skipped"]) {
    std::cerr << "map: skipped frame " << s["frame"].get<std::size_t>() << ": "
              << s["error"].get<std::string>() << "\n";
  }
  std::printf(
      "map: %s: %zu clouds read, %zu skipped, %zu points, %zu known cells, checksum %s -> %s\n",
      rep["source"].get<std::string>().c_str(), rep["clouds_read"].get<std::size_t>(),
      rep["clouds_skipped"].get<std::size_t>(), rep["points"]["read"].get<std::size_t>(),
      rep["map"]["known_cells"].get<std::size_t>(),
      rep["map"]["checksum"].get<std::string>().c_str(), o.out.c_str());
  if (source.summary) std::printf("map: %s\n", source.summary().c_str());
}

}  // namespace

void add_map_command(CLI::App& app) {
  auto o = std::make_shared<MapOptions>();
  auto* cmd = app.add_subcommand(
      "map", "Build a map offline from recorded clouds, depth images or a rosbag");
  cmd->add_option("--clouds", o->clouds, "Folder of PCD, PLY or x y z (.xyz/.txt/.dat) clouds");
  cmd->add_option("--poses", o->poses,
                  "Poses file of --clouds: one line per cloud, 'file x y z qx qy qz qw'");
  cmd->add_option("--depth", o->depth,
                  "Folder of depth images: camera-intrinsics.txt, frame-*.depth.png, "
                  "frame-*.pose.txt (4x4 camera-to-world)");
  cmd->add_option("--bag", o->bag,
                  "A rosbag: the PointCloud2 messages of --cloud-topic, each with the sensor "
                  "pose from the bag's tf (needs a build with ROS)");
  cmd->add_option("--cloud-topic", o->cloud_topic, "The bag's PointCloud2 topic")
      ->capture_default_str();
  cmd->add_option("--map-frame", o->map_frame, "The bag's fixed frame for the tf lookups")
      ->capture_default_str();
  cmd->add_option("--depth-scale", o->depth_scale, "Depth image units per metre")
      ->capture_default_str()
      ->check(finite_number() & CLI::PositiveNumber);
  cmd->add_option("--max-depth", o->max_depth, "Depth samples beyond this are dropped, metres")
      ->capture_default_str()
      ->check(finite_number() & CLI::PositiveNumber);
  cmd->add_option("--pixel-stride", o->pixel_stride, "Use every N-th pixel of every N-th row")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--up", o->up, "Axis of the recording's frame that points up: +x ... -z")
      ->capture_default_str();
  cmd->add_option("--storage", o->storage,
                  "grid, quadtree, cached_quadtree, tiled, tiled_quantised")
      ->capture_default_str();
  cmd->add_option("--resolution", o->resolution, "Cell size, metres")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(0.005, 10.0));
  cmd->add_option("--robot", o->robot,
                  "Robot profile: hexapod or wheeled (default: hexapod for --depth, wheeled for "
                  "--clouds)")
      ->check(CLI::IsMember({"hexapod", "wheeled"}));
  cmd->add_option("--noise", o->noise,
                  "Sensor noise model: rgbd or lidar, with the model's defaults (default: the "
                  "robot's, with its heading term)")
      ->check(CLI::IsMember({"rgbd", "lidar"}));
  cmd->add_option("--gmax", o->g_max, "Override the robot's g_max, metres")
      ->check(finite_number() & CLI::PositiveNumber);
  cmd->add_option("--robot-radius", o->robot_radius, "Override the robot's radius, metres")
      ->check(finite_number() & CLI::NonNegativeNumber);
  cmd->add_option("--sensor-height", o->sensor_height,
                  "Sensor height above the ground, metres (default: the robot's)");
  cmd->add_option("--clearance", o->clearance,
                  "Points higher than this above the ground are ceiling, metres (default: the "
                  "robot's; inf keeps all)");
  add_fusion_conflict_option(cmd, o->fusion_conflict_sigmas);
  cmd->add_flag("--skip-bad", o->skip_bad,
                "Skip and count frames whose files are missing or malformed (default: stop)");
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  cmd->callback([o] { run_map(*o); });
}

}  // namespace burrow::cli
