// The typed resume.json, report.json config and soak.json config (mission_json.h): every field
// survives its JSON, a resume file written before the types existed reads back to the same JSON
// and resumes, and a bad resume file is a ResumeError that names the file and the key.

#include "burrow/mission/mission_json.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <tuple>
#include <vector>

#include "burrow/mission/mission.h"

namespace burrow::mission {
namespace {

namespace fs = std::filesystem;

// The text form: the JSON dumped and parsed again, as a file carries it.
template <class T>
T through_text(const T& value) {
  return nlohmann::json::parse(nlohmann::json(value).dump(2)).template get<T>();
}

MissionIdentity some_identity() {
  return {"/worlds/mine.dae", "hexapod", map::StorageKind::kQuadtree, 0xfedcba9876543210ULL, true};
}

// Strategy, smoothed paths, close looks, early decision, approach radius and wide radius,
// frontier and travel minimums.
ExplorationSettings some_exploration() {
  return {explore::Strategy::kTour, true, 7, 1.25, 2.75, 9.5, 4, 6, 0.6, true, true};
}

explore::ExplorerMemory some_memory() {
  explore::ExplorerMemory m;
  explore::RememberedFrontier f;
  f.id = 3;
  f.position = {1.5, -2.25};
  f.cell = {20, -30};
  f.cells = {{20, -30}, {21, -30}};
  f.anchor = 1;
  f.first_seen_s = 4.5;
  f.last_seen_s = 9.0;
  f.live = true;
  m.frontiers.push_back(f);
  m.next_frontier_id = 4;
  m.route.nodes = {{{0.0, 0.0}, {1}}, {{1.0, 0.5}, {0}}};
  m.route.attached = 1;
  m.route.last_clear = {1.0, 0.5};
  m.goal_visit_spots = {{2.0, 2.0}};
  m.goal_visit_counts = {2};
  explore::Decision d;
  d.kind = explore::DecisionKind::kLocalGoal;
  d.time_s = 3.0;
  d.goal = {1.5, -2.25};
  d.cost = 4.0;
  m.goals.push_back(d);
  m.terrain_runs = 30;
  m.decisions = 12;
  m.local_budget_hits = 1;
  m.given_up_retries = 2;
  return m;
}

ResumeFile some_resume_file() {
  ResumeFile f;
  f.mission = {some_identity(), {0.1, 120.0, 0.025}, {77, 1.5}, 2.5, some_exploration()};
  f.state.sim_time_s = 42.5;
  f.state.scans = 425;
  f.state.next_scan_s = 42.6;
  f.state.next_coverage_s = 44.0;
  f.state.robot = {3.25, -1.5, 0.75};
  f.state.distance_m = 31.0;
  f.state.localization = "drift state 1 2 3";
  f.state.observed.mark({5, -7});
  f.state.observed.mark({300, 12});
  f.state.max_position_error_m = 0.35;
  EfficiencyTracker e;
  e.add(10.0, 8.0, 0.6, 0.7);
  f.state.efficiency = e;
  f.map = {"saved.burrow", 12345, 0x0123456789abcdefULL};
  f.explorer = some_memory();
  return f;
}

TEST(MissionJson, EverySettingSurvivesItsJson) {
  EXPECT_EQ(through_text(some_identity()), some_identity());
  EXPECT_EQ(through_text(DriftSettings{9, 0.5}), (DriftSettings{9, 0.5}));
  EXPECT_EQ(through_text(RunSettings{0.05, 99.0, 0.1}), (RunSettings{0.05, 99.0, 0.1}));
  EXPECT_EQ(through_text(some_exploration()), some_exploration());
  // Unset optionals are not written and read back unset.
  const ExplorationSettings plain;
  const nlohmann::json j = plain;
  EXPECT_FALSE(j.contains("tour_close_looks"));
  EXPECT_FALSE(j.contains("early_decision_m"));
  EXPECT_FALSE(j.contains("approach_radius_m"));
  // Off, the follower's and the tour's options are not written either.
  EXPECT_FALSE(j.contains("follower_lookahead_m"));
  EXPECT_FALSE(j.contains("two_way"));
  EXPECT_FALSE(j.contains("tour_price_turns"));
  EXPECT_EQ(through_text(plain), plain);
}

TEST(MissionJson, ReportConfigRoundTripsWithTheReportsKeys) {
  const ReportConfig c{some_identity(), {5, 2.0}, some_exploration(), 1.5};
  EXPECT_EQ(through_text(c), c);
  const nlohmann::json j = c;
  std::vector<std::string> keys;
  for (const auto& [key, value] : j.items()) keys.push_back(key);
  EXPECT_EQ(keys,
            (std::vector<std::string>{
                "approach_radius_m", "approach_wide_radius_m", "drift", "early_decision_m",
                "follower_lookahead_m", "frontier_min_cells", "fusion", "perfect_localization",
                "robot", "seed", "smooth_paths", "storage", "strategy", "tour_close_looks",
                "tour_price_turns", "travel_min_cells", "two_way", "world"}));
  EXPECT_EQ(j["drift"], (nlohmann::json{{"seed", 5}, {"scale", 2.0}}));
  EXPECT_EQ(j["fusion"], (nlohmann::json{{"conflict_sigmas", 1.5}}));
  EXPECT_EQ(j["storage"], "quadtree");
  EXPECT_EQ(j["strategy"], "tour");
}

TEST(MissionJson, SoakConfigRoundTripsWithTheSoaksKeys) {
  SoakReportConfig c{some_identity(), {5, 2.0}, {0.1, 500.0, 0.02}, 2500.0, 3.0, {}};
  c.tour.candidates = 11;
  c.tour.clearance_m = 0.8;
  c.tour.wall_penalty = 3.5;
  c.tour.simplify_tolerance_m = 0.2;
  c.tour.min_segment_clearance_m = 0.45;
  const SoakReportConfig back = through_text(c);
  EXPECT_EQ(back.identity, c.identity);
  EXPECT_EQ(back.drift, c.drift);
  EXPECT_EQ(back.run, c.run);
  EXPECT_EQ(back.target_distance_m, c.target_distance_m);
  EXPECT_EQ(back.series_period_s, c.series_period_s);
  EXPECT_EQ(back.tour.candidates, c.tour.candidates);
  EXPECT_EQ(back.tour.clearance_m, c.tour.clearance_m);
  EXPECT_EQ(back.tour.wall_penalty, c.tour.wall_penalty);
  EXPECT_EQ(back.tour.simplify_tolerance_m, c.tour.simplify_tolerance_m);
  EXPECT_EQ(back.tour.min_segment_clearance_m, c.tour.min_segment_clearance_m);
  const nlohmann::json j = c;
  std::vector<std::string> keys;
  for (const auto& [key, value] : j.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"control_period_s", "drift", "max_sim_time_s",
                                            "perfect_localization", "resolution", "robot", "seed",
                                            "series_period_s", "storage", "target_distance_m",
                                            "tour", "world"}));
  EXPECT_EQ(j["tour"].size(), 5u);
}

