#include "burrow/mission/mission.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "burrow/explore/explorer.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/map_file.h"
#include "burrow/map/checksum.h"
#include "burrow/mission/efficiency.h"
#include "burrow/mission/goal_counts.h"
#include "burrow/mission/missed_regions.h"
#include "burrow/mission/mission_loop.h"
#include "burrow/mission/observed_area.h"
#include "burrow/mission/simulation.h"
#include "burrow/report/explorer_memory_json.h"
#include "burrow/report/outputs.h"
#include "burrow/robot/explorer_config.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/sim/sim_sensors.h"

namespace burrow::mission {

robot::ExplorerOptions explorer_options(const MissionConfig& c) {
  robot::ExplorerOptions o;
  o.resolution = c.resolution;
  o.g_max = c.g_max;
  o.robot_radius = c.robot_radius;
  o.fusion_conflict_sigmas = c.fusion_conflict_sigmas;
  o.control_period_s = c.control_period_s;
  o.waypoint_pass_radius_m = c.waypoint_pass_radius_m;
  o.global_memory = c.global_memory;
  o.strategy = c.strategy;
  o.smooth_paths = c.smooth_paths;
  o.tour_close_looks = c.tour_close_looks;
  o.early_decision_m = c.early_decision_m;
  o.approach_radius_m = c.approach_radius_m;
  o.approach_wide_radius_m = c.approach_wide_radius_m;
  o.frontier_min_cells = c.frontier_min_cells;
  o.travel_min_cells = c.travel_min_cells;
  return o;
}

explore::ExplorerConfig explorer_config(const MissionConfig& c, const robot::RobotProfile& p) {
  return robot::explorer_config(p, explorer_options(c));
}

namespace {

// What an autosave's resume.json holds besides the map.
struct ResumeState {
  double t = 0.0;
  std::int64_t scans = 0;
  double next_scan = 0.0;
  double next_coverage = 0.0;
  double x = 0.0, y = 0.0, yaw = 0.0;  // true robot pose
  double distance_m = 0.0;
  std::string localization;  // sim::DriftingLocalization::save_state()
  // Written since observed_coverage; older files resume with an empty set and 0.
  ObservedArea observed;
  double max_position_error_m = 0.0;
  // Written since the efficiency measures; older files resume without the crossings before.
  EfficiencyTracker efficiency;
  bool efficiency_saved = false;
  std::filesystem::path map_file;
  std::uint64_t map_checksum = 0;  // map::content_checksum of what the map file must hold
  std::size_t known_cells = 0;
  // The explorer's memory (explorer_memory_json.h); absent in version 1 files, whose missions
  // resume with an empty memory.
  std::optional<nlohmann::json> explorer;
};

// 2: the explorer's memory is saved too. Version 1 files are still read.
constexpr int kResumeVersion = 2;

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
    const int version = j.at("version").get<int>();
    if (version != kResumeVersion && version != 1) {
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
    // Written since the drift's own seed and scale; older files come from missions with the
    // mission's seed and the profile's drift.
    c.drift_seed = m.value("drift_seed", c.seed);
    c.drift_scale = m.value("drift_scale", 1.0);
    c.max_sim_time_s = m.at("max_sim_time_s").get<double>();
    c.control_period_s = m.at("control_period_s").get<double>();
    // Written since the fusion's conflict rule; older files come from missions without it.
    c.fusion_conflict_sigmas = m.value("fusion_conflict_sigmas", 0.0);
    if (m.contains("approach_radius_m")) {
      c.approach_radius_m = m.at("approach_radius_m").get<double>();
    } else {
      c.approach_radius_m.reset();
    }
    // Written since the wide approach; older files come from missions without it.
    c.approach_wide_radius_m = m.value("approach_wide_radius_m", 0.0);
    // Written since the frontier minimum; older files come from missions that kept every group.
    c.frontier_min_cells = m.value("frontier_min_cells", 1);
    // Written since the travel minimum; older files come from missions that travelled to all.
    c.travel_min_cells = m.value("travel_min_cells", 1);
    // Written since the strategies; older files come from missions of the paper's rule.
    const std::string strategy = m.value("strategy", std::string("paper"));
    const std::optional<explore::Strategy> parsed = explore::parse_strategy(strategy);
    if (!parsed) throw fail("unknown strategy '" + strategy + "'");
    c.strategy = *parsed;
    // Written since smoothed paths; older files come from missions of the paper's follower.
    c.smooth_paths = false;
    if (m.contains("smooth_paths")) {
      if (!m.at("smooth_paths").is_boolean()) throw fail("smooth_paths is not true or false");
      c.smooth_paths = m.at("smooth_paths").get<bool>();
    }
    c.tour_close_looks.reset();
    if (m.contains("tour_close_looks")) {
      const nlohmann::json& looks = m.at("tour_close_looks");
      if (!looks.is_number_integer() || looks.get<std::int64_t>() < 0 ||
          looks.get<std::int64_t>() > 1000000) {
        throw fail("tour_close_looks is not a count in [0, 1000000]");
      }
      c.tour_close_looks = looks.get<int>();
    }
    // Written since the option; older files come from missions that chose at the goal.
    c.early_decision_m.reset();
    if (m.contains("early_decision_m")) {
      const nlohmann::json& early = m.at("early_decision_m");
      if (!early.is_number() || !std::isfinite(early.get<double>()) || early.get<double>() < 0.0) {
        throw fail("early_decision_m is not a distance >= 0");
      }
      c.early_decision_m = early.get<double>();
    }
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
    if (st.contains("observed")) r.observed = ObservedArea::from_json(st.at("observed"));
    r.max_position_error_m = st.value("max_position_error_m", 0.0);
    if (st.contains("efficiency")) {
      r.efficiency = EfficiencyTracker::from_json(st.at("efficiency"));
      r.efficiency_saved = true;
    }
    const auto& mp = j.at("map");
    r.map_file = path.parent_path() / mp.at("file").get<std::string>();
    r.map_checksum = std::stoull(mp.at("checksum").get<std::string>(), nullptr, 16);
    r.known_cells = mp.at("known_cells").get<std::size_t>();
    if (version >= 2) r.explorer = j.at("explorer");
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
  if (r.efficiency.last_t_s() > r.t || r.efficiency.last_distance_m() > r.distance_m) {
    throw fail("the coverage crossings (state.efficiency) lie after the saved time or distance");
  }
  return r;
}

}  // namespace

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
  if (c.approach_radius_m && !(std::isfinite(*c.approach_radius_m) && *c.approach_radius_m > 0.0)) {
    throw std::invalid_argument("approach radius must be > 0");
  }
  if (c.approach_wide_radius_m &&
      !(std::isfinite(*c.approach_wide_radius_m) && *c.approach_wide_radius_m >= 0.0)) {
    throw std::invalid_argument("approach wide radius must be >= 0");
  }
  if (c.frontier_min_cells && *c.frontier_min_cells < 1) {
    throw std::invalid_argument("frontier min cells must be at least 1");
  }
  if (c.strategy != explore::Strategy::kPaper && !c.global_memory) {
    throw std::invalid_argument(
        "the nearest and tour strategies need the global memory (not "
        "--local-only)");
  }
  if (c.tour_close_looks && *c.tour_close_looks < 0) {
    throw std::invalid_argument("tour close looks must be >= 0");
  }
  if (c.early_decision_m && !(std::isfinite(*c.early_decision_m) && *c.early_decision_m >= 0.0)) {
    throw std::invalid_argument("early decision distance must be a finite number >= 0");
  }
  if (c.travel_min_cells && *c.travel_min_cells < 1) {
    throw std::invalid_argument("travel min cells must be at least 1");
  }
  if (!(std::isfinite(c.drift_scale) && c.drift_scale >= 0.0)) {
    throw std::invalid_argument("drift scale must be a finite number >= 0");
  }
  if (!(std::isfinite(c.fusion_conflict_sigmas) && c.fusion_conflict_sigmas >= 0.0)) {
    throw std::invalid_argument("fusion conflict sigmas must be a finite number >= 0");
  }
}

