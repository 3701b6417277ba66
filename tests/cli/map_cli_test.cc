// `burrow map`, `burrow info` and `burrow export` as a user runs them: a map built offline from
// a hand-made cloud (checked cell by cell against a brute-force reference), the real recordings
// (3DMatch depth frames, the OctoMap laser scan), and the exit code 2 of every user mistake.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "burrow/io/npy.h"
#include "burrow/io/png_image.h"
#include "cli_helpers.h"

namespace burrow::testing {
namespace {

using ::testing::HasSubstr;

constexpr double kResolution = 0.075;
// The hand-made scene: a flat floor at map height 0 seen from a sensor at (1, 2, 0.5), as two
// clouds (the second from (1.5, 2, 0.5)), points every 1/16 m (exact in binary) within 2 m.
struct FloorScene {
  std::filesystem::path dir;
  std::set<std::pair<int, int>> cells;  // brute force: the cell of every point in the map frame
};

FloorScene make_floor_scene(const std::string& name) {
  FloorScene s;
  s.dir = fresh_dir(name);
  std::filesystem::create_directories(s.dir / "clouds");
  const double sensor_x[2] = {1.0, 1.5};
  for (int f = 0; f < 2; ++f) {
    std::ofstream out(s.dir / "clouds" / ("scan" + std::to_string(f) + ".xyz"));
    out << "# x y z, sensor frame\n";
    for (int a = -32; a <= 32; ++a) {
      for (int b = -32; b <= 32; ++b) {
        const double x = a / 16.0, y = b / 16.0;
        out << x << ' ' << y << " -0.5\n";
        s.cells.insert({static_cast<int>(std::floor((sensor_x[f] + x) / kResolution)),
                        static_cast<int>(std::floor((2.0 + y) / kResolution))});
      }
    }
  }
  std::ofstream poses(s.dir / "poses.txt");
  poses << "# file x y z qx qy qz qw\nscan0.xyz 1 2 0.5 0 0 0 1\nscan1.xyz 1.5 2 0.5 0 0 0 1\n";
  return s;
}

std::string map_args(const FloorScene& s, const std::string& out) {
  return "map --clouds " + (s.dir / "clouds").string() + " --poses " +
         (s.dir / "poses.txt").string() + " --out " + out;
}

TEST(MapCli, CloudsGiveTheBruteForceCellsOnEveryStorage) {
  const FloorScene scene = make_floor_scene("map_floor");
  std::string checksum;
  for (const char* storage : {"tiled", "grid", "quadtree", "cached_quadtree"}) {
    const auto out = scene.dir / (std::string("out_") + storage);
    const auto r = run_burrow(map_args(scene, out.string()) + " --storage " + storage);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("2 clouds read, 0 skipped"));
    for (const char* f :
         {"map.burrow", "map.npy", "map_variance.npy", "map.png", "report.json", "report.html"}) {
      EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
    }
    const auto rep = read_json(out / "report.json");
    EXPECT_EQ(rep["clouds_read"], 2);
    EXPECT_EQ(rep["clouds_skipped"], 0);
    EXPECT_EQ(rep["points"]["read"], 2 * 65 * 65);
    EXPECT_EQ(rep["points"]["used"], 2 * 65 * 65);  // all in range, on the floor
    EXPECT_EQ(rep["map"]["known_cells"], scene.cells.size()) << storage;
    EXPECT_EQ(rep["storage"], storage);
    // The page is a mapping report: the source and what was read, not an empty mission's.
    const std::string page = slurp(out / "report.html");
    EXPECT_THAT(page, HasSubstr("mapping report"));
    EXPECT_THAT(page, HasSubstr("id=\"points\""));
    EXPECT_THAT(page, ::testing::Not(HasSubstr("unnamed world")));
    for (const char* step : {"read", "insert", "window_update", "traversability"}) {
      EXPECT_EQ(rep["steps"][step]["count"], 2) << step;
    }
    // The fusion's conflict rule is on, as in a mission; a flat floor never conflicts.
    EXPECT_EQ(rep["fusion"]["conflict_sigmas"].get<double>(), 3.0);
    EXPECT_EQ(rep["fusion"]["conflicts"], 0);
    if (checksum.empty()) checksum = rep["map"]["checksum"];
    EXPECT_EQ(rep["map"]["checksum"], checksum) << storage;
  }
  {
    const auto out = scene.dir / "out_plain";
    const auto r = run_burrow(map_args(scene, out.string()) + " --fusion-conflict-sigmas 0");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto rep = read_json(out / "report.json");
    EXPECT_EQ(rep["fusion"]["conflict_sigmas"].get<double>(), 0.0);
    EXPECT_EQ(rep["map"]["checksum"], checksum);
  }

