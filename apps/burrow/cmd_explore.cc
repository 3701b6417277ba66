// `burrow explore`: an autonomous exploration mission in simulation (see src/mission/).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "burrow/mission/mission.h"
#include "burrow/sim/builtin_worlds.h"
#include "commands.h"
#include "progress.h"
#ifdef BURROW_WITH_ROS
#include "burrow/ros/bridge/bag_recorder.h"
#endif

namespace burrow::cli {
namespace {

struct ExploreOptions {
  mission::MissionConfig config;
  std::string storage = "tiled";
  std::string strategy;      // empty: robot::default_strategy
  std::string smooth_paths;  // on, off, or empty: the strategy's default
  std::string up = "auto";
  std::string out = "out/explore";
  std::vector<double> start;  // x, y[, yaw]
  double g_max = 0.0;
  double robot_radius = -1.0;
  double approach_radius = 0.0;
  double approach_wide_radius = -1.0;
  int frontier_min_cells = 0;
  int travel_min_cells = 0;
  int tour_close_looks = -1;
  double early_decision = -1.0;
  double lookahead = -1.0;
  bool two_way = false;
  bool tour_price_turns = false;
  bool local_only = false;
  std::string record;  // rosbag of the sensor stream, when set
  std::string resume;
};

void run_explore(ExploreOptions& o) {
  auto& c = o.config;
  auto& options = c.options;
  c.storage = map::parse_storage_kind(o.storage);
  options.strategy = o.strategy.empty()
                         ? robot::default_strategy(!o.local_only)
                         : explore::parse_strategy(o.strategy).value();  // CLI11 checked it
  if (!o.smooth_paths.empty()) options.smooth_paths = o.smooth_paths == "on";
  c.up = mesh_up_axis(o.up);
  if (!o.start.empty()) {
    if (o.start.size() < 2 || o.start.size() > 3) throw UserError("--start takes X,Y[,YAW]");
    sim::StartPose start;
    start.x = o.start[0];
    start.y = o.start[1];
    start.yaw = o.start.size() == 3 ? o.start[2] : 0.0;
    c.start = start;
  }
  if (o.g_max > 0.0) options.g_max = o.g_max;
  if (o.robot_radius >= 0.0) options.robot_radius = o.robot_radius;
  if (o.approach_radius > 0.0) options.approach_radius_m = o.approach_radius;
  if (o.approach_wide_radius >= 0.0) options.approach_wide_radius_m = o.approach_wide_radius;
  if (o.frontier_min_cells > 0) options.frontier_min_cells = o.frontier_min_cells;
  if (o.travel_min_cells > 0) options.travel_min_cells = o.travel_min_cells;
  if (o.tour_close_looks >= 0) options.tour_close_looks = o.tour_close_looks;
  if (o.early_decision >= 0.0) options.early_decision_m = o.early_decision;
  if (o.lookahead >= 0.0) options.follower_lookahead_m = o.lookahead;
  options.two_way = o.two_way;
  options.tour_price_turns = o.tour_price_turns;
  options.global_memory = !o.local_only;
  mission::ScanCallback on_scan;
#ifdef BURROW_WITH_ROS
  std::unique_ptr<ros::BagRecorder> recorder;
  if (!o.record.empty()) {
    recorder = std::make_unique<ros::BagRecorder>(o.record);
    on_scan = [&](const mission::ScanRecord& s) {
      recorder->write({s.t, s.cloud, s.est_body_pose, s.sensor_mount});
    };
  }
#else
  if (!o.record.empty()) throw UserError("--record: this burrow was built without ROS support");
#endif
  if (!o.resume.empty()) c.resume_from = o.resume;
  mission::MissionResult result;
  {
    ProgressPrinter printer("explore");
    result = mission::run_mission(
        c, o.out,
        [&](const mission::MissionProgress& p) {
          char line[256];
          std::snprintf(
              line, sizeof line,
              "sim %7.1f s  coverage %5.1f %%  distance %7.1f m  decisions %5lld  cells %zu",
              p.sim_time_s, 100.0 * p.coverage, p.distance_m, static_cast<long long>(p.decisions),
              p.known_cells);
          printer(p.sim_time_s / p.max_sim_time_s, line);
        },
        on_scan);
  }
#ifdef BURROW_WITH_ROS
  if (recorder) {
    recorder->close();
    std::printf("explore: recorded %lld scans to %s\n", static_cast<long long>(recorder->scans()),
                o.record.c_str());
  }
#endif
  const auto& r = result.report;
  // When the observed coverage (what the sensor measured) first reached 90 and 99 %.
  const auto crossing = [&](const char* key) {
    const auto& v = r["efficiency"]["observed_coverage"][key];
    return v.is_null() ? std::string("-") : std::to_string(std::lround(v.get<double>())) + " s";
  };
  std::printf(
      "explore: %s, %s, %s, %s: %s after %.0f s sim (%.1f s wall), coverage %.3f, %.1f m, "
      "T90 %s, T99 %s (observed), end %.0f s, %s known cells, checksum %s -> %s/report.html\n",
      r["world"].get<std::string>().c_str(), r["robot"].get<std::string>().c_str(),
      r["storage"].get<std::string>().c_str(), r["strategy"].get<std::string>().c_str(),
      r["termination"].get<std::string>().c_str(), r["sim_time_s"].get<double>(),
      r["wall_time_s"].get<double>(), r["coverage"].get<double>(), r["distance_m"].get<double>(),
      crossing("t90_s").c_str(), crossing("t99_s").c_str(), r["sim_time_s"].get<double>(),
      std::to_string(r["map"]["known_cells"].get<std::size_t>()).c_str(),
      r["map"]["checksum"].get<std::string>().c_str(), o.out.c_str());
}

}  // namespace

void add_explore_command(CLI::App& app) {
  auto o = std::make_shared<ExploreOptions>();
  const std::string worlds = builtin_worlds_text();
  auto* cmd = app.add_subcommand("explore", "Autonomous exploration mission in simulation");
  cmd->add_option("--world", o->config.world, "Built-in world (" + worlds + ") or a mesh file")
      ->capture_default_str();
  cmd->add_option("--robot", o->config.robot, "hexapod or wheeled")
      ->capture_default_str()
      ->check(CLI::IsMember({"hexapod", "wheeled"}));
  cmd->add_option("--storage", o->storage,
                  "grid, quadtree, cached_quadtree, tiled, tiled_quantised")
      ->capture_default_str();
  cmd->add_option("--strategy", o->strategy,
                  "How goals are chosen: paper (the paper's cheapest goal in the window, then "
                  "the nearest remembered frontier), nearest (explore_lite-style score), tour "
                  "(an open travelling-salesman tour over every open frontier, frontiers closed "
                  "once looked at; the default, paper with --local-only)")
      ->check(CLI::IsMember({"paper", "nearest", "tour"}));
  cmd->add_option("--smooth-paths", o->smooth_paths,
                  "on: path corners rounded where the map allows, so the robot drives round "
                  "them; off: the paper's polylines, a stop at every sharp bend (default: on for "
                  "nearest and tour, off for paper)")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--tour-close-looks", o->tour_close_looks,
                  "tour: a frontier looked at this many times in clear sight from within range "
                  "and still open is closed (0: never; default: 16)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--early-decision", o->early_decision,
                  "nearest, tour: with this many metres of path left to a local goal whose "
                  "frontier the sensor has resolved, the next goal is chosen and the robot runs "
                  "on into it (0: it stops at the goal; default: 0)")
      ->check(finite_number() & CLI::Range(0.0, 1000.0));
  cmd->add_option("--lookahead", o->lookahead,
                  "Between stops the follower steers to the point this many metres ahead on the "
                  "path (pure pursuit) at the speed the path's curvature allows (0: the paper's "
                  "waypoint law; default: 0)")
      ->check(finite_number() & CLI::Range(0.0, 100.0));
  cmd->add_flag("--two-way", o->two_way,
                "Each stretch of path between stops is driven forward or in reverse, whichever "
                "needs the smaller turn on the spot (robots with a lidar only)");
  cmd->add_flag("--tour-price-turns", o->tour_price_turns,
                "tour: the first leg is priced with the turn the robot makes before it");
  cmd->add_option("--seed", o->config.seed, "World, sensor noise and drift seed")
      ->capture_default_str()
      ->check(unsigned_integer());
  cmd->add_option("--max-sim-time", o->config.max_sim_time_s, "Mission time limit, simulated s")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(1.0, 1e6));
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  cmd->add_flag("--perfect-localization", o->config.perfect_localization,
                "The mapping sees the true pose (no drift)");
  add_drift_options(cmd, o->config.drift_seed, o->config.drift_scale);
  add_fusion_conflict_option(cmd, o->config.options.fusion_conflict_sigmas);
  cmd->add_option("--up", o->up, "Up axis of a mesh file: auto, +x, -x, +y, -y, +z, -z")
      ->capture_default_str();
  cmd->add_option("--start", o->start, "Start position X,Y[,YAW] (default: the world's)")
      ->delimiter(',')
      ->check(finite_number());
  cmd->add_option("--gmax", o->g_max, "Override the robot's g_max, metres")
      ->check(finite_number() & CLI::PositiveNumber);
  cmd->add_option("--robot-radius", o->robot_radius, "Override the robot's radius, metres")
      ->check(finite_number() & CLI::NonNegativeNumber);
  cmd->add_option("--approach-radius", o->approach_radius,
                  "When no frontier in the window is reachable, drive to a reachable cell within "
                  "this many metres of one (default: 2.5)")
      ->check(finite_number() & CLI::Range(0.01, 1e3));
  cmd->add_option("--approach-wide-radius", o->approach_wide_radius,
                  "A frontier that no cell within the approach radius gets the robot closer to is "
                  "approached from cells within this many metres (0: none; default: 10)")
      ->check(finite_number() & CLI::Range(0.0, 1e3));
  cmd->add_option("--frontier-min-cells", o->frontier_min_cells,
                  "Groups of fewer frontier cells (8-connected) are no goals (default: 1, every "
                  "group)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--travel-min-cells", o->travel_min_cells,
                  "Remembered frontiers of fewer cells are not travelled back to; in the window "
                  "they are still goals (default: 1, every frontier)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_flag("--local-only", o->local_only,
                "The paper's explorer alone: no global frontier memory (the paper's strategy; "
                "the others need the memory)");
  cmd->add_option("--record", o->record,
                  "Write the sensor stream as a rosbag (PointCloud2 on /points, /tf, /tf_static, "
                  "/odom; needs a build with ROS)");
  o->config.autosave_period_s = 30.0;
  cmd->add_option("--autosave-period", o->config.autosave_period_s,
                  "Save the map and the resume state to the output folder every S wall-clock "
                  "seconds (0: never)")
      ->capture_default_str()
      ->check(finite_number() & CLI::Range(0.0, 1e6));
  cmd->add_option("--resume", o->resume,
                  "Continue the mission saved in this resume.json (an autosave); its world, "
                  "robot, seed and storage are used")
      ->check(CLI::ExistingFile);
  cmd->callback([o] { run_explore(*o); });
}

}  // namespace burrow::cli
