#include "burrow/mission/mission_json.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "burrow/mission/simulation.h"
#include "burrow/report/explorer_memory_json.h"
#include "burrow/report/json_fields.h"
#include "burrow/report/outputs.h"

namespace burrow::mission {

void to_json(nlohmann::json& j, const MissionIdentity& v) {
  j = {{"world", v.world},
       {"robot", v.robot},
       {"storage", std::string(map::storage_name(v.storage))},
       {"seed", v.seed},
       {"perfect_localization", v.perfect_localization}};
}

void from_json(const nlohmann::json& j, MissionIdentity& v) {
  v.world = report::field<std::string>(j, "world");
  v.robot = report::field<std::string>(j, "robot");
  v.storage = report::parse_field(j, "storage", [](const nlohmann::json& s) {
    return map::parse_storage_kind(report::scalar_value<std::string>(s));
  });
  v.seed = report::field<std::uint64_t>(j, "seed");
  v.perfect_localization = report::field<bool>(j, "perfect_localization");
}

void to_json(nlohmann::json& j, const DriftSettings& v) {
  j = {{"seed", v.seed}, {"scale", v.scale}};
}

void from_json(const nlohmann::json& j, DriftSettings& v) {
  v.seed = report::field<std::uint64_t>(j, "seed");
  v.scale = report::field<double>(j, "scale");
}

void to_json(nlohmann::json& j, const RunSettings& v) {
  j = {{"resolution", v.resolution},
       {"max_sim_time_s", v.max_sim_time_s},
       {"control_period_s", v.control_period_s}};
}

void from_json(const nlohmann::json& j, RunSettings& v) {
  v.resolution = report::field<double>(j, "resolution");
  v.max_sim_time_s = report::field<double>(j, "max_sim_time_s");
  v.control_period_s = report::field<double>(j, "control_period_s");
}

void to_json(nlohmann::json& j, const ExplorationSettings& v) {
  j = {{"strategy", std::string(explore::strategy_name(v.strategy))},
       {"smooth_paths", v.smooth_paths},
       {"approach_wide_radius_m", v.approach_wide_radius_m},
       {"frontier_min_cells", v.frontier_min_cells},
       {"travel_min_cells", v.travel_min_cells}};
  // Written only when on, so that the files of missions without them stay as they were.
  if (v.follower_lookahead_m > 0.0) j["follower_lookahead_m"] = v.follower_lookahead_m;
  if (v.two_way) j["two_way"] = true;
  if (v.tour_price_turns) j["tour_price_turns"] = true;
  report::set_optional(j, "tour_close_looks", v.tour_close_looks);
  report::set_optional(j, "early_decision_m", v.early_decision_m);
  report::set_optional(j, "approach_radius_m", v.approach_radius_m);
}

void from_json(const nlohmann::json& j, ExplorationSettings& v) {
  const ExplorationSettings absent;
  v.strategy = absent.strategy;
  if (const auto name = report::optional_field<std::string>(j, "strategy")) {
    const std::optional<explore::Strategy> parsed = explore::parse_strategy(*name);
    if (!parsed) throw report::FieldError("strategy", "unknown strategy '" + *name + "'");
    v.strategy = *parsed;
  }
  v.smooth_paths = report::field_or(j, "smooth_paths", absent.smooth_paths);
  v.tour_close_looks = report::optional_field<int>(j, "tour_close_looks");
  if (v.tour_close_looks && (*v.tour_close_looks < 0 || *v.tour_close_looks > 1000000)) {
    throw report::FieldError("tour_close_looks", report::expected_but_got("a count in [0, 1000000]",
                                                                          j["tour_close_looks"]));
  }
  v.early_decision_m = report::optional_field<double>(j, "early_decision_m");
  if (v.early_decision_m && !(std::isfinite(*v.early_decision_m) && *v.early_decision_m >= 0.0)) {
    throw report::FieldError("early_decision_m",
                             report::expected_but_got("a distance >= 0", j["early_decision_m"]));
  }
  v.approach_radius_m = report::optional_field<double>(j, "approach_radius_m");
  v.approach_wide_radius_m =
      report::field_or(j, "approach_wide_radius_m", absent.approach_wide_radius_m);
  v.frontier_min_cells = report::field_or(j, "frontier_min_cells", absent.frontier_min_cells);
  v.travel_min_cells = report::field_or(j, "travel_min_cells", absent.travel_min_cells);
  v.follower_lookahead_m = report::field_or(j, "follower_lookahead_m", absent.follower_lookahead_m);
  if (!(std::isfinite(v.follower_lookahead_m) && v.follower_lookahead_m >= 0.0)) {
    throw report::FieldError(
        "follower_lookahead_m",
        report::expected_but_got("a distance >= 0", j["follower_lookahead_m"]));
  }
  v.two_way = report::field_or(j, "two_way", absent.two_way);
  v.tour_price_turns = report::field_or(j, "tour_price_turns", absent.tour_price_turns);
}

ExplorationSettings exploration_settings(const MissionConfig& c, const explore::ExplorerConfig& e) {
  ExplorationSettings s;
  s.strategy = c.options.strategy;
  s.smooth_paths = robot::smooth_paths_of(c.options);
  s.tour_close_looks = e.tour.close_after_looks;
  s.early_decision_m = e.early_decision_m;
  s.approach_radius_m = e.approach_radius_m;
  s.approach_wide_radius_m = e.approach_wide_radius_m;
  s.frontier_min_cells = e.terrain.frontier_min_cells;
  s.travel_min_cells = e.memory.travel_min_cells;
  s.follower_lookahead_m = e.follower.lookahead_m;
  s.two_way = e.follower.two_way;
  s.tour_price_turns = e.tour.price_turns;
  return s;
}

namespace {

MissionIdentity identity_of(const MissionConfig& c) {
  return {c.world, c.robot, c.storage, c.seed, c.perfect_localization};
}

// The same, named as the simulation names its world and robot (reports).
MissionIdentity simulated_identity(const Simulation& sim) {
  MissionIdentity id = identity_of(sim.config());
  id.world = sim.world().name();
  id.robot = sim.profile().name;
  return id;
}

DriftSettings drift_of(const MissionConfig& c) {
  return {drift_seed_of(c), c.drift_scale};
}

RunSettings run_settings_of(const MissionConfig& c) {
  return {c.options.resolution, c.max_sim_time_s, c.options.control_period_s};
}

// An object holding the keys of every part.
template <class... Parts>
nlohmann::json merged(const Parts&... parts) {
  nlohmann::json j = nlohmann::json::object();
  (j.update(nlohmann::json(parts)), ...);
  return j;
}

nlohmann::json tour_settings_json(const sim::TourConfig& t) {
  return {{"candidates", t.candidates},
          {"clearance_m", t.clearance_m},
          {"wall_penalty", t.wall_penalty},
          {"simplify_tolerance_m", t.simplify_tolerance_m},
          {"min_segment_clearance_m", t.min_segment_clearance_m}};
}

sim::TourConfig tour_settings_from_json(const nlohmann::json& j) {
  sim::TourConfig t;
  t.candidates = report::field<int>(j, "candidates");
  t.clearance_m = report::field<double>(j, "clearance_m");
  t.wall_penalty = report::field<double>(j, "wall_penalty");
  t.simplify_tolerance_m = report::field<double>(j, "simplify_tolerance_m");
  t.min_segment_clearance_m = report::field<double>(j, "min_segment_clearance_m");
  return t;
}

}  // namespace

void to_json(nlohmann::json& j, const ReportConfig& v) {
  j = merged(v.identity, v.exploration);
  j["drift"] = v.drift;
  j["fusion"] = {{"conflict_sigmas", v.fusion_conflict_sigmas}};
}

void from_json(const nlohmann::json& j, ReportConfig& v) {
  v.identity = j.get<MissionIdentity>();
  v.exploration = j.get<ExplorationSettings>();
  v.drift = report::field<DriftSettings>(j, "drift");
  v.fusion_conflict_sigmas = report::parse_field(j, "fusion", [](const nlohmann::json& f) {
    return report::field<double>(f, "conflict_sigmas");
  });
}

ReportConfig report_config(const Simulation& sim) {
  const MissionConfig& c = sim.config();
  return {simulated_identity(sim), drift_of(c), exploration_settings(c, sim.explorer_config()),
          c.options.fusion_conflict_sigmas};
}

void to_json(nlohmann::json& j, const SoakReportConfig& v) {
  j = merged(v.identity, v.run);
  j["drift"] = v.drift;
  j["target_distance_m"] = v.target_distance_m;
  j["series_period_s"] = v.series_period_s;
  j["tour"] = tour_settings_json(v.tour);
}

void from_json(const nlohmann::json& j, SoakReportConfig& v) {
  v.identity = j.get<MissionIdentity>();
  v.run = j.get<RunSettings>();
  v.drift = report::field<DriftSettings>(j, "drift");
  v.target_distance_m = report::field<double>(j, "target_distance_m");
  v.series_period_s = report::field<double>(j, "series_period_s");
  v.tour = report::parse_field(j, "tour", tour_settings_from_json);
}

SoakReportConfig soak_report_config(const Simulation& sim, double target_distance_m,
                                    const sim::TourConfig& tour) {
  const MissionConfig& c = sim.config();
  return {simulated_identity(sim), drift_of(c),         run_settings_of(c),
          target_distance_m,       c.coverage_period_s, tour};
}

void to_json(nlohmann::json& j, const ResumeMission& v) {
  j = merged(v.identity, v.run, v.exploration);
  j["drift_seed"] = v.drift.seed;
  j["drift_scale"] = v.drift.scale;
  j["fusion_conflict_sigmas"] = v.fusion_conflict_sigmas;
}

void from_json(const nlohmann::json& j, ResumeMission& v) {
  const ResumeMission absent;
  v.identity = j.get<MissionIdentity>();
  v.run = j.get<RunSettings>();
  v.exploration = j.get<ExplorationSettings>();
  // Written since the drift's own seed and scale; older files come from missions with the
  // mission's seed and the profile's drift.
  v.drift.seed = report::field_or(j, "drift_seed", v.identity.seed);
  v.drift.scale = report::field_or(j, "drift_scale", absent.drift.scale);
  v.fusion_conflict_sigmas =
      report::field_or(j, "fusion_conflict_sigmas", absent.fusion_conflict_sigmas);
}

ResumeMission resume_mission(const MissionConfig& c, const explore::ExplorerConfig& e) {
  return {identity_of(c), run_settings_of(c), drift_of(c), c.options.fusion_conflict_sigmas,
          exploration_settings(c, e)};
}

void apply_resume_mission(const ResumeMission& m, MissionConfig& c) {
  c.world = m.identity.world;
  c.robot = m.identity.robot;
  c.storage = m.identity.storage;
  c.seed = m.identity.seed;
  c.perfect_localization = m.identity.perfect_localization;
  c.max_sim_time_s = m.run.max_sim_time_s;
  c.drift_seed = m.drift.seed;
  c.drift_scale = m.drift.scale;
  robot::ExplorerOptions& o = c.options;
  o.resolution = m.run.resolution;
  o.control_period_s = m.run.control_period_s;
  o.fusion_conflict_sigmas = m.fusion_conflict_sigmas;
  const ExplorationSettings& x = m.exploration;
  o.strategy = x.strategy;
  o.smooth_paths = x.smooth_paths;
  o.tour_close_looks = x.tour_close_looks;
  o.early_decision_m = x.early_decision_m;
  o.approach_radius_m = x.approach_radius_m;
  o.approach_wide_radius_m = x.approach_wide_radius_m;
  o.frontier_min_cells = x.frontier_min_cells;
  o.travel_min_cells = x.travel_min_cells;
  o.follower_lookahead_m = x.follower_lookahead_m;
  o.two_way = x.two_way;
  o.tour_price_turns = x.tour_price_turns;
}

void to_json(nlohmann::json& j, const ResumeState& v) {
  j = {{"sim_time_s", v.sim_time_s},
       {"scans", v.scans},
       {"next_scan_s", v.next_scan_s},
       {"next_coverage_s", v.next_coverage_s},
       {"robot", {v.robot.x, v.robot.y, v.robot.yaw}},
       {"distance_m", v.distance_m},
       {"localization", v.localization},
       {"max_position_error_m", v.max_position_error_m},
       {"observed", v.observed.to_json()}};
  if (v.efficiency) j["efficiency"] = v.efficiency->to_json();
}

void from_json(const nlohmann::json& j, ResumeState& v) {
  v.sim_time_s = report::field<double>(j, "sim_time_s");
  if (!(std::isfinite(v.sim_time_s) && v.sim_time_s >= 0.0)) {
    throw report::FieldError("sim_time_s",
                             report::expected_but_got("a time >= 0", j["sim_time_s"]));
  }
  v.scans = report::field<std::int64_t>(j, "scans");
  if (v.scans < 0)
    throw report::FieldError("scans", report::expected_but_got("a count >= 0", j["scans"]));
  v.next_scan_s = report::field<double>(j, "next_scan_s");
  v.next_coverage_s = report::field<double>(j, "next_coverage_s");
  v.robot = report::parse_field(j, "robot", [](const nlohmann::json& r) {
    if (!r.is_array() || r.size() != 3) {
      throw std::invalid_argument(report::expected_but_got("[x, y, yaw]", r));
    }
    return control::Pose2{report::scalar_value<double>(r[0]), report::scalar_value<double>(r[1]),
                          report::scalar_value<double>(r[2])};
  });
  v.distance_m = report::field<double>(j, "distance_m");
  v.localization = report::field<std::string>(j, "localization");
  // Written since observed_coverage; older files resume with an empty set and 0.
  v.observed = {};
  if (j.contains("observed"))
    v.observed = report::parse_field(j, "observed", ObservedArea::from_json);
  v.max_position_error_m = report::field_or(j, "max_position_error_m", 0.0);
  // Written since the efficiency measures; older files resume without the crossings before.
  v.efficiency.reset();
  if (j.contains("efficiency")) {
    v.efficiency = report::parse_field(j, "efficiency", EfficiencyTracker::from_json);
    if (v.efficiency->last_t_s() > v.sim_time_s || v.efficiency->last_distance_m() > v.distance_m) {
      throw report::FieldError("efficiency",
                               "the coverage crossings lie after the saved time or distance");
    }
  }
}

void to_json(nlohmann::json& j, const ResumeMap& v) {
  j = {{"file", v.file}, {"known_cells", v.known_cells}, {"checksum", report::hex64(v.checksum)}};
}

void from_json(const nlohmann::json& j, ResumeMap& v) {
  v.file = report::field<std::string>(j, "file");
  v.known_cells = report::field<std::size_t>(j, "known_cells");
  v.checksum = report::parse_field(j, "checksum", [](const nlohmann::json& c) {
    const std::optional<std::uint64_t> parsed =
        report::parse_hex64(report::scalar_value<std::string>(c));
    if (!parsed) throw std::invalid_argument(report::expected_but_got("16 hex digits", c));
    return *parsed;
  });
}

void to_json(nlohmann::json& j, const ResumeFile& v) {
  j = {{"version", v.version}, {"mission", v.mission}, {"state", v.state}, {"map", v.map}};
  if (v.explorer) j["explorer"] = report::explorer_memory_to_json(*v.explorer);
}

void from_json(const nlohmann::json& j, ResumeFile& v) {
  v.version = report::field<int>(j, "version");
  if (v.version != kResumeVersion && v.version != 1) {
    throw report::FieldError("version", j["version"].dump() + " (this build reads " +
                                            std::to_string(kResumeVersion) + ")");
  }
  v.mission = report::field<ResumeMission>(j, "mission");
  v.state = report::field<ResumeState>(j, "state");
  v.map = report::field<ResumeMap>(j, "map");
  v.explorer.reset();
  if (v.version >= 2)
    v.explorer = report::parse_field(j, "explorer", report::explorer_memory_from_json);
}

ResumeFile read_resume_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ResumeError::in(path, "cannot open it");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw ResumeError::in(path, std::string("not a resume file: ") + e.what());
  }
  try {
    return j.get<ResumeFile>();
  } catch (const std::invalid_argument& e) {
    throw ResumeError::in(path, e.what());
  } catch (const nlohmann::json::exception& e) {
    throw ResumeError::in(path, std::string("not a resume file: ") + e.what());
  }
}

}  // namespace burrow::mission
