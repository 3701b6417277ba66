#include "mission/mission.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "explore/explorer.h"
#include "explore/replay.h"
#include "io/atomic_file.h"
#include "io/map_file.h"
#include "map/checksum.h"
#include "mission/outputs.h"
#include "sim/builtin_worlds.h"
#include "sim/ground_truth.h"
#include "sim/localization.h"
#include "sim/robot_motion.h"
#include "sim/robot_profile.h"
#include "sim/sim_sensors.h"

namespace burrow::mission {
namespace {

using Clock = std::chrono::steady_clock;

// The robot's motion asks the ground truth what the floor is like.
class GroundTruthOracle final : public sim::TerrainOracle {
 public:
  explicit GroundTruthOracle(const sim::GroundTruth& gt) : gt_(&gt) {}
  map::MapGeometry geometry() const override { return gt_->geometry(); }
  std::optional<float> floor_height(map::CellIndex c) const override {
    return gt_->floor_height(c);
  }
  bool is_traversable(map::CellIndex c) const override { return gt_->is_traversable(c); }

 private:
  const sim::GroundTruth* gt_;
};

sim::World make_world(const MissionConfig& c) {
  if (sim::is_builtin_world(c.world)) return sim::make_builtin_world(c.world, c.seed);
  if (!std::filesystem::exists(c.world)) {
    std::string names;
    for (const auto& n : sim::builtin_world_names()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("world '" + c.world + "' is neither a built-in world (" + names +
                                ") nor a file");
  }
  sim::MeshLoadOptions options;
  options.up = c.up;
  try {
    return sim::load_world_file(c.world, options, c.start);
  } catch (const std::runtime_error& e) {
    // A mesh that cannot be read is the user's file, not a fault of the mission: exit code 2.
    throw std::invalid_argument(e.what());
  }
}

double window_half_extent(const sim::RobotProfile& p) {
  // The window covers what the sensor sees plus a margin (capped: a 30 m lidar's full range
  // would make every scan's processes 9 times the work for cells seen at grazing angles).
  const double range = std::visit([](const auto& s) { return s.max_range_m; }, p.sensor);
  return std::min(range, 10.0) + 2.0;
}

// Radius around the robot's centre inside which the sensor never sees the floor.
double blind_radius(const sim::RobotProfile& p) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  // The lowest ray of a camera or the lowest beam of a lidar, degrees below the horizon.
  const double down_deg =
      p.sensor_pitch_deg +
      std::visit([](const auto& s) { return s.vertical_fov_deg / 2.0; }, p.sensor);
  if (down_deg <= 1.0) return 10.0;
  return p.sensor_height_m / std::tan(std::min(down_deg, 89.0) * kDeg) +
         std::abs(p.sensor_forward_m);
}

}  // namespace

explore::ExplorerConfig explorer_config(const MissionConfig& c, const sim::RobotProfile& p) {
  explore::ExplorerConfig e;
  e.terrain.resolution = c.resolution;
  e.terrain.g_max = c.g_max.value_or(p.g_max_m);
  e.terrain.robot_radius = c.robot_radius.value_or(p.radius_m);
  e.window.half_extent_m = window_half_extent(p);
  e.noise = sim::noise_model(p.sensor);
  e.surface_filter.sensor_height_m = p.sensor_height_m;
  e.surface_filter.clearance_m = p.clearance_m;
  e.follower.max_speed_mps = p.max_speed_mps;
  e.follower.max_angular_radps = p.max_angular_radps;
  e.follower.control_period_s = c.control_period_s;
  // Room to brake from full speed at the acceleration limit, so the 1 cm tolerance holds.
  e.follower.slow_down_distance_m =
      std::max(e.follower.slow_down_distance_m,
               1.2 * p.max_speed_mps * p.max_speed_mps / (2.0 * p.max_accel_mps2));
  e.follower.pass_radius_m = c.waypoint_pass_radius_m.value_or(
      std::max(2.0 * c.resolution, 2.0 * p.max_speed_mps * c.control_period_s));
  e.follower.max_angular_accel_radps2 = p.max_angular_accel_radps2;
  // Waypoints where the path really bends: an 8-connected A* path is a staircase of one-cell
  // steps, and keeping every step (a tolerance below half a cell) makes a 45 degree stop of each.
  // Two cells still keep the path within a cell of what the planner found.
  e.path_simplify_tolerance_m = std::max(e.path_simplify_tolerance_m, 2.0 * c.resolution);
  e.memory.enabled = c.global_memory;
  // The sensor does not see the floor right around the robot (a level lidar's lowest beam meets
  // it metres away); planning starts from the nearest known cell beyond that blind disc.
  e.start_search_radius_m = std::max(e.start_search_radius_m, blind_radius(p) + 0.5);
  return e;
}

namespace {

// Resident set size of this process (Linux /proc/self/statm), or 0 where there is none.
std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return 0;
  return pages_resident * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

// What an autosave's resume.json holds besides the map.
struct ResumeState {
  double t = 0.0;
  std::int64_t scans = 0;
  double next_scan = 0.0;
  double next_coverage = 0.0;
  double x = 0.0, y = 0.0, yaw = 0.0;  // true robot pose
  double distance_m = 0.0;
  std::string localization;  // sim::DriftingLocalization::save_state()
  std::filesystem::path map_file;
  std::uint64_t map_checksum = 0;  // map::content_checksum of what the map file must hold
  std::size_t known_cells = 0;
};

constexpr int kResumeVersion = 1;

// Reads `path` (a resume.json), overrides the mission's identity in `c` with what it names.
// Throws std::invalid_argument naming the file for anything unreadable or missing.
ResumeState read_resume(const std::filesystem::path& path, MissionConfig& c) {
  auto fail = [&](const std::string& why) -> std::invalid_argument {
    return std::invalid_argument("cannot resume from '" + path.string() + "': " + why);
  };
  std::ifstream in(path);
  if (!in) throw fail("cannot open it");
  ResumeState r;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("version").get<int>() != kResumeVersion) {
      throw fail("version " + j.at("version").dump() + " (this build reads " +
                 std::to_string(kResumeVersion) + ")");
    }
    const auto& m = j.at("mission");
    c.world = m.at("world").get<std::string>();
    c.robot = m.at("robot").get<std::string>();
    c.storage = map::parse_storage_kind(m.at("storage").get<std::string>());
    c.seed = m.at("seed").get<std::uint64_t>();
    c.resolution = m.at("resolution").get<double>();
    c.perfect_localization = m.at("perfect_localization").get<bool>();
    c.max_sim_time_s = m.at("max_sim_time_s").get<double>();
    c.control_period_s = m.at("control_period_s").get<double>();
    const auto& st = j.at("state");
    r.t = st.at("sim_time_s").get<double>();
    r.scans = st.at("scans").get<std::int64_t>();
    r.next_scan = st.at("next_scan_s").get<double>();
    r.next_coverage = st.at("next_coverage_s").get<double>();
    r.x = st.at("robot").at(0).get<double>();
    r.y = st.at("robot").at(1).get<double>();
    r.yaw = st.at("robot").at(2).get<double>();
    r.distance_m = st.at("distance_m").get<double>();
    r.localization = st.at("localization").get<std::string>();
    const auto& mp = j.at("map");
    r.map_file = path.parent_path() / mp.at("file").get<std::string>();
    r.map_checksum = std::stoull(mp.at("checksum").get<std::string>(), nullptr, 16);
    r.known_cells = mp.at("known_cells").get<std::size_t>();
  } catch (const nlohmann::json::exception& e) {
    throw fail(std::string("not a resume file: ") + e.what());
  } catch (const std::logic_error& e) {  // stoull, parse_storage_kind
    if (dynamic_cast<const std::invalid_argument*>(&e) &&
        std::string(e.what()).rfind("cannot resume", 0) == 0) {
      throw;
    }
    throw fail(e.what());
  }
  if (!(std::isfinite(r.t) && r.t >= 0.0 && r.scans >= 0)) throw fail("invalid time or scans");
  return r;
}

