// No data lost: a mission killed with SIGKILL after an autosave leaves a map file that loads and
// is the map its resume.json describes, and `burrow explore --resume` continues to the end.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <tuple>
#include <utility>

#include "burrow/io/map_file.h"
#include "burrow/map/checksum.h"
#include "burrow/map/tiled_tree.h"
#include "cli_helpers.h"

namespace burrow::testing {
namespace {

namespace fs = std::filesystem;

std::optional<nlohmann::json> try_read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;  // resume.json is replaced atomically, so this never happens
  }
}

TEST(ResumeCli, KilledMissionsLastAutosaveLoadsMatchesAndResumesToTheEnd) {
  const fs::path dir = fresh_dir("resume_killed");
  const fs::path out = dir / "run";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    ::execl(BURROW_CLI, BURROW_CLI, "explore", "--max-sim-time", "12", "--autosave-period", "0.2",
            "--drift-seed", "5", "--drift-scale", "1.5", "--travel-min-cells", "3", "--strategy",
            "tour", "--out", out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait for an autosave from at least 1 s into the mission, then kill without warning.
  std::optional<nlohmann::json> state;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (std::chrono::steady_clock::now() < give_up) {
    state = try_read_json(out / "resume.json");
    if (state && (*state)["state"]["sim_time_s"].get<double>() >= 1.0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(state) << "no autosave appeared";
  ASSERT_TRUE(WIFSIGNALED(status)) << "the mission ended before it was killed; status " << status;

  // The last autosave (re-read: one may have landed between our read and the kill).
  const nlohmann::json saved = *try_read_json(out / "resume.json");
  const double saved_t = saved["state"]["sim_time_s"].get<double>();
  EXPECT_LT(saved_t, 12.0);
  EXPECT_EQ(saved["mission"]["fusion_conflict_sigmas"].get<double>(), 3.0);
  EXPECT_EQ(saved["mission"]["approach_radius_m"].get<double>(), 2.5);
  EXPECT_EQ(saved["mission"]["approach_wide_radius_m"].get<double>(),
            10.0);  // the explorer's default
  EXPECT_EQ(saved["mission"]["frontier_min_cells"].get<int>(), 1);
  EXPECT_EQ(saved["mission"]["travel_min_cells"].get<int>(), 3);
  EXPECT_EQ(saved["mission"]["drift_seed"].get<std::uint64_t>(), 5u);
  EXPECT_EQ(saved["mission"]["drift_scale"].get<double>(), 1.5);
  EXPECT_EQ(saved["mission"]["strategy"].get<std::string>(), "tour");
  EXPECT_TRUE(saved["mission"]["smooth_paths"].get<bool>());
  // The coverage crossings so far, so that the resumed report's T50 ... T99 count from the start.
  ASSERT_TRUE(saved["state"].contains("efficiency"));
  EXPECT_LE(saved["state"]["efficiency"]["last_t_s"].get<double>(), saved_t);
  map::TiledTree autosaved{map::MapGeometry(saved["mission"]["resolution"].get<double>())};
  ASSERT_NO_THROW(io::load_map_into(out / "map.burrow", autosaved));
  char hex[32];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(map::content_checksum(autosaved)));
  EXPECT_EQ(saved["map"]["checksum"].get<std::string>(), hex);
  EXPECT_EQ(saved["map"]["known_cells"].get<std::size_t>(), autosaved.known_cells());
  EXPECT_GT(autosaved.known_cells(), 1000u);

  // The explorer's memory is in the autosave.
  EXPECT_EQ(saved["version"].get<int>(), 2);
  const nlohmann::json& memory = saved["explorer"];
  const std::size_t saved_nodes = memory["route"]["nodes"].size();
  EXPECT_GE(saved_nodes, 1u);
  EXPECT_GE(memory["decisions"].get<std::int64_t>(), 1);

  const fs::path resumed = dir / "resumed";
  // Autosaving as it goes: its autosaves show what the resumed explorer holds.
  const auto r = run_burrow("explore --resume " + (out / "resume.json").string() +
                            " --autosave-period 0.01 --out " + resumed.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json report = *try_read_json(resumed / "report.json");
  EXPECT_EQ(report["resumed_from_sim_time_s"].get<double>(), saved_t);
  EXPECT_EQ(report["fusion"]["conflict_sigmas"].get<double>(), 3.0);
  EXPECT_EQ(report["drift"]["seed"].get<std::uint64_t>(), 5u);
  EXPECT_EQ(report["drift"]["scale"].get<double>(), 1.5);
  EXPECT_EQ(report["travel_min_cells"].get<int>(), 3);
  EXPECT_EQ(report["strategy"].get<std::string>(), "tour");
  EXPECT_TRUE(report["smooth_paths"].get<bool>());
  EXPECT_EQ(report["efficiency"]["counted_from_s"].get<double>(), 0.0);  // from the start
  // A threshold crossed before the kill keeps the time it was crossed at.
  for (const char* key : {"coverage", "observed_coverage"}) {
    const auto& before = saved["state"]["efficiency"][key]["t50_s"];
    if (!before.is_null()) {
      EXPECT_EQ(report["efficiency"][key]["t50_s"], before) << key;
    }
  }
  EXPECT_GE(report["sim_time_s"].get<double>(), 12.0 - 1e-6);
  EXPECT_EQ(report["termination"].get<std::string>(), "time_limit");
  EXPECT_EQ(report["poses_rejected"].get<std::int64_t>(), 0);
  // The resumed explorer continued the saved memory: its route graph and its decisions start
  // with the saved ones, and it remembers at least the frontiers it was saved with or more.
  EXPECT_EQ(report["resumed_explorer_memory"]["route_nodes"].get<std::size_t>(), saved_nodes);
  EXPECT_EQ(report["resumed_explorer_memory"]["remembered_frontiers"].get<std::size_t>(),
            memory["frontiers"].size());
  const nlohmann::json later = *try_read_json(resumed / "resume.json");
  const nlohmann::json& later_memory = later["explorer"];
  ASSERT_GE(later_memory["route"]["nodes"].size(), saved_nodes);
  for (std::size_t n = 0; n < saved_nodes; ++n) {
    EXPECT_EQ(later_memory["route"]["nodes"][n]["position"],
              memory["route"]["nodes"][n]["position"])
        << n;
  }
  ASSERT_GE(later_memory["goals"].size(), memory["goals"].size());
  for (std::size_t g = 0; g < memory["goals"].size(); ++g) {
    EXPECT_EQ(later_memory["goals"][g], memory["goals"][g]) << g;
  }
  EXPECT_GE(later_memory["decisions"].get<std::int64_t>(), memory["decisions"].get<std::int64_t>());
  EXPECT_GE(report["explorer_memory"]["decisions"].get<std::int64_t>(),
            memory["decisions"].get<std::int64_t>());
  // What the sensor had measured (observed_coverage) went on from the saved set: every saved
  // tile's bits are in the later autosave's tile.
  const nlohmann::json& seen = saved["state"]["observed"];
  ASSERT_GE(seen["tiles"].size(), 1u);
  std::map<std::pair<std::int64_t, std::int64_t>, std::string> later_tiles;
  for (const auto& t : later["state"]["observed"]["tiles"]) {
    later_tiles[{t[0].get<std::int64_t>(), t[1].get<std::int64_t>()}] = t[2].get<std::string>();
  }
  for (const auto& t : seen["tiles"]) {
    const auto it = later_tiles.find({t[0].get<std::int64_t>(), t[1].get<std::int64_t>()});
    ASSERT_NE(it, later_tiles.end());
    const std::string before = t[2].get<std::string>();
    ASSERT_EQ(before.size(), it->second.size());
    for (std::size_t k = 0; k < before.size(); ++k) {
      const unsigned long b = std::stoul(std::string(1, before[k]), nullptr, 16);
      const unsigned long a = std::stoul(std::string(1, it->second[k]), nullptr, 16);
      ASSERT_EQ(b & ~a, 0ul) << k;
    }
  }
  EXPECT_GE(report["localization"]["max_position_error_m"].get<double>(),
            saved["state"]["max_position_error_m"].get<double>());
  EXPECT_GT(report["observed_coverage"].get<double>(), 0.0);
  // Nothing known before the crash is lost: every autosaved cell is in the final map.
  map::TiledTree final_map{map::MapGeometry(saved["mission"]["resolution"].get<double>())};
  io::load_map_into(resumed / "map.burrow", final_map);
  std::size_t lost = 0;
  autosaved.for_each_known([&](map::CellIndex c, const map::Cell&) {
    if (!final_map.is_known(c)) ++lost;
  });
  EXPECT_EQ(lost, 0u);
  EXPECT_GT(final_map.known_cells(), autosaved.known_cells());

  // A version 1 autosave (no explorer memory) still resumes, with an empty memory.
  {
    nlohmann::json v1 = saved;
    v1["version"] = 1;
    v1.erase("explorer");
    v1["mission"].erase("fusion_conflict_sigmas");
    v1["mission"].erase("drift_seed");
    v1["mission"].erase("drift_scale");
    v1["mission"].erase("travel_min_cells");
    v1["state"].erase("observed");
    v1["state"].erase("max_position_error_m");
    v1["state"].erase("efficiency");
    v1["mission"].erase("strategy");
    v1["mission"].erase("smooth_paths");
    v1["mission"].erase("tour_close_looks");
    v1["mission"].erase("early_decision_m");
    v1["map"]["file"] = (out / "map.burrow").string();
    std::ofstream(dir / "v1.json") << v1.dump();
    const auto old = run_burrow("explore --resume " + (dir / "v1.json").string() +
                                " --autosave-period 0 --out " + (dir / "v1").string());
    ASSERT_EQ(old.exit_code, 0) << old.err;
    const nlohmann::json rep = *try_read_json(dir / "v1" / "report.json");
    EXPECT_EQ(rep["resumed_explorer_memory"]["route_nodes"].get<std::size_t>(), 0u);
    // Written before the conflict rule: the mission continues without it.
    EXPECT_EQ(rep["fusion"]["conflict_sigmas"].get<double>(), 0.0);
    // Written before the drift's own seed and scale: the mission's seed and the profile's drift.
    EXPECT_EQ(rep["drift"]["seed"], saved["mission"]["seed"]);
    EXPECT_EQ(rep["drift"]["scale"].get<double>(), 1.0);
    // Written before the travel minimum: every remembered frontier is travelled to.
    EXPECT_EQ(rep["travel_min_cells"].get<int>(), 1);
    // Written before the strategies: the paper's rule and paths; before the crossings were
    // saved: they are counted from the resume.
    EXPECT_EQ(rep["strategy"], "paper");
    EXPECT_FALSE(rep["smooth_paths"].get<bool>());
    EXPECT_EQ(rep["early_decision_m"].get<double>(), 0.0);  // before the option: at the goal
    EXPECT_EQ(rep["efficiency"]["counted_from_s"].get<double>(), saved_t);
  }
  // Damaged strategy fields and crossings are refused, naming the file and the field.
  for (const auto& [name, damage, says] :
       std::vector<std::tuple<std::string, std::function<void(nlohmann::json&)>, std::string>>{
           {"strategy", [](nlohmann::json& j) { j["mission"]["strategy"] = "greedy"; },
            "strategy 'greedy'"},
           {"smooth", [](nlohmann::json& j) { j["mission"]["smooth_paths"] = 3; }, "smooth_paths"},
           {"looks", [](nlohmann::json& j) { j["mission"]["tour_close_looks"] = -2; },
            "tour_close_looks"},
           {"early", [](nlohmann::json& j) { j["mission"]["early_decision_m"] = -1.0; },
            "early_decision_m"},
           {"crossings", [](nlohmann::json& j) { j["state"]["efficiency"]["last_t_s"] = 1e9; },
            "state.efficiency"}}) {
    nlohmann::json broken = saved;
    damage(broken);
    broken["map"]["file"] = (out / "map.burrow").string();
    const fs::path file = dir / ("broken_" + name + ".json");
    std::ofstream(file) << broken.dump();
    const auto bad =
        run_burrow("explore --resume " + file.string() + " --out " + (dir / "bad").string());
    EXPECT_EQ(bad.exit_code, 2) << name << ": " << bad.err;
    EXPECT_NE(bad.err.find(file.filename().string()), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find(says), std::string::npos) << name << ": " << bad.err;
  }
  // An explorer memory no mission can reach (a one-way route link) is refused, naming the file.
  {
    nlohmann::json broken = saved;
    broken["explorer"]["route"]["nodes"][0]["links"] = nlohmann::json::array({0});
    broken["map"]["file"] = (out / "map.burrow").string();
    std::ofstream(dir / "broken.json") << broken.dump();
    const auto bad = run_burrow("explore --resume " + (dir / "broken.json").string() + " --out " +
                                (dir / "bad").string());
    EXPECT_EQ(bad.exit_code, 2) << bad.err;
    EXPECT_NE(bad.err.find("broken.json"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("link"), std::string::npos) << bad.err;
  }

  // A damaged observed set is refused, naming the file and the field.
  {
    nlohmann::json broken = saved;
    broken["state"]["observed"]["tiles"][0][2] = "zz";
    broken["map"]["file"] = (out / "map.burrow").string();
    std::ofstream(dir / "broken_observed.json") << broken.dump();
    const auto bad = run_burrow("explore --resume " + (dir / "broken_observed.json").string() +
                                " --out " + (dir / "bad").string());
    EXPECT_EQ(bad.exit_code, 2) << bad.err;
    EXPECT_NE(bad.err.find("broken_observed.json"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("observed area"), std::string::npos) << bad.err;
  }

  // A damaged autosave is refused with a message naming the file, exit code 2.
  {
    // Flip every bit of one byte (writing a fixed value would leave it as it was, now and then).
    std::fstream f(out / "map.burrow", std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(100);
    const int byte = f.get();
    ASSERT_NE(byte, std::char_traits<char>::eof());
    f.seekp(100);
    f.put(static_cast<char>(~byte));
  }
  auto bad = run_burrow("explore --resume " + (out / "resume.json").string() + " --out " +
                        (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("map.burrow"), std::string::npos) << bad.err;
  {
    std::ofstream f(dir / "garbage.json");
    f << "{\"version\": 1, \"mission\": {}}";
  }
  bad = run_burrow("explore --resume " + (dir / "garbage.json").string() + " --out " +
                   (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("garbage.json"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace burrow::testing