  // The saved map, as `info` sees it.
  const auto map_file = scene.dir / "out_tiled" / "map.burrow";
  const auto info = run_burrow("info --json " + map_file.string());
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["known_cells"], scene.cells.size());
  EXPECT_EQ(j["checksum_ok"], true);
  EXPECT_EQ(j["content_checksum"], checksum);
  EXPECT_EQ(j["version"], 1);
  EXPECT_DOUBLE_EQ(j["resolution_m"].get<double>(), kResolution);
  EXPECT_EQ(j["height_range_m"][0], 0.0);
  EXPECT_EQ(j["height_range_m"][1], 0.0);
  EXPECT_EQ(j["bounds_cells"]["min_i"], scene.cells.begin()->first);
  EXPECT_EQ(j["bounds_cells"]["max_i"], scene.cells.rbegin()->first + 1);
  int min_j = 1 << 30, max_j = -(1 << 30);
  for (const auto& c : scene.cells) {
    min_j = std::min(min_j, c.second);
    max_j = std::max(max_j, c.second);
  }
  EXPECT_EQ(j["bounds_cells"]["min_j"], min_j);
  EXPECT_EQ(j["bounds_cells"]["max_j"], max_j + 1);
  const auto text = run_burrow("info " + map_file.string());
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("known cells   " + std::to_string(scene.cells.size())));
  EXPECT_THAT(text.out, HasSubstr("ok"));

  // `export`: the whole map, cell by cell, and a region.
  const auto npy = scene.dir / "all.npy";
  const auto e = run_burrow("export " + map_file.string() + " --npy " + npy.string() + " --png " +
                            (scene.dir / "all.png").string());
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const io::Grid2D h = io::read_npy_grid(npy);
  ASSERT_EQ(h.rows,
            static_cast<std::size_t>(scene.cells.rbegin()->first + 1 - scene.cells.begin()->first));
  ASSERT_EQ(h.cols, static_cast<std::size_t>(max_j + 1 - min_j));
  std::size_t known = 0;
  for (std::size_t r = 0; r < h.rows; ++r) {
    for (std::size_t c = 0; c < h.cols; ++c) {
      const double v = h.values[r * h.cols + c];
      const bool expected = scene.cells.count({scene.cells.begin()->first + static_cast<int>(r),
                                               min_j + static_cast<int>(c)}) > 0;
      ASSERT_EQ(!std::isnan(v), expected) << r << " " << c;
      if (expected) {
        ++known;
        ASSERT_EQ(v, 0.0);
      }
    }
  }
  EXPECT_EQ(known, scene.cells.size());
  EXPECT_TRUE(std::filesystem::exists(scene.dir / "all_variance.npy"));
  const io::RgbImage png = io::read_png_rgb(scene.dir / "all.png");
  EXPECT_EQ(static_cast<std::size_t>(png.width()), h.rows);   // x to the right
  EXPECT_EQ(static_cast<std::size_t>(png.height()), h.cols);  // y up
  // Region [0, 1] x [0, 1] m: cells 0 .. 13 on both axes (1 / 0.075 = 13.3).
  const auto region = scene.dir / "region.npy";
  const auto er =
      run_burrow("export " + map_file.string() + " --npy " + region.string() + " --region 0 0 1 1");
  ASSERT_EQ(er.exit_code, 0) << er.err;
  const io::Grid2D rh = io::read_npy_grid(region);
  EXPECT_EQ(rh.rows, 14u);
  EXPECT_EQ(rh.cols, 14u);
  for (int i = 0; i < 14; ++i) {
    for (int jj = 0; jj < 14; ++jj) {
      EXPECT_EQ(!std::isnan(rh.values[static_cast<std::size_t>(i * 14 + jj)]),
                scene.cells.count({i, jj}) > 0);
    }
  }
}

