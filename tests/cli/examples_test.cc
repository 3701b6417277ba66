// The programs under examples/, run as a user runs them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "burrow/io/map_file.h"
#include "burrow/map/tiled_tree.h"
#include "cli_helpers.h"

namespace burrow::testing {
namespace {

using ::testing::HasSubstr;

TEST(Examples, MapCloudsMapsEveryPointsCellAndSavesTheMap) {
  // A flat floor 0.5 m below a level sensor at (1, 2, 0.5), points every 1/16 m within 1.5 m
  // (inside the default noise model's range): the map's known cells are the points' cells.
  const auto dir = fresh_dir("example_map_clouds");
  std::filesystem::create_directories(dir / "clouds");
  std::set<std::pair<int, int>> cells;
  {
    std::ofstream out(dir / "clouds" / "scan0.xyz");
    for (int a = -24; a <= 24; ++a) {
      for (int b = -24; b <= 24; ++b) {
        const double x = a / 16.0, y = b / 16.0;
        out << x << ' ' << y << " -0.5\n";
        cells.insert({static_cast<int>(std::floor((1.0 + x) / 0.075)),
                      static_cast<int>(std::floor((2.0 + y) / 0.075))});
      }
    }
    std::ofstream poses(dir / "poses.txt");
    poses << "scan0.xyz 1 2 0.5 0 0 0 1\n";
  }
  const auto file = dir / "map.burrow";
  const CommandResult r =
      run_command(std::string(BURROW_EXAMPLE_MAP_CLOUDS) + " " + (dir / "clouds").string() + " " +
                  (dir / "poses.txt").string() + " " + file.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr(std::to_string(cells.size()) + " known cells"));
  map::TiledTree loaded;
  io::load_map_into(file, loaded);
  ASSERT_EQ(loaded.known_cells(), cells.size());
  for (const auto& [i, j] : cells) {
    const auto c = loaded.find({i, j});
    ASSERT_TRUE(c.has_value()) << i << " " << j;
    EXPECT_NEAR(c->height, 0.0, 1e-6);
  }
  // A user's mistake is an error message and exit code 1, not a crash.
  const CommandResult bad =
      run_command(std::string(BURROW_EXAMPLE_MAP_CLOUDS) + " " + dir.string() + " " +
                  (dir / "none.txt").string() + " " + file.string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("map_clouds:"));
}

// A flat floor of 53 x 40 cells (about 4 m x 3 m at 7.5 cm), with a wall across it at x = 2 m
// when `wall`, saved as a map file.
std::filesystem::path floor_map(const std::filesystem::path& dir, bool wall) {
  map::TiledTree t;
  for (int i = 0; i < 53; ++i) {
    for (int j = 0; j < 40; ++j) {
      const bool in_wall = wall && (i == 26 || i == 27);
      t.set({i, j}, map::Cell{in_wall ? 1.0f : 0.0f, 1e-4f});
    }
  }
  const auto file = dir / (wall ? "wall.burrow" : "floor.burrow");
  io::save_map(file, t);
  return file;
}

// Along a row of an open floor the A* path is the straight line: 40 cells, 3.00 m.
TEST(Examples, PlanPathFindsTheStraightLineOnAnOpenFloorAndNoneThroughAWall) {
  const auto dir = fresh_dir("example_plan_path");
  const std::string program = BURROW_EXAMPLE_PLAN_PATH;
  const CommandResult r =
      run_command(program + " " + floor_map(dir, false).string() + " 0.5 1.5 3.5 1.5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("path of 41 cells, 3.00 m"));
  const CommandResult blocked =
      run_command(program + " " + floor_map(dir, true).string() + " 0.5 1.5 3.5 1.5");
  EXPECT_EQ(blocked.exit_code, 1);
  EXPECT_THAT(blocked.out, HasSubstr("no path"));
  const CommandResult bad =
      run_command(program + " " + (dir / "none.burrow").string() + " 0 0 1 1");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("plan_path:"));
}

// The mission run from code is the CLI's: same map checksum for the same config.
TEST(Examples, SmallMissionFromCodeGivesTheCLIsMission) {
  const auto dir = fresh_dir("example_small_mission");
  const CommandResult r =
      run_command(std::string(BURROW_EXAMPLE_SMALL_MISSION) + " " + (dir / "lib").string() + " 30");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CommandResult cli =
      run_burrow("explore --strategy tour --max-sim-time 30 --out " + (dir / "cli").string());
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  const auto lib = nlohmann::json::parse(slurp(dir / "lib" / "report.json"));
  const auto cli_report = nlohmann::json::parse(slurp(dir / "cli" / "report.json"));
  EXPECT_EQ(lib["map"]["checksum"], cli_report["map"]["checksum"]);
  EXPECT_EQ(lib["distance_m"], cli_report["distance_m"]);
  EXPECT_THAT(r.out, HasSubstr("map checksum " + lib["map"]["checksum"].get<std::string>()));
}

}  // namespace
}  // namespace burrow::testing