void validate(const MissionConfig& c) {
  if (!(c.max_sim_time_s > 0.0) || !std::isfinite(c.max_sim_time_s)) {
    throw std::invalid_argument("max sim time must be a positive number of seconds");
  }
  if (!(c.control_period_s > 0.0 && c.control_period_s <= 0.5)) {
    throw std::invalid_argument("control period must be in (0, 0.5] s");
  }
  if (!(c.coverage_period_s > 0.0)) throw std::invalid_argument("coverage period must be > 0");
  if (!(c.report_blocked_after_s > 0.0)) {
    throw std::invalid_argument("report-blocked period must be > 0");
  }
  if (c.g_max && !(*c.g_max > 0.0)) throw std::invalid_argument("g_max must be > 0");
  if (c.waypoint_pass_radius_m &&
      !(std::isfinite(*c.waypoint_pass_radius_m) && *c.waypoint_pass_radius_m >= 0.0)) {
    throw std::invalid_argument("waypoint pass radius must be >= 0");
  }
  if (c.robot_radius && !(*c.robot_radius >= 0.0)) {
    throw std::invalid_argument("robot radius must be >= 0");
  }
  if (!(c.autosave_period_s >= 0.0 && std::isfinite(c.autosave_period_s))) {
    throw std::invalid_argument("autosave period must be >= 0 s");
  }
}