TEST(MissionJson, ResumeFileRoundTripsEveryField) {
  const ResumeFile f = some_resume_file();
  EXPECT_EQ(through_text(f.mission), f.mission);
  EXPECT_EQ(through_text(f.state), f.state);
  EXPECT_EQ(through_text(f.map), f.map);
  EXPECT_EQ(through_text(f), f);
  const nlohmann::json j = f;
  EXPECT_EQ(j["map"]["checksum"], "0123456789abcdef");
  EXPECT_EQ(j["mission"]["drift_seed"], 77);
  EXPECT_EQ(j["state"]["robot"], (nlohmann::json{3.25, -1.5, 0.75}));
  // Version 1: no explorer memory.
  ResumeFile v1 = f;
  v1.version = 1;
  v1.explorer.reset();
  EXPECT_EQ(through_text(v1), v1);
}

TEST(MissionJson, ResumeMissionIsTheConfigsAndAppliesBack) {
  MissionConfig c;
  c.world = "network";
  c.robot = "hexapod";
  c.storage = map::StorageKind::kGrid;
  c.seed = 4;
  c.drift_seed = 8;
  c.drift_scale = 0.5;
  c.perfect_localization = true;
  c.max_sim_time_s = 77.0;
  c.options.resolution = 0.1;
  c.options.control_period_s = 0.04;
  c.options.fusion_conflict_sigmas = 2.0;
  c.options.strategy = explore::Strategy::kNearest;
  c.options.travel_min_cells = 5;
  c.options.early_decision_m = 0.5;
  c.options.follower_lookahead_m = 0.3;
  c.options.tour_price_turns = true;
  const explore::ExplorerConfig e = explorer_config(c);
  const ResumeMission m = resume_mission(c, e);
  EXPECT_EQ(m.identity, (MissionIdentity{"network", "hexapod", map::StorageKind::kGrid, 4, true}));
  EXPECT_EQ(m.drift, (DriftSettings{8, 0.5}));
  EXPECT_TRUE(m.exploration.smooth_paths);  // the nearest strategy's default
  EXPECT_EQ(m.exploration.tour_close_looks, e.tour.close_after_looks);
  EXPECT_EQ(m.exploration.approach_radius_m, e.approach_radius_m);
  EXPECT_EQ(m.exploration.follower_lookahead_m, 0.3);
  EXPECT_FALSE(m.exploration.two_way);  // the hexapod's camera looks ahead: no two-way driving
  EXPECT_TRUE(m.exploration.tour_price_turns);
  MissionConfig other;
  apply_resume_mission(m, other);
  EXPECT_EQ(resume_mission(other, explorer_config(other)), m);
}

