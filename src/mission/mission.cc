#include "burrow/mission/mission.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include "burrow/explore/explorer.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/map_file.h"
#include "burrow/map/checksum.h"
#include "burrow/mission/efficiency.h"
#include "burrow/mission/goal_counts.h"
#include "burrow/mission/missed_regions.h"
#include "burrow/mission/mission_json.h"
#include "burrow/mission/mission_loop.h"
#include "burrow/mission/observed_area.h"
#include "burrow/mission/simulation.h"
#include "burrow/report/outputs.h"
#include "burrow/robot/explorer_config.h"
#include "burrow/robot/robot_profile.h"
#include "burrow/sim/sim_sensors.h"

namespace burrow::mission {

explore::ExplorerConfig explorer_config(const MissionConfig& c, const robot::RobotProfile& p) {
  return robot::explorer_config(p, c.options);
}

ResumeError ResumeError::in(const std::filesystem::path& file, const std::string& why) {
  return ResumeError("cannot resume from '" + file.string() + "': " + why);
}

void validate(const MissionConfig& c) {
  const robot::ExplorerOptions& o = c.options;
  if (!(c.max_sim_time_s > 0.0) || !std::isfinite(c.max_sim_time_s)) {
    throw std::invalid_argument("max sim time must be a positive number of seconds");
  }
  if (!(o.control_period_s > 0.0 && o.control_period_s <= 0.5)) {
    throw std::invalid_argument("control period must be in (0, 0.5] s");
  }
  if (!(c.coverage_period_s > 0.0)) throw std::invalid_argument("coverage period must be > 0");
  if (!(c.report_blocked_after_s > 0.0)) {
    throw std::invalid_argument("report-blocked period must be > 0");
  }
  if (o.g_max && !(*o.g_max > 0.0)) throw std::invalid_argument("g_max must be > 0");
  if (o.waypoint_pass_radius_m &&
      !(std::isfinite(*o.waypoint_pass_radius_m) && *o.waypoint_pass_radius_m >= 0.0)) {
    throw std::invalid_argument("waypoint pass radius must be >= 0");
  }
  if (o.robot_radius && !(*o.robot_radius >= 0.0)) {
    throw std::invalid_argument("robot radius must be >= 0");
  }
  if (!(c.autosave_period_s >= 0.0 && std::isfinite(c.autosave_period_s))) {
    throw std::invalid_argument("autosave period must be >= 0 s");
  }
  if (o.approach_radius_m && !(std::isfinite(*o.approach_radius_m) && *o.approach_radius_m > 0.0)) {
    throw std::invalid_argument("approach radius must be > 0");
  }
  if (o.approach_wide_radius_m &&
      !(std::isfinite(*o.approach_wide_radius_m) && *o.approach_wide_radius_m >= 0.0)) {
    throw std::invalid_argument("approach wide radius must be >= 0");
  }
  if (o.frontier_min_cells && *o.frontier_min_cells < 1) {
    throw std::invalid_argument("frontier min cells must be at least 1");
  }
  if (o.strategy != explore::Strategy::kPaper && !o.global_memory) {
    throw std::invalid_argument(
        "the " + std::string(explore::strategy_name(o.strategy)) +
        " strategy needs the global memory: without it (--local-only) only the paper's runs");
  }
  if (o.tour_close_looks && *o.tour_close_looks < 0) {
    throw std::invalid_argument("tour close looks must be >= 0");
  }
  if (o.early_decision_m && !(std::isfinite(*o.early_decision_m) && *o.early_decision_m >= 0.0)) {
    throw std::invalid_argument("early decision distance must be a finite number >= 0");
  }
  if (o.travel_min_cells && *o.travel_min_cells < 1) {
    throw std::invalid_argument("travel min cells must be at least 1");
  }
  if (!(std::isfinite(c.drift_scale) && c.drift_scale >= 0.0)) {
    throw std::invalid_argument("drift scale must be a finite number >= 0");
  }
  if (!(std::isfinite(o.fusion_conflict_sigmas) && o.fusion_conflict_sigmas >= 0.0)) {
    throw std::invalid_argument("fusion conflict sigmas must be a finite number >= 0");
  }
}

explore::ExplorerConfig explorer_config(const MissionConfig& config) {
  return explorer_config(config, mission_profile(config));
}

namespace {

using Clock = std::chrono::steady_clock;

// A resumed mission's map (the file beside resume.json): validated completely (identity, size,
// checksum, every tile) before the storage is touched; then it must be the map resume.json
// describes.
void load_resumed_map(const ResumeFile& resume, const std::filesystem::path& resume_file,
                      map::ElevationMap& storage) {
  const std::filesystem::path map_file = resume_file.parent_path() / resume.map.file;
  try {
    io::load_map_into(map_file, storage);
  } catch (const io::FormatError& e) {
    throw ResumeError("cannot resume: " + std::string(e.what()));
  }
  if (map::content_checksum(storage) != resume.map.checksum ||
      storage.known_cells() != resume.map.known_cells) {
    throw ResumeError("cannot resume: '" + map_file.string() + "' is not the map '" +
                      resume_file.string() + "' describes (checksum " +
                      report::hex64(map::content_checksum(storage)) + ", expected " +
                      report::hex64(resume.map.checksum) + ")");
  }
}

// The map to out_dir/map.burrow and what a resume needs to out_dir/resume.json, both atomically.
template <class Explorer>
void autosave(const std::filesystem::path& out_dir, const Simulation& sim,
              const MissionLoop<Explorer>& loop, const Explorer& explorer) {
  const auto& map_now = explorer.map();
  io::save_map(out_dir / "map.burrow", map_now);
  const auto& s = sim.motion().state();
  ResumeFile file;
  file.mission = resume_mission(sim.config(), sim.explorer_config());
  file.state = {loop.t(),
                loop.scans(),
                loop.next_scan_s(),
                loop.next_coverage_s(),
                {s.x, s.y, s.yaw},
                loop.distance_m(),
                sim.localization().save_state(),
                loop.observed(),
                loop.max_position_error_m(),
                loop.efficiency()};
  file.map = {"map.burrow", map_now.known_cells(), map::content_checksum(map_now)};
  file.explorer = explorer.core().memory_state();
  const std::string text = nlohmann::json(file).dump(2) + "\n";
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
                           const std::optional<ResumeFile>& resume, Clock::time_point wall_start,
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
  {
    // Every goal the explorer chose, in order: where the robot was sent and why.
    std::ofstream csv(out_dir / "goals.csv");
    csv << "t,kind,goal_x,goal_y,cost,frontier_id,kept_path,trigger\n";
    for (const explore::Decision& g : explorer.goals()) {
      csv << g.time_s << ',' << explore::decision_name(g.kind) << ',' << g.goal.x << ',' << g.goal.y
          << ',' << g.cost << ',' << g.frontier_id << ',' << (g.kept_path ? 1 : 0) << ','
          << explore::trigger_name(g.trigger) << '\n';
    }
    if (!csv) throw std::runtime_error("cannot write " + (out_dir / "goals.csv").string());
  }

  const double r = config.options.resolution;
  const double cell_area = r * r;
  nlohmann::json& rep = result.report;
  // The mission's identity and settings (mission_json.h), then what it did.
  rep = report_config(sim);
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
  // Counted over the scans this run integrated (a resumed mission counts from its resume).
  rep["fusion"]["conflicts"] = explorer.fusion_conflicts();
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
  rep["efficiency"]["counted_from_s"] =
      resume && !resume->state.efficiency ? resume->state.sim_time_s : 0.0;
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
    rep["resumed_from_sim_time_s"] = resume->state.sim_time_s;
    // What the resume restored (zeros: a version 1 file, without the explorer's memory).
    const explore::ExplorerMemory m = resume->explorer.value_or(explore::ExplorerMemory{});
    rep["resumed_explorer_memory"] = {{"route_nodes", m.route.nodes.size()},
                                      {"remembered_frontiers", m.frontiers.size()},
                                      {"decisions", m.decisions}};
  }
  const sensor::PoseGuardStats& guard = explorer.pose_guard().stats();
  rep["poses_rejected"] = guard.rejected();
  report::write_report(out_dir, rep);
}

}  // namespace

