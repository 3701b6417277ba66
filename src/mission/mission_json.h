#pragma once

// What a mission writes and reads back, as types with nlohmann's to_json / from_json: resume.json
// (the autosave's mission, state and map, read by --resume) and the config parts of report.json
// and soak.json. Each key is written by one to_json and read by the from_json beside it; the
// parts the files share are one type each: world, robot, storage, seed and localization mode
// (MissionIdentity: report.json, soak.json, resume.json), the drift (DriftSettings), the grid,
// time limit and control period (RunSettings: soak.json, resume.json), and the strategy and
// its settings as the explorer ran them (ExplorationSettings: report.json, resume.json).
//
// The readers name what is wrong by the key's path (report/json_fields.h: "mission.seed:
// expected an integer in [0, ...], got "a""). Keys a resume file may lack (older builds did not
// write them) take the value the member is initialised with: what those missions ran with.
// The layouts are in docs/reliability.md (resume.json) and docs/exploration.md (report.json).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "burrow/control/pose2.h"
#include "burrow/explore/config.h"
#include "burrow/explore/exploration_core.h"
#include "burrow/map/fusion_defaults.h"
#include "burrow/map/geometry.h"
#include "burrow/map/storage_kind.h"
#include "burrow/mission/efficiency.h"
#include "burrow/mission/mission.h"
#include "burrow/mission/observed_area.h"
#include "burrow/sim/tour.h"

