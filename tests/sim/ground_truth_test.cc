#include "burrow/sim/ground_truth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <vector>

#include "burrow/sim/builtin_worlds.h"
#include "burrow/sim/mesh_loader.h"

namespace burrow::sim {
namespace {

using map::CellIndex;

struct Box {
  Eigen::Vector3f lo, hi;
};

void add_box(TriangleMesh& m, const Box& b, bool inward) {
  const auto base = static_cast<int>(m.vertices.size());
  for (int k = 0; k < 8; ++k) {
    m.vertices.emplace_back((k & 1) ? b.hi.x() : b.lo.x(), (k & 2) ? b.hi.y() : b.lo.y(),
                            (k & 4) ? b.hi.z() : b.lo.z());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    if (inward) {
      m.triangles.emplace_back(base + q[0], base + q[2], base + q[1]);
      m.triangles.emplace_back(base + q[0], base + q[3], base + q[2]);
    } else {
      m.triangles.emplace_back(base + q[0], base + q[1], base + q[2]);
      m.triangles.emplace_back(base + q[0], base + q[2], base + q[3]);
    }
  }
}

bool inside(const Box& b, double x, double y) {
  return x > b.lo.x() && x < b.hi.x() && y > b.lo.y() && y < b.hi.y();
}

// The hand-made world, every edge on the 0.1 m cell grid: a room 6 m x 4 m x 2.5 m with
//   a low dais (0.05 m: a step the robot climbs), a platform (0.3 m: a step it does not),
//   a crate (0.5 m, an obstacle), a table top 0.3-0.4 m over the floor (too low to pass under),
//   a mezzanine 1.2-1.3 m over the floor (high enough; its top is never floor),
// and a second room nearby that nothing connects to.
constexpr double kRes = 0.1;
const Box kRoom{{0, 0, 0}, {6, 4, 2.5f}};
const Box kDais{{0.5f, 2.5f, 0}, {2.0f, 3.5f, 0.05f}};
const Box kPlatform{{4.0f, 2.5f, 0}, {5.5f, 3.5f, 0.3f}};
const Box kCrate{{2.5f, 0.8f, 0}, {3.1f, 1.6f, 0.5f}};
const Box kTable{{4.2f, 0.5f, 0.3f}, {5.0f, 1.2f, 0.4f}};
const Box kMezzanine{{0.5f, 0.4f, 1.2f}, {1.8f, 1.4f, 1.3f}};
const Box kOtherRoom{{7, 0, 0}, {9, 3, 2.5f}};

World hand_made_world(double start_x = 1.0, double start_y = 2.0) {
  TriangleMesh m;
  add_box(m, kRoom, true);
  for (const Box& b : {kDais, kPlatform, kCrate, kTable, kMezzanine}) add_box(m, b, false);
  add_box(m, kOtherRoom, true);
  return World("room", std::move(m), StartPose{start_x, start_y, 0.0, std::nullopt});
}

// Reference, brute force over a dense raster of the analytic world: the floor height of each
// cell centre (NaN where the robot cannot stand: outside the room, in the crate, under the
// table, on the platform, which no climbable step leads to), equation (3) with walls as
// infinitely high neighbours, growing by checking every untraversable cell, and a flood fill.
struct Reference {
  int ni = 0, nj = 0;  // cells over [-1, 10) x [-1, 5)
  int i0 = -10, j0 = -10;
  std::vector<double> h;
  std::vector<char> reachable;
  std::int64_t count = 0;