TEST(MapCli, BadFramesStopTheRunOrAreSkipped) {
  const FloorScene scene = make_floor_scene("map_bad");
  std::ofstream(scene.dir / "clouds" / "scan1.xyz") << "1 2 3\n4 5\n";
  const auto out = scene.dir / "out";
  const auto r = run_burrow(map_args(scene, out.string()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("scan1.xyz: line 2: 2 values"));
  const auto s = run_burrow(map_args(scene, out.string()) + " --skip-bad");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_THAT(s.err, HasSubstr("skipped frame 1"));
  const auto rep = read_json(out / "report.json");
  EXPECT_EQ(rep["clouds_read"], 1);
  EXPECT_EQ(rep["clouds_skipped"], 1);
  EXPECT_THAT(rep["skipped"][0]["error"].get<std::string>(), HasSubstr("scan1.xyz"));
}

TEST(MapCli, UserMistakesExitWithCode2) {
  const FloorScene scene = make_floor_scene("map_mistakes");
  const std::string clouds = (scene.dir / "clouds").string();
  const std::string poses = (scene.dir / "poses.txt").string();
  const std::string out = (scene.dir / "out").string();
  struct Case {
    std::string args, message;
  };
  std::ofstream(scene.dir / "bad_poses.txt") << "scan0.xyz 1 2 0.5 0 0 0 0\n";
  const std::vector<Case> cases{
      {"map --out " + out, "give exactly one source"},
      {"map --clouds " + clouds + " --out " + out, "--clouds needs --poses"},
      {"map --clouds " + clouds + " --poses " + poses + " --depth " + clouds, "exactly one source"},
      {"map --clouds " + clouds + " --poses " + (scene.dir / "none.txt").string(), "cannot open"},
      {"map --clouds " + clouds + " --poses " + (scene.dir / "bad_poses.txt").string(),
       "bad_poses.txt: line 1: the quaternion"},
      {"map --clouds " + clouds + " --poses " + poses + " --up sideways", "--up must be"},
      {"map --clouds " + clouds + " --poses " + poses + " --storage octree", "unknown storage"},
      {"map --clouds " + clouds + " --poses " + poses + " --fusion-conflict-sigmas -2",
       "fusion-conflict-sigmas"},
      {"map --depth " + clouds, "no camera-intrinsics.txt"},
      {"map --depth " + (scene.dir / "nowhere").string(), "not a folder"},
      {"info " + (scene.dir / "none.burrow").string(), "no such file"},
      {"info " + poses, "poses.txt"},
      {"export " + poses + " --npy x.npy", "poses.txt"},
      {"export " + (scene.dir / "none.burrow").string() + " --npy x.npy", "no such file"},
      {"map --bag " + poses + " --clouds " + clouds, "exactly one source"},
      // Not a bag (with ROS: the bag reader names the file; without: the build says so).
      {"map --bag " + poses, "bag"},
  };
  for (const auto& c : cases) {
    const auto r = run_burrow(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
  }

  // A saved map to misuse `export` on, and a damaged copy for `info`.
  ASSERT_EQ(run_burrow(map_args(scene, out)).exit_code, 0);
  const std::string map_file = out + "/map.burrow";
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"export " + map_file, "give --npy"},
           {"export " + map_file + " --npy x.npy --region 1 0 0 1", "X0 < X1"},
           {"export " + map_file + " --npy x.npy --region 0 0 nan 1", "finite"},
           {"export " + map_file + " --npy x.npy --region 0 0 1e12 1e12", "region"}}) {
    const auto r = run_burrow(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(message)) << args;
  }
  std::string bytes = slurp(map_file);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x40);
  const auto damaged = scene.dir / "damaged.burrow";
  std::ofstream(damaged, std::ios::binary) << bytes;
  const auto r = run_burrow("info " + damaged.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("checksum mismatch"));
}

// The real 3DMatch frames (world y up): the same map on every storage.
TEST(MapCli, Real3DMatchDepthFrames) {
  const std::string dir = std::string(BURROW_SHARED_DIR) + "/data/rgbd-3dmatch";
  if (!std::filesystem::exists(dir + "/camera-intrinsics.txt")) {
    GTEST_SKIP() << dir << " absent (shared data)";
  }
  const auto base = fresh_dir("map_3dmatch");
  std::string checksum;
  for (const char* storage : {"tiled", "quadtree"}) {
    const auto out = base / storage;
    const auto r = run_burrow("map --depth " + dir + " --up +y --storage " + storage + " --out " +
                              out.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto rep = read_json(out / "report.json");
    EXPECT_EQ(rep["clouds_read"], 5);
    EXPECT_EQ(rep["robot"], "hexapod");
    EXPECT_EQ(rep["noise"], "rgbd");
    EXPECT_GT(rep["points"]["used"].get<std::size_t>(), 640u * 480u);
    EXPECT_GT(rep["map"]["known_cells"].get<std::size_t>(), 1000u);
    if (checksum.empty()) checksum = rep["map"]["checksum"];
    EXPECT_EQ(rep["map"]["checksum"], checksum);
  }
}

// The OctoMap laser scan, sensor at the origin.
TEST(MapCli, OctomapScan) {
  const char* archive = "/usr/share/doc/liboctomap-dev/examples/data/scan.dat.bz2";
  if (!std::filesystem::exists(archive)) GTEST_SKIP() << archive << " absent (liboctomap-dev)";
  const auto dir = fresh_dir("map_octomap");
  std::filesystem::create_directories(dir / "clouds");
  ASSERT_EQ(std::system(("bzip2 -dc " + std::string(archive) + " > " +
                         (dir / "clouds" / "scan.dat").string())
                            .c_str()),
            0);
  std::ofstream(dir / "poses.txt") << "scan.dat 0 0 0 0 0 0 1\n";
  const auto r = run_burrow("map --clouds " + (dir / "clouds").string() + " --poses " +
                            (dir / "poses.txt").string() + " --out " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rep = read_json(dir / "out" / "report.json");
  EXPECT_EQ(rep["clouds_read"], 1);
  EXPECT_EQ(rep["points"]["read"], 88206);
  EXPECT_GT(rep["map"]["known_cells"].get<std::size_t>(), 1000u);
}

}  // namespace
}  // namespace burrow::testing