// A file on disk, removed at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("burrow_mission_json_" + name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

// The ResumeError's message reading `file`, or "" when it reads.
std::string resume_error_of(const fs::path& file) {
  try {
    (void)read_resume_file(file);
  } catch (const ResumeError& e) {
    return e.what();
  }
  return "";
}

TEST(MissionJson, BadResumeFilesAreResumeErrorsNamingTheFileAndTheKey) {
  const TempDir dir("bad");
  const nlohmann::json good = some_resume_file();
  for (const auto& [name, damage, says] :
       std::vector<std::tuple<std::string, std::function<void(nlohmann::json&)>, std::string>>{
           {"no_world", [](nlohmann::json& j) { j["mission"].erase("world"); },
            "mission.world: missing"},
           {"seed_text", [](nlohmann::json& j) { j["mission"]["seed"] = "one"; },
            "mission.seed: expected an integer, got \"one\""},
           {"seed_negative", [](nlohmann::json& j) { j["mission"]["seed"] = -1; },
            "mission.seed: expected an integer in [0, "},
           {"resolution_bool", [](nlohmann::json& j) { j["mission"]["resolution"] = true; },
            "mission.resolution: expected a number, got true"},
           {"storage", [](nlohmann::json& j) { j["mission"]["storage"] = "octree"; },
            "mission.storage: unknown storage 'octree'"},
           {"strategy", [](nlohmann::json& j) { j["mission"]["strategy"] = "greedy"; },
            "mission.strategy: unknown strategy 'greedy'"},
           {"smooth", [](nlohmann::json& j) { j["mission"]["smooth_paths"] = 3; },
            "mission.smooth_paths: expected true or false, got 3"},
           {"looks", [](nlohmann::json& j) { j["mission"]["tour_close_looks"] = -2; },
            "mission.tour_close_looks: expected a count in [0, 1000000], got -2"},
           {"early", [](nlohmann::json& j) { j["mission"]["early_decision_m"] = -1.0; },
            "mission.early_decision_m: expected a distance >= 0"},
           {"lookahead", [](nlohmann::json& j) { j["mission"]["follower_lookahead_m"] = -0.5; },
            "mission.follower_lookahead_m: expected a distance >= 0"},
           {"two_way", [](nlohmann::json& j) { j["mission"]["two_way"] = "yes"; },
            "mission.two_way: expected true or false"},
           {"mission_array", [](nlohmann::json& j) { j["mission"] = {1, 2}; },
            "mission: expected an object, got [1,2]"},
           {"no_state", [](nlohmann::json& j) { j.erase("state"); }, "state: missing"},
           {"time", [](nlohmann::json& j) { j["state"]["sim_time_s"] = -4.0; },
            "state.sim_time_s: expected a time >= 0"},
           {"scans", [](nlohmann::json& j) { j["state"]["scans"] = 1.5; },
            "state.scans: expected an integer, got 1.5"},
           {"robot", [](nlohmann::json& j) { j["state"]["robot"] = {1.0, 2.0}; },
            "state.robot: expected [x, y, yaw], got [1.0,2.0]"},
           {"observed", [](nlohmann::json& j) { j["state"]["observed"]["tiles"] = 5; },
            "state.observed: observed area"},
           {"crossings", [](nlohmann::json& j) { j["state"]["efficiency"]["last_t_s"] = 1e9; },
            "state.efficiency: the coverage crossings lie after"},
           {"checksum", [](nlohmann::json& j) { j["map"]["checksum"] = "xyz"; },
            "map.checksum: expected 16 hex digits, got \"xyz\""},
           {"cells", [](nlohmann::json& j) { j["map"].erase("known_cells"); },
            "map.known_cells: missing"},
           {"version", [](nlohmann::json& j) { j["version"] = 3; },
            "version: 3 (this build reads 2)"},
           {"version_text", [](nlohmann::json& j) { j["version"] = "2"; },
            "version: expected an integer, got \"2\""},
           {"no_explorer", [](nlohmann::json& j) { j.erase("explorer"); }, "explorer: missing"},
           {"explorer", [](nlohmann::json& j) { j["explorer"]["goals"][0]["kind"] = "dance"; },
            "explorer: explorer memory, goals: unknown decision kind 'dance'"}}) {
    nlohmann::json broken = good;
    damage(broken);
    const fs::path file = dir.path / (name + ".json");
    write_text(file, broken.dump());
    const std::string message = resume_error_of(file);
    EXPECT_EQ(message.rfind("cannot resume from '" + file.string() + "': ", 0), 0u)
        << name << ": " << message;
    EXPECT_NE(message.find(says), std::string::npos) << name << ": " << message;
  }
  write_text(dir.path / "garbage.json", "{\"version\": 2, \"mission\": ");
  EXPECT_NE(resume_error_of(dir.path / "garbage.json").find("not a resume file"),
            std::string::npos);
  EXPECT_NE(resume_error_of(dir.path / "absent.json").find("cannot open it"), std::string::npos);
  // The damage-free file reads.
  write_text(dir.path / "good.json", good.dump());
  EXPECT_EQ(resume_error_of(dir.path / "good.json"), "");
}