nlohmann::json drift_json(const MissionConfig& config) {
  return {{"seed", drift_seed_of(config)}, {"scale", config.drift_scale}};
}

explore::ExplorerConfig explorer_config(const MissionConfig& config) {
  return explorer_config(config, mission_profile(config));
}

namespace {

using Clock = std::chrono::steady_clock;

// A resumed mission's map: validated completely (identity, size, checksum, every tile) before
// the storage is touched; then it must be the map resume.json describes.
void load_resumed_map(const ResumeState& resume, const std::filesystem::path& resume_file,
                      map::ElevationMap& storage) {
  try {
    io::load_map_into(resume.map_file, storage);
  } catch (const io::FormatError& e) {
    throw std::invalid_argument("cannot resume: " + std::string(e.what()));
  }
  if (map::content_checksum(storage) != resume.map_checksum ||
      storage.known_cells() != resume.known_cells) {
    throw std::invalid_argument("cannot resume: '" + resume.map_file.string() +
                                "' is not the map '" + resume_file.string() +
                                "' describes (checksum " +
                                report::hex64(map::content_checksum(storage)) + ", expected " +
                                report::hex64(resume.map_checksum) + ")");
  }
}

// The map to out_dir/map.burrow and what a resume needs to out_dir/resume.json, both atomically.
template <class Explorer>
void autosave(const std::filesystem::path& out_dir, const Simulation& sim,
              const MissionLoop<Explorer>& loop, const Explorer& explorer) {
  const MissionConfig& config = sim.config();
  const auto& map_now = explorer.map();
  io::save_map(out_dir / "map.burrow", map_now);
  const auto& s = sim.motion().state();
  const nlohmann::json j = {
      {"version", kResumeVersion},
      {"mission",
       {{"world", config.world},
        {"robot", config.robot},
        {"storage", std::string(map::storage_name(config.storage))},
        {"seed", config.seed},
        {"resolution", config.resolution},
        {"perfect_localization", config.perfect_localization},
        {"drift_seed", drift_seed_of(config)},
        {"drift_scale", config.drift_scale},
        {"max_sim_time_s", config.max_sim_time_s},
        {"control_period_s", config.control_period_s},
        {"fusion_conflict_sigmas", config.fusion_conflict_sigmas},
        {"approach_radius_m", sim.explorer_config().approach_radius_m},
        {"approach_wide_radius_m", sim.explorer_config().approach_wide_radius_m},
        {"frontier_min_cells", sim.explorer_config().terrain.frontier_min_cells},
        {"travel_min_cells", sim.explorer_config().memory.travel_min_cells},
        {"strategy", std::string(explore::strategy_name(config.strategy))},
        {"smooth_paths", smooth_paths_of(config)},
        {"tour_close_looks", sim.explorer_config().tour.close_after_looks},
        {"early_decision_m", sim.explorer_config().early_decision_m}}},
      {"state",
       {{"sim_time_s", loop.t()},
        {"scans", loop.scans()},
        {"next_scan_s", loop.next_scan_s()},
        {"next_coverage_s", loop.next_coverage_s()},
        {"robot", {s.x, s.y, s.yaw}},
        {"distance_m", loop.distance_m()},
        {"localization", sim.localization().save_state()},
        {"max_position_error_m", loop.max_position_error_m()},
        {"observed", loop.observed().to_json()},
        {"efficiency", loop.efficiency().to_json()}}},
      {"map",
       {{"file", "map.burrow"},
        {"known_cells", map_now.known_cells()},
        {"checksum", report::hex64(map::content_checksum(map_now))}}},
      {"explorer", report::explorer_memory_to_json(explorer.core().memory_state())}};
  const std::string text = j.dump(2) + "\n";
  io::write_file_atomically(out_dir / "resume.json", text.data(), text.size(), "autosave");
}

// What a mission's loop ends with, besides the loop's own state.
struct MissionEnd {
  std::string termination = "time_limit";
  std::int64_t blocked_reports = 0;
  std::int64_t autosaves = 0;
};

// The explorer steers until it finds no goal, the robot is stuck, or time is up.
template <class Explorer>
MissionEnd drive_mission(Simulation& sim, Explorer& explorer, MissionLoop<Explorer>& loop,
                         const std::filesystem::path& out_dir, MissionResult& result,
                         const ProgressCallback& progress, const ScanCallback& on_scan) {
  const MissionConfig& config = sim.config();
  const sim::RobotMotion& motion = sim.motion();
  MissionEnd end;
  auto last_autosave = Clock::now();
  double next_blocked_report = config.report_blocked_after_s;
  while (loop.t() < config.max_sim_time_s) {
    if (loop.scan_if_due(on_scan)) {
      if (explorer.finished()) {
        end.termination = "no_reachable_goal";
        break;
      }
      if (config.autosave_period_s > 0.0 &&
          std::chrono::duration<double>(Clock::now() - last_autosave).count() >=
              config.autosave_period_s) {
        autosave(out_dir, sim, loop, explorer);
        ++end.autosaves;
        last_autosave = Clock::now();
      }
    }
    if (loop.sample_if_due() && progress) progress(loop.progress());
    const control::Twist cmd = explorer.command(loop.estimate_planar());
    loop.move(cmd);
    // Blocked while commanded: the explorer marks the spot ahead and replans (the pose it
    // judges is the one it commanded from, before the localization follows this step).
    if (motion.blocked_time_s() == 0.0) {
      next_blocked_report = config.report_blocked_after_s;
    } else if (motion.blocked_time_s() >= next_blocked_report) {
      explorer.report_blocked(loop.estimate_planar(), cmd.linear >= 0.0);
      ++end.blocked_reports;
      next_blocked_report += config.report_blocked_after_s;
    }
    loop.end_tick();
    const auto& s = motion.state();
    const control::Pose2 est = loop.estimate_planar();
    result.trajectory.push_back({loop.t(), s.x, s.y, s.z, s.yaw, loop.estimate().translation().x(),
                                 loop.estimate().translation().y(), est.yaw});
    if (motion.blocked_time_s() > config.stuck_after_s) {
      end.termination = "stuck";
      break;
    }
  }
  loop.sample();
  if (progress) progress(loop.progress());
  return end;
}

// map.npy, map_variance.npy, map.png, map.burrow, trajectory.csv, report.json, report.html.
template <class Explorer>
void write_mission_outputs(const Simulation& sim, const Explorer& explorer,
                           const MissionLoop<Explorer>& loop, const MissionEnd& end,
                           const std::optional<ResumeState>& resume, Clock::time_point wall_start,
                           const std::filesystem::path& out_dir, MissionResult& result) {
  const MissionConfig& config = sim.config();
  const auto& storage = explorer.map();
  report::MapPictureOverlay overlay;
  overlay.trajectory.reserve(result.trajectory.size());
  for (const auto& s : result.trajectory) overlay.trajectory.push_back({s.est_x, s.est_y});
  for (const auto& f : explorer.memory().frontiers()) overlay.frontiers.push_back(f.position);
  for (const auto& g : explorer.goals()) overlay.goals.push_back(g.goal);
  report::write_map_outputs(storage, out_dir, overlay);
  {
    std::ofstream csv(out_dir / "trajectory.csv");
    csv << "t,x,y,z,yaw,est_x,est_y,est_yaw\n";
    for (const auto& s : result.trajectory) {
      csv << s.t << ',' << s.x << ',' << s.y << ',' << s.z << ',' << s.yaw << ',' << s.est_x << ','
          << s.est_y << ',' << s.est_yaw << '\n';
    }
    if (!csv) throw std::runtime_error("cannot write " + (out_dir / "trajectory.csv").string());
  }

  const double r = config.resolution;
  const double cell_area = r * r;
  nlohmann::json& rep = result.report;
  rep["world"] = sim.world().name();
  rep["robot"] = sim.profile().name;
  rep["storage"] = std::string(map::storage_name(config.storage));
  rep["seed"] = config.seed;
  rep["strategy"] = std::string(explore::strategy_name(config.strategy));
  rep["smooth_paths"] = smooth_paths_of(config);
  rep["tour_close_looks"] = sim.explorer_config().tour.close_after_looks;
  rep["early_decision_m"] = sim.explorer_config().early_decision_m;
  rep["sim_time_s"] = loop.t();
  rep["wall_time_s"] = std::chrono::duration<double>(Clock::now() - wall_start).count();
  rep["distance_m"] = loop.distance_m();
  rep["explored_area_m2"] = static_cast<double>(loop.explored_cells()) * cell_area;
  rep["reachable_area_m2"] = sim.truth().reachable_area_m2();
  rep["coverage"] = loop.coverage();
  // The share of the reachable area the sensor measured, placed with the true pose: the
  // coverage without the drift's displacement (observed_area.h). Where it is above `coverage`,
  // the difference is what the drifted map holds in the wrong place.
  rep["observed_coverage"] = loop.observed_coverage();
  rep["localization"] = loop.localization_json();
  {
    // Where the coverage was lost (see missed_regions.h): the largest regions the robot could
    // have reached and the map never saw, and of each what the sensor measured there (explored,
    // but drawn elsewhere by the drift) apart from what it never measured (not explored).
    std::vector<map::CellIndex> missed;
    sim.truth().for_each_reachable([&](map::CellIndex c) {
      if (!storage.is_known(c)) missed.push_back(c);
    });
    rep["missed_area_m2"] = static_cast<double>(missed.size()) * cell_area;
    const map::MapGeometry& geometry = storage.geometry();
    const auto observed = [&](map::CellIndex c) { return loop.observed().contains(c); };
    // Every region (they partition the missed cells), for the total; the report lists ten.
    const std::vector<MissedRegion> all =
        group_missed_cells(std::move(missed), geometry, 0, observed);
    std::int64_t missed_observed = 0;
    for (const MissedRegion& m : all) missed_observed += m.observed_cells;
    rep["missed_observed_area_m2"] = static_cast<double>(missed_observed) * cell_area;
    nlohmann::json regions = nlohmann::json::array();
    for (std::size_t k = 0; k < all.size() && k < 10; ++k) {
      const MissedRegion& m = all[k];
      const map::Point2 lo = geometry.centre_of(m.min), hi = geometry.centre_of(m.max);
      regions.push_back(
          {{"x", m.centroid.x},
           {"y", m.centroid.y},
           {"area_m2", m.area_m2},
           {"observed_area_m2", m.observed_area_m2},
           {"bounds_m", {lo.x - 0.5 * r, lo.y - 0.5 * r, hi.x + 0.5 * r, hi.y + 0.5 * r}}});
    }
    rep["missed_regions"] = regions;
  }
  rep["termination"] = end.termination;
  rep["perfect_localization"] = config.perfect_localization;
  rep["drift"] = drift_json(config);
  rep["scans"] = loop.scans();
  rep["decisions"] = explorer.decision_count();
  rep["goals_by_kind"] = goal_counts_json(explorer.goals());
  rep["blocked_steps"] = loop.blocked_steps();
  rep["blocked_reports"] = end.blocked_reports;
  rep["map"] = report::map_summary_json(storage);
  rep["steps"] = report::step_timings_json(explorer.timings());
  rep["local_budget_hits"] = explorer.local_budget_hits();
  rep["remembered_frontiers"] = explorer.memory().frontiers().size();
  rep["given_up_retries"] = explorer.given_up_retries();
  rep["approach_radius_m"] = sim.explorer_config().approach_radius_m;
  rep["approach_wide_radius_m"] = sim.explorer_config().approach_wide_radius_m;
  rep["frontier_min_cells"] = sim.explorer_config().terrain.frontier_min_cells;
  rep["travel_min_cells"] = sim.explorer_config().memory.travel_min_cells;
  // Counted over the scans this run integrated (a resumed mission counts from its resume).
  rep["fusion"] = {{"conflict_sigmas", config.fusion_conflict_sigmas},
                   {"conflicts", explorer.fusion_conflicts()}};
  nlohmann::json coverage_curve = nlohmann::json::array();
  for (const auto& [t, c] : loop.coverage_curve()) coverage_curve.push_back({t, c});
  rep["coverage_curve"] = coverage_curve;
  nlohmann::json observed_curve = nlohmann::json::array();
  for (const auto& [t, c] : loop.observed_curve()) observed_curve.push_back({t, c});
  rep["observed_coverage_curve"] = observed_curve;
  nlohmann::json distance_curve = nlohmann::json::array();
  for (const auto& [t, d] : loop.distance_curve()) distance_curve.push_back({t, d});
  rep["distance_curve"] = distance_curve;
  rep["efficiency"] = loop.efficiency().report_json(loop.t(), loop.distance_m());
  // Resumed from a file without the crossings: those before the resume are not known.
  rep["efficiency"]["counted_from_s"] = resume && !resume->efficiency_saved ? resume->t : 0.0;
  rep["autosaves"] = end.autosaves;
  // The soak series: memory against known area, and the per-scan latency of each window
  // (integrate + decide, wall ms), so growth and slow-down over a long mission show.
  rep["series_fields"] = {"sim_time_s",     "known_cells",           "map_memory_bytes",
                          "resident_bytes", "step_ms_p99_of_window", "distance_m"};
  nlohmann::json series = nlohmann::json::array();
  for (const SeriesRow& row : loop.series()) {
    series.push_back({row.sim_time_s, row.known_cells, row.map_bytes, row.resident_bytes,
                      row.step_ms_p99, row.distance_m});
  }
  rep["series"] = series;
  // The explorer's memory beyond the map at the end (what an autosave keeps for a resume).
  rep["explorer_memory"] = {{"route_nodes", explorer.route_graph().nodes().size()},
                            {"route_edges", explorer.route_graph().edge_count()},
                            {"remembered_frontiers", explorer.memory().frontiers().size()},
                            {"blocked_marks", explorer.core().blocked_marks().size()},
                            {"closed_frontiers", explorer.core().closed_spots().spots().size()},
                            {"decisions", explorer.decision_count()}};
  if (resume) {
    rep["resumed_from_sim_time_s"] = resume->t;
    // What the resume restored (zeros: a version 1 file, without the explorer's memory).
    const nlohmann::json& m = resume->explorer ? *resume->explorer : nlohmann::json::object();
    auto size_of = [&](const nlohmann::json& j) { return j.is_array() ? j.size() : 0; };
    rep["resumed_explorer_memory"] = {
        {"route_nodes", m.contains("route") ? size_of(m["route"]["nodes"]) : 0},
        {"remembered_frontiers", m.contains("frontiers") ? size_of(m["frontiers"]) : 0},
        {"decisions", m.value("decisions", std::int64_t{0})}};
  }
  const sensor::PoseGuardStats& guard = explorer.pose_guard().stats();
  rep["poses_rejected"] = guard.rejected();
  report::write_report(out_dir, rep);
}

}  // namespace

