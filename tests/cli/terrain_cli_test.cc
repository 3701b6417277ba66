// `burrow costmap` and `burrow plan` run as a user would, on .npy files the tests write; the
// outputs are checked against brute force written here from the contract (issue 3).

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

#include "burrow/io/npy.h"
#include "cli_helpers.h"

namespace burrow::testing {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A 12 x 16 grid at 0.1 m: flat ground, a 1 m block (rows 3-5, cols 8-10), an unknown patch
// (rows 9-11, cols 0-3) and a 0.15 m ramp step that stays under g_max = 0.2.
struct Scene {
  static constexpr int kRows = 12, kCols = 16;
  std::vector<double> h = std::vector<double>(kRows * kCols, 0.0);
  Scene() {
    for (int i = 3; i <= 5; ++i) {
      for (int j = 8; j <= 10; ++j) h[i * kCols + j] = 1.0;
    }
    for (int i = 9; i < 12; ++i) {
      for (int j = 0; j <= 3; ++j) h[i * kCols + j] = kNaN;
    }
    for (int i = 0; i < kRows; ++i) {
      if (!std::isnan(h[i * kCols + 14])) h[i * kCols + 14] = 0.15;
      if (!std::isnan(h[i * kCols + 15])) h[i * kCols + 15] = 0.25;
    }
  }
  bool known(int i, int j) const {
    return i >= 0 && i < kRows && j >= 0 && j < kCols && !std::isnan(h[i * kCols + j]);
  }
};

std::vector<std::uint8_t> brute_traversable(const Scene& s, double gmax) {
  std::vector<std::uint8_t> t(Scene::kRows * Scene::kCols);
  for (int i = 0; i < Scene::kRows; ++i) {
    for (int j = 0; j < Scene::kCols; ++j) {
      if (!s.known(i, j)) {
        t[i * Scene::kCols + j] = 2;
        continue;
      }
      double g = 0;
      const int nb[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& n : nb) {
        if (s.known(n[0], n[1])) {
          const float a = static_cast<float>(s.h[i * Scene::kCols + j]);
          const float b = static_cast<float>(s.h[n[0] * Scene::kCols + n[1]]);
          g = std::max(g, std::abs(double{a} - double{b}));
        }
      }
      t[i * Scene::kCols + j] = g > gmax ? 0 : 1;
    }
  }
  return t;
}

// Brute-force distance (metres) to the nearest untraversable cell, +inf when there is none.
std::vector<double> brute_distance(const std::vector<std::uint8_t>& t, double r) {
  std::vector<double> d(t.size(), std::numeric_limits<double>::infinity());
  for (int a = 0; a < Scene::kRows * Scene::kCols; ++a) {
    for (int b = 0; b < Scene::kRows * Scene::kCols; ++b) {
      if (t[b] != 0) continue;
      const int di = a / Scene::kCols - b / Scene::kCols, dj = a % Scene::kCols - b % Scene::kCols;
      d[a] = std::min(d[a], std::hypot(di * r, dj * r));
    }
  }
  return d;
}

void write_scene(const fs::path& p, const Scene& s, bool as_float32) {
  if (as_float32) {
    std::vector<float> f(s.h.begin(), s.h.end());
    io::write_npy(p, f.data(), Scene::kRows, Scene::kCols);
  } else {
    io::write_npy(p, s.h.data(), Scene::kRows, Scene::kCols);
  }
}

template <class T>
std::vector<T> read_layer(const fs::path& p, io::DType want) {
  const io::NpyArray a = io::read_npy(p);
  EXPECT_EQ(a.dtype, want) << p;
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{Scene::kRows, Scene::kCols})) << p;
  std::vector<T> v(a.size());
  EXPECT_EQ(a.data.size(), v.size() * sizeof(T));
  std::memcpy(v.data(), a.data.data(), std::min(a.data.size(), v.size() * sizeof(T)));
  return v;
}