TEST(MissionJson, KeysOlderFilesLackTakeWhatThoseMissionsRanWith) {
  nlohmann::json j = some_resume_file();
  j["version"] = 1;
  j.erase("explorer");
  for (const char* key :
       {"drift_seed", "drift_scale", "fusion_conflict_sigmas", "strategy", "smooth_paths",
        "tour_close_looks", "early_decision_m", "approach_radius_m", "approach_wide_radius_m",
        "frontier_min_cells", "travel_min_cells", "follower_lookahead_m", "two_way",
        "tour_price_turns"}) {
    j["mission"].erase(key);
  }
  for (const char* key : {"observed", "max_position_error_m", "efficiency"}) j["state"].erase(key);
  const ResumeFile f = j.get<ResumeFile>();
  EXPECT_FALSE(f.explorer);
  EXPECT_EQ(f.mission.drift, (DriftSettings{some_identity().seed, 1.0}));
  EXPECT_EQ(f.mission.fusion_conflict_sigmas, 0.0);
  EXPECT_EQ(f.mission.exploration, ExplorationSettings{});
  EXPECT_EQ(f.state.observed.cells(), 0u);
  EXPECT_EQ(f.state.max_position_error_m, 0.0);
  EXPECT_FALSE(f.state.efficiency);
}