// The robot's profile with the config's sensor when it sets one.
sim::RobotProfile mission_profile(const MissionConfig& config) {
  sim::RobotProfile p = sim::robot_profile(config.robot);
  if (config.sensor) p.sensor = *config.sensor;
  return p;
}

}  // namespace

explore::ExplorerConfig explorer_config(const MissionConfig& config) {
  return explorer_config(config, mission_profile(config));
}

MissionResult run_mission(const MissionConfig& requested, const std::filesystem::path& out_dir,
                          const ProgressCallback& progress, const ScanCallback& on_scan) {
  MissionConfig config = requested;
  std::optional<ResumeState> resume;
  if (config.resume_from) resume = read_resume(*config.resume_from, config);
  validate(config);
  const auto wall_start = Clock::now();
  const sim::RobotProfile profile = mission_profile(config);
  const sim::World world = make_world(config);

  sim::GroundTruthConfig gtc;
  gtc.resolution = config.resolution;
  gtc.g_max = config.g_max.value_or(profile.g_max_m);
  gtc.robot_radius = config.robot_radius.value_or(profile.radius_m);
  gtc.max_step = profile.max_step_m;
  gtc.min_headroom = profile.clearance_m;  // the same ceiling rule as the map's filter
  gtc.start = config.start;
  const sim::GroundTruth truth = sim::compute_ground_truth(world, gtc);
  if (!truth.start_found() || truth.reachable_cells() == 0) {
    throw std::invalid_argument("world '" + world.name() +
                                "': the start pose is not on traversable floor for this robot");
  }
  const GroundTruthOracle oracle(truth);
  const sim::StartPose start = config.start.value_or(world.start());
  sim::RobotMotion motion(profile, oracle, resume ? resume->x : start.x,
                          resume ? resume->y : start.y, resume ? resume->yaw : start.yaw);
  sim::DriftingLocalization localization(profile.drift, config.seed ^ 0x10ca112a7e0ULL,
                                         config.perfect_localization);
  if (resume) {
    try {
      localization.restore_state(resume->localization);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("cannot resume from '" + config.resume_from->string() +
                                  "': " + e.what());
    }
  }
  const sim::Scanner scanner(profile.sensor);
  const explore::ExplorerConfig ecfg = explorer_config(config, profile);

  MissionResult result;
  std::filesystem::create_directories(out_dir);

  map::with_storage(
      config.storage, map::MapGeometry(ecfg.terrain.resolution), ecfg.window,
      [&](auto& fresh_storage) {
        if (resume) {
          // The map is validated completely (identity, size, checksum, every tile) before the
          // storage is touched; then it must be the map resume.json describes.
          try {
            io::load_map_into(resume->map_file, fresh_storage);
          } catch (const io::FormatError& e) {
            throw std::invalid_argument("cannot resume: " + std::string(e.what()));
          }
          if (map::content_checksum(fresh_storage) != resume->map_checksum ||
              fresh_storage.known_cells() != resume->known_cells) {
            throw std::invalid_argument("cannot resume: '" + resume->map_file.string() +
                                        "' is not the map '" + config.resume_from->string() +
                                        "' describes (checksum " +
                                        hex64(map::content_checksum(fresh_storage)) +
                                        ", expected " + hex64(resume->map_checksum) + ")");
          }
        }
        using S = std::remove_cvref_t<decltype(fresh_storage)>;
        explore::Explorer<S> explorer(ecfg, std::move(fresh_storage));
        const double scan_period = 1.0 / scanner.rate_hz();
        const double dt = config.control_period_s;
        double t = resume ? resume->t : 0.0;
        double next_scan = resume ? resume->next_scan : 0.0;
        double next_coverage = resume ? resume->next_coverage : 0.0;
        std::int64_t scans = resume ? resume->scans : 0;
        const double distance_before = resume ? resume->distance_m : 0.0;
        auto distance = [&] { return distance_before + motion.distance_travelled(); };
        std::int64_t autosaves = 0;
        auto last_autosave = Clock::now();
        auto autosave = [&] {
          const auto& map_now = explorer.map();
          io::save_map(out_dir / "map.burrow", map_now);
          const auto& s = motion.state();
          const nlohmann::json j = {{"version", kResumeVersion},
                                    {"mission",
                                     {{"world", config.world},
                                      {"robot", config.robot},
                                      {"storage", std::string(map::storage_name(config.storage))},
                                      {"seed", config.seed},
                                      {"resolution", config.resolution},
                                      {"perfect_localization", config.perfect_localization},
                                      {"max_sim_time_s", config.max_sim_time_s},
                                      {"control_period_s", config.control_period_s}}},
                                    {"state",
                                     {{"sim_time_s", t},
                                      {"scans", scans},
                                      {"next_scan_s", next_scan},
                                      {"next_coverage_s", next_coverage},
                                      {"robot", {s.x, s.y, s.yaw}},
                                      {"distance_m", distance()},
                                      {"localization", localization.save_state()}}},
                                    {"map",
                                     {{"file", "map.burrow"},
                                      {"known_cells", map_now.known_cells()},
                                      {"checksum", hex64(map::content_checksum(map_now))}}}};
          const std::string text = j.dump(2) + "\n";
          io::write_file_atomically(out_dir / "resume.json", text.data(), text.size(), "autosave");
          ++autosaves;
          last_autosave = Clock::now();
        };
        std::string termination = "time_limit";
        nlohmann::json coverage_curve = nlohmann::json::array();
        double coverage = 0.0;
        std::int64_t explored_cells = 0;
        std::int64_t blocked_events = 0;
        std::int64_t blocked_reports = 0;
        double next_blocked_report = config.report_blocked_after_s;

        nlohmann::json series = nlohmann::json::array();
        std::vector<double> window_step_ms;
        auto measure_coverage = [&] {
          explored_cells = 0;
          truth.for_each_reachable([&](map::CellIndex c) {
            if (explorer.map().is_known(c)) ++explored_cells;
          });
          coverage =
              static_cast<double>(explored_cells) / static_cast<double>(truth.reachable_cells());
          coverage_curve.push_back({t, coverage});
          // The soak series: memory against known area, and the per-scan latency of the last
          // window (integrate + decide, wall ms), so growth and slow-down over a long mission
          // show.
          double p99 = 0.0;
          if (!window_step_ms.empty()) {
            const auto k = static_cast<std::size_t>(
                               std::ceil(0.99 * static_cast<double>(window_step_ms.size()))) -
                           1;
            std::nth_element(window_step_ms.begin(),
                             window_step_ms.begin() + static_cast<std::ptrdiff_t>(k),
                             window_step_ms.end());
            p99 = window_step_ms[k];
            window_step_ms.clear();
          }
          series.push_back({t, explorer.map().known_cells(), explorer.map().memory().bytes,
                            resident_bytes(), p99, distance()});
        };
        auto report_progress = [&] {
          if (progress) {
            progress({t, config.max_sim_time_s, coverage, distance(), explorer.decision_count(),
                      explorer.map().known_cells()});
          }
        };

        // A resumed localization continues from its saved estimate (the robot stands where it
        // stood), without a drift increment.
        sensor::Pose estimate =
            resume ? localization.estimate() : localization.update(motion.body_pose());
        while (t < config.max_sim_time_s) {
          if (t + 1e-9 >= next_scan) {
            const sensor::Pose true_sensor = motion.sensor_pose();
            const sensor::Pose est_sensor = estimate * sim::sensor_mount(profile);
            const auto cloud = scanner.scan(
                world, true_sensor,
                config.seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(scans));
            if (on_scan) {
              on_scan({t, scans, &cloud, est_sensor, true_sensor, estimate,
                       sim::sensor_mount(profile)});
            }
            const auto step_start = Clock::now();
            explorer.integrate(cloud, est_sensor, explore::planar_pose(estimate), t);
            explorer.decide(explore::planar_pose(estimate), t);
            window_step_ms.push_back(
                std::chrono::duration<double, std::milli>(Clock::now() - step_start).count());
            ++scans;
            next_scan += scan_period;
            if (explorer.finished()) {
              termination = "no_reachable_goal";
              break;
            }
            if (config.autosave_period_s > 0.0 &&
                std::chrono::duration<double>(Clock::now() - last_autosave).count() >=
                    config.autosave_period_s) {
              autosave();
            }
          }
          if (t + 1e-9 >= next_coverage) {
            measure_coverage();
            report_progress();
            next_coverage += config.coverage_period_s;
          }
          const control::Twist cmd = explorer.command(explore::planar_pose(estimate));
          const sim::StepResult step = motion.step(cmd.linear, cmd.angular, dt);
          if (step.blocked) ++blocked_events;
          if (motion.blocked_time_s() == 0.0) {
            next_blocked_report = config.report_blocked_after_s;
          } else if (motion.blocked_time_s() >= next_blocked_report) {
            explorer.report_blocked(explore::planar_pose(estimate), cmd.linear >= 0.0);
            ++blocked_reports;
            next_blocked_report += config.report_blocked_after_s;
          }
          estimate = localization.update(motion.body_pose());
          t += dt;
          const auto& s = motion.state();
          result.trajectory.push_back({t, s.x, s.y, s.z, s.yaw, estimate.translation().x(),
                                       estimate.translation().y(),
                                       explore::planar_pose(estimate).yaw});
          if (motion.blocked_time_s() > config.stuck_after_s) {
            termination = "stuck";
            break;
          }
        }
        measure_coverage();
        report_progress();

        // Outputs.
        const auto& storage = explorer.map();
        MapPictureOverlay overlay;
        overlay.trajectory.reserve(result.trajectory.size());
        for (const auto& s : result.trajectory) overlay.trajectory.push_back({s.est_x, s.est_y});
        for (const auto& f : explorer.memory().frontiers()) overlay.frontiers.push_back(f.position);
        for (const auto& g : explorer.goals()) overlay.goals.push_back(g.goal);
        write_map_outputs(storage, out_dir, overlay);
        {
          std::ofstream csv(out_dir / "trajectory.csv");
          csv << "t,x,y,z,yaw,est_x,est_y,est_yaw\n";
          for (const auto& s : result.trajectory) {
            csv << s.t << ',' << s.x << ',' << s.y << ',' << s.z << ',' << s.yaw << ',' << s.est_x
                << ',' << s.est_y << ',' << s.est_yaw << '\n';
          }
          if (!csv)
            throw std::runtime_error("cannot write " + (out_dir / "trajectory.csv").string());
        }

        const double r = config.resolution;
        const double cell_area = r * r;
        nlohmann::json& rep = result.report;
        rep["world"] = world.name();
        rep["robot"] = profile.name;
        rep["storage"] = std::string(map::storage_name(config.storage));
        rep["seed"] = config.seed;
        rep["sim_time_s"] = t;
        rep["wall_time_s"] = std::chrono::duration<double>(Clock::now() - wall_start).count();
        rep["distance_m"] = distance();
        rep["explored_area_m2"] = static_cast<double>(explored_cells) * cell_area;
        rep["reachable_area_m2"] = truth.reachable_area_m2();
        rep["coverage"] = coverage;
        rep["termination"] = termination;
        rep["perfect_localization"] = config.perfect_localization;
        rep["scans"] = scans;
        rep["decisions"] = explorer.decision_count();
        rep["blocked_steps"] = blocked_events;
        rep["blocked_reports"] = blocked_reports;
        rep["map"] = map_summary_json(storage);
        rep["steps"] = step_timings_json(explorer.timings());
        rep["local_budget_hits"] = explorer.local_budget_hits();
        rep["remembered_frontiers"] = explorer.memory().frontiers().size();
        rep["coverage_curve"] = coverage_curve;
        rep["autosaves"] = autosaves;
        rep["series_fields"] = {"sim_time_s",     "known_cells",           "map_memory_bytes",
                                "resident_bytes", "step_ms_p99_of_window", "distance_m"};
        rep["series"] = series;
        if (resume) rep["resumed_from_sim_time_s"] = resume->t;
        const sensor::PoseGuardStats& guard = explorer.pose_guard().stats();
        rep["poses_rejected"] = guard.rejected();
        write_report(out_dir, rep);
      });
  return result;
}

}  // namespace burrow::mission