// A hand-written .npy with any header (for ranks the writer does not produce).
void write_raw_npy(const fs::path& p, const std::string& dict, std::size_t data_bytes) {
  std::string header = dict;
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::ofstream f(p, std::ios::binary);
  f.write("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  const char len_bytes[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
  f.write(len_bytes, 2);
  f << header << std::string(data_bytes, '\0');
}

TEST(CostmapCli, LayersMatchBruteForce) {
  const fs::path dir = fresh_dir("costmap");
  const Scene s;
  write_scene(dir / "e.npy", s, true);
  const auto r = run_burrow("costmap --elevation " + (dir / "e.npy").string() +
                            " --resolution 0.1 --gmax 0.2 --robot-radius 0.2 --cost-weight 2 "
                            "--out " +
                            (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;

  const auto trav = read_layer<std::uint8_t>(dir / "out/traversable.npy", io::DType::kUInt8);
  const auto grown = read_layer<std::uint8_t>(dir / "out/grown.npy", io::DType::kUInt8);
  const auto dist = read_layer<float>(dir / "out/distance.npy", io::DType::kFloat32);
  const auto cost = read_layer<float>(dir / "out/cost.npy", io::DType::kFloat32);
  const auto front = read_layer<std::uint8_t>(dir / "out/frontiers.npy", io::DType::kUInt8);
  const auto want_trav = brute_traversable(s, 0.2);
  EXPECT_EQ(trav, want_trav);
  EXPECT_EQ(trav[3 * Scene::kCols + 9], 0);  // the block's edge and the ground beside it
  EXPECT_EQ(trav[2 * Scene::kCols + 9], 0);
  EXPECT_EQ(trav[4 * Scene::kCols + 9], 1);   // the block's flat top: equation (3) is local
  EXPECT_EQ(trav[0 * Scene::kCols + 15], 1);  // the 0.15 and 0.1 steps are under g_max
  const auto want_dist = brute_distance(want_trav, 0.1);
  for (std::size_t k = 0; k < trav.size(); ++k) {
    const int i = static_cast<int>(k) / Scene::kCols, j = static_cast<int>(k) % Scene::kCols;
    EXPECT_NEAR(dist[k], want_dist[k], 1e-6) << i << "," << j;
    const std::uint8_t g = trav[k] == 2 ? 2 : want_dist[k] <= 0.2 + 1e-9 ? 0 : 1;
    EXPECT_EQ(grown[k], g) << i << "," << j;
    if (g == 1) {
      const double t = std::max(0.0, 1.0 - want_dist[k] / 1.0);
      EXPECT_NEAR(cost[k], 2.0 * t * t, 1e-5) << i << "," << j;
    } else {
      EXPECT_TRUE(std::isnan(cost[k])) << i << "," << j;
    }
    bool f = false;
    if (g == 1) {
      for (const auto& n : {std::pair{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}}) {
        f = f || !s.known(n.first, n.second);  // outside the grid counts as unknown
      }
    }
    EXPECT_EQ(front[k], f ? 1 : 0) << i << "," << j;
  }

  const auto clusters = nlohmann::json::parse(slurp(dir / "out/clusters.json"));
  ASSERT_TRUE(clusters.is_array());
  ASSERT_FALSE(clusters.empty());
  std::set<std::pair<int, int>> seen;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    const auto& cl = clusters[c];
    EXPECT_EQ(cl["id"].get<std::size_t>(), c);
    EXPECT_EQ(cl["size"].get<std::size_t>(), cl["cells"].size());
    EXPECT_LE(cl["cells"].size(), 20u);  // the default cluster size
    std::set<std::pair<int, int>> members;
    for (const auto& x : cl["cells"]) {
      const std::pair<int, int> cell{x[0].get<int>(), x[1].get<int>()};
      EXPECT_TRUE(seen.insert(cell).second) << "cell in two clusters";
      EXPECT_EQ(front[cell.first * Scene::kCols + cell.second], 1);
      members.insert(cell);
    }
    const std::pair<int, int> rep{cl["representative"][0].get<int>(),
                                  cl["representative"][1].get<int>()};
    EXPECT_TRUE(members.count(rep));
    EXPECT_EQ(grown[rep.first * Scene::kCols + rep.second], 1);
  }
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(std::count(front.begin(), front.end(), 1)));
}

TEST(CostmapCli, Float64InputGivesTheSameLayersAndNoObstacleMeansInfiniteDistance) {
  const fs::path dir = fresh_dir("costmap64");
  const Scene s;
  write_scene(dir / "e32.npy", s, true);
  write_scene(dir / "e64.npy", s, false);
  for (const char* name : {"e32", "e64"}) {
    const auto r =
        run_burrow("costmap --elevation " + (dir / (std::string(name) + ".npy")).string() +
                   " --resolution 0.1 --out " + (dir / name).string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  for (const char* layer : {"traversable.npy", "grown.npy", "distance.npy", "cost.npy",
                            "frontiers.npy", "clusters.json"}) {
    EXPECT_EQ(slurp(dir / "e32" / layer), slurp(dir / "e64" / layer)) << layer;
  }
  // Flat ground: no untraversable cell anywhere.
  std::vector<double> flat(Scene::kRows * Scene::kCols, 0.5);
  io::write_npy(dir / "flat.npy", flat.data(), Scene::kRows, Scene::kCols);
  const auto r = run_burrow("costmap --elevation " + (dir / "flat.npy").string() +
                            " --resolution 0.1 --out " + (dir / "flat").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const float d : read_layer<float>(dir / "flat/distance.npy", io::DType::kFloat32)) {
    EXPECT_TRUE(std::isinf(d) && d > 0);
  }
  for (const float c : read_layer<float>(dir / "flat/cost.npy", io::DType::kFloat32)) {
    EXPECT_EQ(c, 0.0f);
  }
}

TEST(PlanCli, FindsTheCheapestPathAndReportsIt) {
  const fs::path dir = fresh_dir("plan");
  const Scene s;
  write_scene(dir / "e.npy", s, true);
  const std::string base = "plan --elevation " + (dir / "e.npy").string() +
                           " --resolution 0.1 --gmax 0.2 --robot-radius 0 --cost-weight 0";
  // Straight along row 0: 7 steps of 0.1 m.
  auto r = run_burrow(base + " --from 0,0 --to 0,7");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["found"].get<bool>());
  EXPECT_NEAR(j["cost"].get<double>(), 0.7, 1e-9);
  EXPECT_NEAR(j["length_m"].get<double>(), 0.7, 1e-9);
  EXPECT_GT(j["expansions"].get<int>(), 0);
  ASSERT_EQ(j["path"].size(), 8u);
  EXPECT_EQ(j["path"][0], nlohmann::json({0, 0}));
  EXPECT_EQ(j["path"][7], nlohmann::json({0, 7}));

  // Across the block: around it, never through a cell that is untraversable by eq. (3).
  r = run_burrow(base + " --from 4,5 --to 4,13");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["found"].get<bool>());
  EXPECT_GT(j["length_m"].get<double>(), 0.8 + 1e-9);
  const auto trav = brute_traversable(s, 0.2);
  for (const auto& c : j["path"]) {
    const int i = c[0], k = c[1];
    EXPECT_EQ(trav[i * Scene::kCols + k], 1) << i << "," << k;
  }

  // A tiny budget: not found, no path, cost null.
  r = run_burrow(base + " --from 4,5 --to 4,13 --max-expansions 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["found"].get<bool>());
  EXPECT_TRUE(j["path"].empty());
  EXPECT_TRUE(j["cost"].is_null());
  EXPECT_EQ(j["expansions"].get<int>(), 3);
}

TEST(TerrainCli, BadInputIsExitCode2WithAMessage) {
  const fs::path dir = fresh_dir("terrain_bad");
  const Scene s;
  write_scene(dir / "e.npy", s, true);
  std::vector<std::uint8_t> bytes(6, 1);
  io::write_npy(dir / "u8.npy", bytes.data(), 2, 3);
  write_raw_npy(dir / "rank1.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (6,), }", 24);
  write_raw_npy(dir / "rank3.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2, 2), }",
                64);
  const std::string e = (dir / "e.npy").string();
  const std::string out = " --out " + (dir / "out").string();
  const std::string plan = "plan --resolution 0.1 --gmax 0.2 --robot-radius 0.2 --elevation ";
  const std::pair<std::string, std::string> cases[] = {
      {"costmap --resolution 0.1 --elevation " + (dir / "u8.npy").string() + out, "dtype"},
      {"costmap --resolution 0.1 --elevation " + (dir / "rank1.npy").string() + out, "rank1"},
      {"costmap --resolution 0.1 --elevation " + (dir / "rank3.npy").string() + out, "rank3"},
      {"costmap --resolution 0.1 --elevation " + (dir / "missing.npy").string() + out, "missing"},
      {"costmap --resolution -1 --elevation " + e + out, "resolution"},
      {"costmap --resolution 0.1 --gmax -1 --elevation " + e + out, "gmax"},
      {plan + (dir / "missing.npy").string() + " --from 0,0 --to 1,1", "plan missing"},
      {plan + (dir / "u8.npy").string() + " --from 0,0 --to 1,1", "plan dtype"},
      {plan + e + " --from 12,0 --to 1,1", "start outside"},
      {plan + e + " --from -1,0 --to 1,1", "start negative"},
      {plan + e + " --from 0,0 --to 0,16", "goal outside"},
      {plan + e + " --from 4,9 --to 1,1", "start untraversable"},
      {plan + e + " --from 4,5 --to 1,1", "start within the robot radius"},
      {plan + e + " --from 10,1 --to 1,1", "start unknown"},
      {plan + e + " --from 0,0 --to 4,9", "goal untraversable"},
      {plan + e + " --from 0:0 --to 1,1", "bad cell syntax"},
      {plan + e + " --from 0,0 --to 1,1,2", "three numbers"},
      {plan + e + " --from 0,0 --to 1,1 --max-expansions -4", "negative budget"},
  };
  for (const auto& [args, what] : cases) {
    const auto r = run_burrow(args);
    EXPECT_EQ(r.exit_code, 2) << what << ": " << r.out << r.err;
    EXPECT_FALSE(r.err.empty()) << what;
    EXPECT_TRUE(r.out.empty()) << what << ": " << r.out;
  }
}

}  // namespace
}  // namespace burrow::testing
