// No data lost: a mission killed with SIGKILL after an autosave leaves a map file that loads and
// is the map its resume.json describes, and `burrow explore --resume` continues to the end.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "cli_helpers.h"
#include "io/map_file.h"
#include "map/checksum.h"
#include "map/tiled_tree.h"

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
            "--out", out.c_str(), static_cast<char*>(nullptr));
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
  map::TiledTree autosaved{map::MapGeometry(saved["mission"]["resolution"].get<double>())};
  ASSERT_NO_THROW(io::load_map_into(out / "map.burrow", autosaved));
  char hex[32];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(map::content_checksum(autosaved)));
  EXPECT_EQ(saved["map"]["checksum"].get<std::string>(), hex);
  EXPECT_EQ(saved["map"]["known_cells"].get<std::size_t>(), autosaved.known_cells());
  EXPECT_GT(autosaved.known_cells(), 1000u);

  const fs::path resumed = dir / "resumed";
  const auto r = run_burrow("explore --resume " + (out / "resume.json").string() +
                            " --autosave-period 0 --out " + resumed.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json report = *try_read_json(resumed / "report.json");
  EXPECT_EQ(report["resumed_from_sim_time_s"].get<double>(), saved_t);
  EXPECT_GE(report["sim_time_s"].get<double>(), 12.0 - 1e-6);
  EXPECT_EQ(report["termination"].get<std::string>(), "time_limit");
  EXPECT_EQ(report["poses_rejected"].get<std::int64_t>(), 0);
  // Nothing known before the crash is lost: every autosaved cell is in the final map.
  map::TiledTree final_map{map::MapGeometry(saved["mission"]["resolution"].get<double>())};
  io::load_map_into(resumed / "map.burrow", final_map);
  std::size_t lost = 0;
  autosaved.for_each_known([&](map::CellIndex c, const map::Cell&) {
    if (!final_map.is_known(c)) ++lost;
  });
  EXPECT_EQ(lost, 0u);
  EXPECT_GT(final_map.known_cells(), autosaved.known_cells());

  // A damaged autosave is refused with a message naming the file, exit code 2.
  {
    std::fstream f(out / "map.burrow", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x5a');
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