MissionResult run_mission(const MissionConfig& requested, const std::filesystem::path& out_dir,
                          const ProgressCallback& progress, const ScanCallback& on_scan) {
  MissionConfig config = requested;
  std::optional<ResumeState> resume;
  if (config.resume_from) resume = read_resume(*config.resume_from, config);
  validate(config);
  const auto wall_start = Clock::now();
  std::optional<control::Pose2> place;
  if (resume) place = control::Pose2{resume->x, resume->y, resume->yaw};
  Simulation sim(config, place);
  if (resume) {
    try {
      sim.localization().restore_state(resume->localization);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("cannot resume from '" + config.resume_from->string() +
                                  "': " + e.what());
    }
  }
  const explore::ExplorerConfig& ecfg = sim.explorer_config();

  MissionResult result;
  std::filesystem::create_directories(out_dir);
  map::ElevationMap fresh_map(config.storage, map::MapGeometry(ecfg.terrain.resolution),
                              ecfg.window);
  if (resume) load_resumed_map(*resume, *config.resume_from, fresh_map);
  explore::Explorer explorer(ecfg, std::move(fresh_map));
  if (resume && resume->explorer) {
    try {
      explorer.restore_memory(report::explorer_memory_from_json(*resume->explorer));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("cannot resume from '" + config.resume_from->string() +
                                  "': " + e.what());
    }
  }
  LoopStart start;
  if (resume) {
    start = {resume->t,
             resume->next_scan,
             resume->next_coverage,
             resume->scans,
             resume->distance_m,
             true,
             resume->observed,
             resume->max_position_error_m,
             resume->efficiency};
  }
  MissionLoop<explore::Explorer> loop(sim, explorer, start);
  const MissionEnd end = drive_mission(sim, explorer, loop, out_dir, result, progress, on_scan);
  write_mission_outputs(sim, explorer, loop, end, resume, wall_start, out_dir, result);
  return result;
}

}  // namespace burrow::mission