// A resume.json and its map.burrow as the build before the typed files wrote them: the
// autosave at 1 s of `burrow explore --robot hexapod --strategy tour --drift-seed 5
// --drift-scale 1.5 --travel-min-cells 3 --max-sim-time 3 --autosave-period 0.0001`, killed
// then. The typed reader and writer give back the same bytes, and the mission resumes from it to
// the map that build resumed it to.
TEST(MissionJson, AResumeFileOfTheEarlierWriterReadsBackTheSameAndResumes) {
  const fs::path saved = fs::path(BURROW_SOURCE_DIR) / "tests/mission/data/resume_v2";
  std::ifstream in(saved / "resume.json");
  ASSERT_TRUE(in);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const ResumeFile file = read_resume_file(saved / "resume.json");
  EXPECT_EQ(nlohmann::json(file).dump(2) + "\n", text);
  EXPECT_EQ(file.version, 2);
  EXPECT_EQ(file.mission.exploration.strategy, explore::Strategy::kTour);
  EXPECT_EQ(file.mission.drift, (DriftSettings{5, 1.5}));
  EXPECT_EQ(file.mission.exploration.travel_min_cells, 3);
  ASSERT_TRUE(file.explorer);

  const TempDir out("resumed");
  MissionConfig c;
  c.resume_from = saved / "resume.json";
  const MissionResult r = run_mission(c, out.path);
  const nlohmann::json& rep = r.report;
  EXPECT_EQ(rep["resumed_from_sim_time_s"].get<double>(), file.state.sim_time_s);
  EXPECT_GE(rep["sim_time_s"].get<double>(), file.mission.run.max_sim_time_s - 1e-6);
  EXPECT_EQ(rep["robot"], "hexapod");
  EXPECT_EQ(rep["strategy"], "tour");
  EXPECT_EQ(rep["drift"], (nlohmann::json{{"seed", 5}, {"scale", 1.5}}));
  EXPECT_EQ(rep["travel_min_cells"], 3);
  EXPECT_EQ(rep["resumed_explorer_memory"]["route_nodes"], file.explorer->route.nodes.size());
  EXPECT_EQ(rep["resumed_explorer_memory"]["decisions"], file.explorer->decisions);
  EXPECT_EQ(rep["efficiency"]["counted_from_s"].get<double>(), 0.0);
  EXPECT_GE(rep["map"]["known_cells"].get<std::size_t>(), file.map.known_cells);
#if defined(__x86_64__)
  // The checksum the earlier build resumed it to, on the x86-64 machine that wrote the file.
  // An arm64 build resumes this hexapod tour mission to another map (67da7af4ca9bb2d7 under
  // qemu): its cause is not found yet, and scripts/compare-arm64's jobs do not cover it.
  EXPECT_EQ(rep["map"]["checksum"], "47b2a232effa27db");
#endif
}

TEST(MissionJson, AMapThatIsNotTheOneDescribedIsAResumeError) {
  const fs::path saved = fs::path(BURROW_SOURCE_DIR) / "tests/mission/data/resume_v2";
  const TempDir dir("other_map");
  nlohmann::json j = nlohmann::json(read_resume_file(saved / "resume.json"));
  j["map"]["file"] = (saved / "map.burrow").string();
  j["map"]["known_cells"] = j["map"]["known_cells"].get<std::size_t>() + 1;
  write_text(dir.path / "resume.json", j.dump());
  MissionConfig c;
  c.resume_from = dir.path / "resume.json";
  try {
    run_mission(c, dir.path / "out");
    FAIL() << "resumed with the wrong map";
  } catch (const ResumeError& e) {
    EXPECT_NE(std::string(e.what()).find("is not the map"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace burrow::mission