namespace burrow::mission {

class Simulation;

/// 2: the explorer's memory is saved too. Version 1 files are still read.
inline constexpr int kResumeVersion = 2;

/// "world", "robot", "storage", "seed", "perfect_localization".
struct MissionIdentity {
  /// resume.json: the config's (a built-in name or a mesh file's path); the reports: the world's
  /// name.
  std::string world = "demo_tunnel";
  std::string robot = "wheeled";
  map::StorageKind storage = map::StorageKind::kTiled;
  std::uint64_t seed = 1;
  bool perfect_localization = false;
  friend bool operator==(const MissionIdentity&, const MissionIdentity&) = default;
};
void to_json(nlohmann::json& j, const MissionIdentity& v);
void from_json(const nlohmann::json& j, MissionIdentity& v);

/// The localization drift's seed and scale: the "drift" object {"seed", "scale"} of report.json
/// and soak.json (resume.json has them as the mission's "drift_seed" and "drift_scale").
struct DriftSettings {
  std::uint64_t seed = 1;
  double scale = 1.0;
  friend bool operator==(const DriftSettings&, const DriftSettings&) = default;
};
void to_json(nlohmann::json& j, const DriftSettings& v);
void from_json(const nlohmann::json& j, DriftSettings& v);

/// "resolution", "max_sim_time_s", "control_period_s".
struct RunSettings {
  double resolution = map::kDefaultResolution;
  double max_sim_time_s = 3600.0;
  double control_period_s = 0.05;
  friend bool operator==(const RunSettings&, const RunSettings&) = default;
};
void to_json(nlohmann::json& j, const RunSettings& v);
void from_json(const nlohmann::json& j, RunSettings& v);

/// How the explorer chose and drove, as it ran (its defaults resolved): "strategy",
/// "smooth_paths", "tour_close_looks", "early_decision_m", "approach_radius_m",
/// "approach_wide_radius_m", "frontier_min_cells", "travel_min_cells", and when on
/// "follower_lookahead_m", "two_way", "tour_price_turns". An unset optional is not
/// written, and an absent key reads as unset (the explorer's default then); the other members'
/// initial values are what a file without the key means: how missions ran before it was written.
struct ExplorationSettings {
  explore::Strategy strategy = explore::Strategy::kPaper;  ///< before the strategies: the paper's
  bool smooth_paths = false;               ///< before smoothed paths: the paper's follower
  std::optional<int> tour_close_looks;     ///< a count in [0, 1000000]
  std::optional<double> early_decision_m;  ///< finite, >= 0; before the option: at the goal
  std::optional<double> approach_radius_m;
  double approach_wide_radius_m = 0.0;  ///< before the wide approach: none
  int frontier_min_cells = 1;           ///< before the minimum: every group
  int travel_min_cells = 1;             ///< before the minimum: every remembered frontier
  double follower_lookahead_m = 0.0;    ///< finite, >= 0; before pursuit: the waypoint law
  bool two_way = false;                 ///< before two-way driving: forward only
  bool tour_price_turns = false;        ///< before turn pricing: distance alone
  friend bool operator==(const ExplorationSettings&, const ExplorationSettings&) = default;
};
void to_json(nlohmann::json& j, const ExplorationSettings& v);
void from_json(const nlohmann::json& j, ExplorationSettings& v);

/// The settings a mission ran with (config and explorer configuration): the exploration
/// settings resolved, every optional set.
ExplorationSettings exploration_settings(const MissionConfig& config,
                                         const explore::ExplorerConfig& explorer);

/// The config part of report.json: the identity's and the exploration settings' keys, "drift",
/// and "fusion": {"conflict_sigmas"} (the mission adds the count of conflicts to that object).
struct ReportConfig {
  MissionIdentity identity;
  DriftSettings drift;
  ExplorationSettings exploration;
  double fusion_conflict_sigmas = map::kDefaultConflictSigmas;
  friend bool operator==(const ReportConfig&, const ReportConfig&) = default;
};
void to_json(nlohmann::json& j, const ReportConfig& v);
void from_json(const nlohmann::json& j, ReportConfig& v);

/// The ReportConfig of a mission: the world's and the profile's names, the rest from the config
/// and the explorer configuration the simulation runs with.
ReportConfig report_config(const Simulation& sim);

/// soak.json's "config": the identity's and the run settings' keys, "drift",
/// "target_distance_m", "series_period_s" and "tour" {"candidates", "clearance_m",
/// "wall_penalty", "simplify_tolerance_m", "min_segment_clearance_m"} (the tour's seed is not
/// written: the soak derives it from the mission's).
struct SoakReportConfig {
  MissionIdentity identity;
  DriftSettings drift;
  RunSettings run;
  double target_distance_m = 0.0;
  double series_period_s = 0.0;
  sim::TourConfig tour;
};
void to_json(nlohmann::json& j, const SoakReportConfig& v);
void from_json(const nlohmann::json& j, SoakReportConfig& v);

/// The SoakReportConfig of a soak over `target_distance_m` with this tour.
SoakReportConfig soak_report_config(const Simulation& sim, double target_distance_m,
                                    const sim::TourConfig& tour);

/// resume.json's "mission": what a resumed mission runs with in place of its own config (the
/// identity's, the run settings' and the exploration settings' keys, "drift_seed",
/// "drift_scale", "fusion_conflict_sigmas").
struct ResumeMission {
  MissionIdentity identity;
  RunSettings run;
  DriftSettings drift;                  ///< a file without them: the mission's seed and scale 1
  double fusion_conflict_sigmas = 0.0;  ///< a file without it: 0, the paper's update
  ExplorationSettings exploration;
  friend bool operator==(const ResumeMission&, const ResumeMission&) = default;
};
void to_json(nlohmann::json& j, const ResumeMission& v);
void from_json(const nlohmann::json& j, ResumeMission& v);

/// What an autosave of a mission with this config and explorer configuration records.
ResumeMission resume_mission(const MissionConfig& config, const explore::ExplorerConfig& explorer);
/// Replaces the mission's identity and settings in `config` with the saved ones.
void apply_resume_mission(const ResumeMission& saved, MissionConfig& config);

/// resume.json's "state": "sim_time_s", "scans", "next_scan_s", "next_coverage_s", "robot" [x,
/// y, yaw] (the true pose), "distance_m", "localization", "observed", "max_position_error_m",
/// "efficiency".
struct ResumeState {
  double sim_time_s = 0.0;  ///< finite, >= 0
  std::int64_t scans = 0;   ///< >= 0
  double next_scan_s = 0.0;
  double next_coverage_s = 0.0;
  control::Pose2 robot;
  double distance_m = 0.0;
  std::string localization;  ///< sim::DriftingLocalization::save_state()
  ObservedArea observed;     ///< a file without it: empty
  double max_position_error_m = 0.0;
  /// The coverage crossings so far (no later than the time and distance above). A file without
  /// them: the crossings before the resume are not known.
  std::optional<EfficiencyTracker> efficiency;
  friend bool operator==(const ResumeState&, const ResumeState&) = default;
};
void to_json(nlohmann::json& j, const ResumeState& v);
void from_json(const nlohmann::json& j, ResumeState& v);

/// resume.json's "map": "file" (beside resume.json), "known_cells", "checksum"
/// (map::content_checksum, 16 hex digits) of the map the file must hold.
struct ResumeMap {
  std::string file = "map.burrow";
  std::size_t known_cells = 0;
  std::uint64_t checksum = 0;
  friend bool operator==(const ResumeMap&, const ResumeMap&) = default;
};
void to_json(nlohmann::json& j, const ResumeMap& v);
void from_json(const nlohmann::json& j, ResumeMap& v);

/// resume.json: "version", "mission", "state", "map" and (version 2) "explorer", the explorer's
/// memory (report/explorer_memory_json.h).
struct ResumeFile {
  int version = kResumeVersion;  ///< 1 or 2
  ResumeMission mission;
  ResumeState state;
  ResumeMap map;
  std::optional<explore::ExplorerMemory> explorer;  ///< required by version 2, absent in 1
  friend bool operator==(const ResumeFile&, const ResumeFile&) = default;
};
void to_json(nlohmann::json& j, const ResumeFile& v);
void from_json(const nlohmann::json& j, ResumeFile& v);

/// Reads a resume.json. Throws ResumeError "cannot resume from '<path>': <why>", the why naming
/// the key, for a file that cannot be opened, is not JSON, or holds a field that is missing, of
/// the wrong type or out of range.
ResumeFile read_resume_file(const std::filesystem::path& path);

}  // namespace burrow::mission