  int at(int i, int j) const { return (i - i0) * nj + (j - j0); }
  bool in(int i, int j) const { return i >= i0 && j >= j0 && i < i0 + ni && j < j0 + nj; }
};

Reference reference(double radius, double g_max, double start_x, double start_y) {
  Reference r;
  r.ni = 110;
  r.nj = 60;
  r.h.assign(static_cast<std::size_t>(r.ni * r.nj), std::numeric_limits<double>::quiet_NaN());
  for (int i = r.i0; i < r.i0 + r.ni; ++i) {
    for (int j = r.j0; j < r.j0 + r.nj; ++j) {
      const double x = (i + 0.5) * kRes;
      const double y = (j + 0.5) * kRes;
      if (!inside(kRoom, x, y)) continue;
      if (inside(kCrate, x, y) || inside(kTable, x, y) || inside(kPlatform, x, y)) continue;
      r.h[static_cast<std::size_t>(r.at(i, j))] = inside(kDais, x, y) ? 0.05 : 0.0;
    }
  }
  const auto n = static_cast<std::size_t>(r.ni * r.nj);
  std::vector<char> steep(n, 0);
  std::vector<char> wall(n, 0);
  for (int i = r.i0; i < r.i0 + r.ni; ++i) {
    for (int j = r.j0; j < r.j0 + r.nj; ++j) {
      const double h = r.h[static_cast<std::size_t>(r.at(i, j))];
      if (std::isnan(h)) {
        wall[static_cast<std::size_t>(r.at(i, j))] = 1;
        continue;
      }
      for (const auto& [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const double hn = r.h[static_cast<std::size_t>(r.at(i + di, j + dj))];
        if (std::isnan(hn) || std::abs(h - hn) > g_max)
          steep[static_cast<std::size_t>(r.at(i, j))] = 1;
      }
    }
  }
  const double limit = std::floor((radius / kRes) * (radius / kRes) + 1e-6);
  std::vector<char> ok(n, 0);
  for (int i = r.i0; i < r.i0 + r.ni; ++i) {
    for (int j = r.j0; j < r.j0 + r.nj; ++j) {
      const auto k = static_cast<std::size_t>(r.at(i, j));
      if (std::isnan(r.h[k]) || steep[k]) continue;
      bool clear = true;
      for (int a = r.i0; a < r.i0 + r.ni && clear; ++a) {
        for (int b = r.j0; b < r.j0 + r.nj && clear; ++b) {
          const auto kb = static_cast<std::size_t>(r.at(a, b));
          if ((steep[kb] || wall[kb]) &&
              double(a - i) * (a - i) + double(b - j) * (b - j) <= limit) {
            clear = false;
          }
        }
      }
      ok[k] = clear ? 1 : 0;
    }
  }
  r.reachable.assign(n, 0);
  std::deque<std::pair<int, int>> queue;
  const int si = static_cast<int>(std::floor(start_x / kRes));
  const int sj = static_cast<int>(std::floor(start_y / kRes));
  if (!ok[static_cast<std::size_t>(r.at(si, sj))]) return r;
  r.reachable[static_cast<std::size_t>(r.at(si, sj))] = 1;
  queue.emplace_back(si, sj);
  auto open = [&](int i, int j) { return r.in(i, j) && ok[static_cast<std::size_t>(r.at(i, j))]; };
  while (!queue.empty()) {
    const auto [i, j] = queue.front();
    queue.pop_front();
    ++r.count;
    for (int di = -1; di <= 1; ++di) {
      for (int dj = -1; dj <= 1; ++dj) {
        if ((di == 0 && dj == 0) || !open(i + di, j + dj)) continue;
        if (di != 0 && dj != 0 && !(open(i + di, j) && open(i, j + dj))) continue;
        auto& seen = r.reachable[static_cast<std::size_t>(r.at(i + di, j + dj))];
        if (seen) continue;
        seen = 1;
        queue.emplace_back(i + di, j + dj);
      }
    }
  }
  return r;
}

GroundTruthConfig config_for(double radius, double g_max = 0.1) {
  GroundTruthConfig c;
  c.resolution = kRes;
  c.g_max = g_max;
  c.max_step = g_max;
  c.robot_radius = radius;
  c.min_headroom = 0.5;
  return c;
}

void expect_same_as_reference(const GroundTruth& gt, const Reference& ref) {
  EXPECT_EQ(gt.reachable_cells(), ref.count);
  EXPECT_NEAR(gt.reachable_area_m2(), static_cast<double>(ref.count) * kRes * kRes, 1e-9);
  std::int64_t mismatches = 0;
  for (int i = ref.i0; i < ref.i0 + ref.ni; ++i) {
    for (int j = ref.j0; j < ref.j0 + ref.nj; ++j) {
      const bool expected = ref.reachable[static_cast<std::size_t>(ref.at(i, j))] != 0;
      if (gt.is_reachable({i, j}) != expected) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
  std::int64_t visited = 0;
  gt.for_each_reachable([&](CellIndex c) {
    ++visited;
    EXPECT_TRUE(gt.is_traversable(c));
  });
  EXPECT_EQ(visited, gt.reachable_cells());
}

TEST(GroundTruth, HandMadeRoomMatchesBruteForce) {
  const World world = hand_made_world();
  for (const double radius : {0.0, 0.1, 0.25, 0.3}) {
    const GroundTruth gt = compute_ground_truth(world, config_for(radius));
    ASSERT_TRUE(gt.start_found()) << radius;
    EXPECT_FALSE(gt.truncated());
    const Reference ref = reference(radius, 0.1, 1.0, 2.0);
    SCOPED_TRACE(radius);
    EXPECT_GT(ref.count, 1000);
    expect_same_as_reference(gt, ref);
  }
}

TEST(GroundTruth, RobotRadiusShrinksTheReachableArea) {
  const World world = hand_made_world();
  std::int64_t previous = std::numeric_limits<std::int64_t>::max();
  for (const double radius : {0.0, 0.2, 0.4, 0.6}) {
    const GroundTruth gt = compute_ground_truth(world, config_for(radius));
    EXPECT_LT(gt.reachable_cells(), previous) << radius;
    previous = gt.reachable_cells();
  }
  // With no radius, the room's floor minus the cells next to walls and obstacles (4-neighbours
  // of them, so not the diagonal corners) is reachable, in closed form: 60 x 40 cells less the
  // ring along the walls, and each obstacle's footprint with its ring (crate 6 x 8 -> 8 x 10,
  // table 8 x 7 -> 10 x 9, platform 15 x 10 -> 17 x 12, less 4 corners each; they touch
  // nothing else).
  const GroundTruth bare = compute_ground_truth(world, config_for(0.0));
  EXPECT_EQ(bare.reachable_cells(), 58 * 38 - (8 * 10 - 4) - (10 * 9 - 4) - (17 * 12 - 4));
}

TEST(GroundTruth, DisconnectedRoomAndUnclimbableStepAreExcluded) {
  const World world = hand_made_world();
  const GroundTruth gt = compute_ground_truth(world, config_for(0.2));
  int other_room = 0;
  int platform = 0;
  int dais = 0;
  gt.for_each_reachable([&](CellIndex c) {
    const double x = (c.i + 0.5) * kRes;
    const double y = (c.j + 0.5) * kRes;
    other_room += inside(kOtherRoom, x, y) ? 1 : 0;
    platform += inside(kPlatform, x, y) ? 1 : 0;
    dais += inside(kDais, x, y) ? 1 : 0;
  });
  EXPECT_EQ(other_room, 0);
  EXPECT_EQ(platform, 0);
  EXPECT_GT(dais, 50);  // the 5 cm step is climbed
  // The other room's floor is never even discovered; the mezzanine's top is never floor.
  EXPECT_FALSE(gt.floor_height({80, 15}));
  ASSERT_TRUE(gt.floor_height({11, 9}));  // under the mezzanine
  EXPECT_NEAR(*gt.floor_height({11, 9}), 0.0f, 1e-6f);
  ASSERT_TRUE(gt.floor_height_at(1.05, 3.05));  // on the dais
  EXPECT_NEAR(*gt.floor_height_at(1.05, 3.05), 0.05f, 1e-6f);
  EXPECT_FALSE(gt.floor_height({25, 12}));  // the crate's edge: a wall
  EXPECT_TRUE(gt.flags({25, 12}) & GroundTruth::kWall);
  EXPECT_FALSE(gt.is_traversable({25, 12}));
  EXPECT_EQ(gt.flags({28, 12}), 0);                       // its inside: never probed
  EXPECT_TRUE(gt.flags({24, 12}) & GroundTruth::kSteep);  // the floor next to it
  EXPECT_FALSE(gt.floor_height({46, 8}));                 // under the table
  // A floor box that holds the discovered floor and nothing of the other room.
  EXPECT_TRUE(gt.floor_box().contains(CellIndex{1, 1}));
  EXPECT_FALSE(gt.floor_box().contains(CellIndex{80, 15}));
  EXPECT_GT(gt.memory_bytes(), 0u);
}

TEST(GroundTruth, StartAgainstAWallSnapsToTheNearestTraversableCell) {
  const World world = hand_made_world(0.02, 2.0);
  const GroundTruth gt = compute_ground_truth(world, config_for(0.3));
  ASSERT_TRUE(gt.start_found());
  EXPECT_TRUE(gt.is_traversable(gt.start_cell()));
  EXPECT_EQ(gt.start_cell().i, 4);  // the first cell beyond the wall's grown band
  EXPECT_EQ(gt.reachable_cells(), reference(0.3, 0.1, 1.0, 2.0).count);
}

TEST(GroundTruth, BudgetTruncatesAndBadConfigsThrow) {
  const World world = hand_made_world();
  GroundTruthConfig c = config_for(0.2);
  c.max_cells = 500;
  const GroundTruth gt = compute_ground_truth(world, c);
  EXPECT_TRUE(gt.truncated());
  EXPECT_LE(gt.floor_cells(), 500);
  c = config_for(0.2);
  c.resolution = 0.0;
  EXPECT_THROW(compute_ground_truth(world, c), std::invalid_argument);
  c = config_for(-0.1);
  EXPECT_THROW(compute_ground_truth(world, c), std::invalid_argument);
  c = config_for(0.2);
  c.g_max = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(compute_ground_truth(world, c), std::invalid_argument);
}

TEST(GroundTruth, DemoTunnelIsReachableFromItsStart) {
  const World world = make_builtin_world("demo_tunnel", 1);
  GroundTruthConfig c;
  const GroundTruth gt = compute_ground_truth(world, c);
  ASSERT_TRUE(gt.start_found());
  EXPECT_TRUE(gt.is_reachable(gt.start_cell()));
  // ~85 m of 4 m wide tunnel less the grown margins along the walls and the rubble.
  EXPECT_GT(gt.reachable_area_m2(), 200.0);
  EXPECT_LT(gt.reachable_area_m2(), 400.0);
  EXPECT_GT(gt.reachable_cells(), gt.traversable_cells() * 99 / 100);
  // The floor heights follow the mesh.
  int checked = 0;
  gt.for_each_reachable([&](CellIndex cell) {
    if (++checked % 97 != 0) return;
    const map::Point2 p = gt.geometry().centre_of(cell);
    const auto z = world.floor_below(p.x, p.y, *gt.floor_height(cell) + 0.05, 0.1);
    ASSERT_TRUE(z);
    EXPECT_NEAR(*z, *gt.floor_height(cell), 1e-5);
  });
}

TEST(GroundTruth, SameWorldSameResult) {
  const World world = make_builtin_world("entrance", 3);
  const GroundTruthConfig c;
  const GroundTruth a = compute_ground_truth(world, c);
  const GroundTruth b = compute_ground_truth(world, c);
  ASSERT_EQ(a.reachable_cells(), b.reachable_cells());
  EXPECT_EQ(a.floor_cells(), b.floor_cells());
  std::uint64_t ha = 0;
  std::uint64_t hb = 0;
  auto digest = [](std::uint64_t& h, const GroundTruth& gt, CellIndex cell) {
    const float z = *gt.floor_height(cell);
    std::uint32_t bits = 0;
    std::memcpy(&bits, &z, sizeof bits);
    h = (h ^
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cell.i)) << 32 |
          static_cast<std::uint32_t>(cell.j)) ^
         bits) *
        0x100000001b3ULL;
  };
  a.for_each_reachable([&](CellIndex cell) { digest(ha, a, cell); });
  b.for_each_reachable([&](CellIndex cell) { digest(hb, b, cell); });
  EXPECT_EQ(ha, hb);
}

TEST(GroundTruth, RealMineSectionBehindItsDoor) {
  const std::filesystem::path path =
      std::filesystem::path(BURROW_SHARED_DIR) / "data" / "worlds" / "Edgar_Section_03.DAE";
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "the real mine meshes are not here (" << path.string() << ")";
  }
  const World world = load_world_file(path.string());
  GroundTruthConfig c;
  c.robot_radius = 0.5;
  c.g_max = 0.15;
  c.max_step = 0.15;
  const GroundTruth gt = compute_ground_truth(world, c);
  ASSERT_TRUE(gt.start_found());
  // The drift from the start to the junction and the branch beyond it; a closed door keeps the
  // far chamber out.
  EXPECT_GT(gt.reachable_area_m2(), 60.0);
  EXPECT_LT(gt.reachable_area_m2(), 150.0);
  EXPECT_LT(gt.memory_bytes(), 4u << 20);
}

}  // namespace
}  // namespace burrow::sim
