// The programs under examples/, run as a user runs them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <utility>

#include "cli_helpers.h"
#include "io/map_file.h"
#include "map/tiled_tree.h"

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

}  // namespace
}  // namespace burrow::testing