MissionResult run_mission(const MissionConfig& requested, const std::filesystem::path& out_dir,
                          const ProgressCallback& progress, const ScanCallback& on_scan) {
  MissionConfig config = requested;
  std::optional<ResumeFile> resume;
  if (config.resume_from) {
    resume = read_resume_file(*config.resume_from);
    apply_resume_mission(resume->mission, config);
  }
  validate(config);
  const auto wall_start = Clock::now();
  std::optional<control::Pose2> place;
  if (resume) place = resume->state.robot;
  Simulation sim(config, place);
  if (resume) {
    try {
      sim.localization().restore_state(resume->state.localization);
    } catch (const std::invalid_argument& e) {
      throw ResumeError::in(*config.resume_from, e.what());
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
      explorer.restore_memory(*resume->explorer);
    } catch (const std::invalid_argument& e) {
      throw ResumeError::in(*config.resume_from, e.what());
    }
  }
  LoopStart start;
  if (resume) {
    const ResumeState& st = resume->state;
    start = {st.sim_time_s, st.next_scan_s,          st.next_coverage_s,
             st.scans,      st.distance_m,           true,
             st.observed,   st.max_position_error_m, st.efficiency.value_or(EfficiencyTracker{})};
  }
  MissionLoop<explore::Explorer> loop(sim, explorer, start);
  const MissionEnd end = drive_mission(sim, explorer, loop, out_dir, result, progress, on_scan);
  write_mission_outputs(sim, explorer, loop, end, resume, wall_start, out_dir, result);
  return result;
}

}  // namespace burrow::mission
