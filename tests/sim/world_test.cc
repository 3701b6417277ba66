#include "burrow/sim/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

namespace burrow::sim {
namespace {

// A square of side 2 * half centred on (cx, cy) at height z, facing up (or down).
void add_square(TriangleMesh& m, double cx, double cy, double half, double z, bool up = true) {
  const auto base = static_cast<int>(m.vertices.size());
  for (const auto& [dx, dy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    m.vertices.emplace_back(static_cast<float>(cx + dx * half), static_cast<float>(cy + dy * half),
                            static_cast<float>(z));
  }
  if (up) {
    m.triangles.emplace_back(base, base + 1, base + 2);
    m.triangles.emplace_back(base, base + 2, base + 3);
  } else {
    m.triangles.emplace_back(base, base + 2, base + 1);
    m.triangles.emplace_back(base, base + 3, base + 2);
  }
}

// The closed box [lo, hi], faces wound to point outward (or inward, for a room).
void add_box(TriangleMesh& m, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, bool inward) {
  const auto base = static_cast<int>(m.vertices.size());
  for (int k = 0; k < 8; ++k) {
    m.vertices.emplace_back((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                            (k & 4) ? hi.z() : lo.z());
  }
  // Quads, counter-clockwise seen from outside.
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

// Distance from inside the box [lo, hi] to its boundary along a unit direction (closed form).
double box_exit_distance(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0) t = std::min(t, (hi[a] - o[a]) / d[a]);
    if (d[a] < 0) t = std::min(t, (lo[a] - o[a]) / d[a]);
  }
  return t;
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d d(n(rng), n(rng), n(rng));
  return d.normalized();
}

TEST(World, RaycastHitsAPlaneAtTheClosedFormDistance) {
  TriangleMesh m;
  add_square(m, 0.0, 0.0, 50.0, 1.5);
  const World world("plane", std::move(m), StartPose{});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  int hits = 0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d o(u(rng), u(rng), u(rng) * 0.2);  // below the plane
    const Eigen::Vector3d d = random_unit(rng);
    const auto hit = world.raycast(o, d, 1000.0);
    if (d.z() <= 0.05) {
      EXPECT_FALSE(hit && d.z() < 0.0) << "a ray pointing away hit";
      continue;
    }
    const double t = (1.5 - o.z()) / d.z();
    const Eigen::Vector3d p = o + t * d;
    if (std::abs(p.x()) > 49.0 || std::abs(p.y()) > 49.0) continue;
    ASSERT_TRUE(hit);
    ++hits;
    EXPECT_NEAR(hit->distance, t, 1e-5 * std::max(1.0, t));
    EXPECT_NEAR(hit->point.z(), 1.5, 1e-5);
    EXPECT_NEAR(hit->normal.z(), 1.0f, 1e-6);
    EXPECT_LT(hit->triangle, 2u);
  }
  EXPECT_GT(hits, 200);
}

TEST(World, RaycastRespectsTheRange) {
  TriangleMesh m;
  add_square(m, 0.0, 0.0, 10.0, 2.0);
  const World world("plane", std::move(m), StartPose{});
  const Eigen::Vector3d o(0.3, -0.2, 0.0);
  const Eigen::Vector3d up(0.0, 0.0, 1.0);
  ASSERT_TRUE(world.raycast(o, up, 2.0 + 1e-4));
  EXPECT_NEAR(world.raycast(o, up, 2.0 + 1e-4)->distance, 2.0, 1e-6);
  EXPECT_FALSE(world.raycast(o, up, 2.0 - 1e-3));
  EXPECT_FALSE(world.raycast(o, up, 0.0));
  EXPECT_FALSE(world.raycast(o, -up, 100.0));
  // A ray starting on the surface does not hit it at distance 0.
  EXPECT_FALSE(world.raycast({0.0, 0.0, 2.0}, up, 10.0));
}

TEST(World, RaycastInsideABoxMatchesTheSlabDistance) {
  const Eigen::Vector3d lo(-1.0, 0.5, 0.0);
  const Eigen::Vector3d hi(3.0, 3.5, 2.5);
  TriangleMesh m;
  add_box(m, lo.cast<float>(), hi.cast<float>(), true);
  const World world("box", std::move(m), StartPose{});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d o = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const Eigen::Vector3d d = random_unit(rng);
    const double t = box_exit_distance(o, d, lo, hi);
    const auto hit = world.raycast(o, d, 100.0);
    ASSERT_TRUE(hit) << "ray " << k << " left the closed box";
    EXPECT_NEAR(hit->distance, t, 1e-5);
    // Inward normals point back against the ray.
    EXPECT_LT(hit->normal.cast<double>().dot(d), 0.0);
  }
}

TEST(World, FanEqualsSingleCalls) {
  const Eigen::Vector3d lo(0.0, 0.0, 0.0);
  const Eigen::Vector3d hi(6.0, 4.0, 3.0);
  TriangleMesh m;
  add_box(m, lo.cast<float>(), hi.cast<float>(), true);
  add_box(m, {2.0f, 1.0f, 0.0f}, {2.6f, 1.8f, 1.2f}, false);  // an obstacle
  add_square(m, 20.0, 20.0, 1.0, 0.5);                        // something far away
  const World world("room", std::move(m), StartPose{1.0, 1.0, 0.0, std::nullopt});
  std::mt19937_64 rng(3);
  std::vector<Eigen::Vector3f> dirs;
  for (int k = 0; k < 1000; ++k) dirs.push_back(random_unit(rng).cast<float>());  // 62 packets + 8
  int hits = 0;
  int misses = 0;
  for (const Eigen::Vector3d& o : {Eigen::Vector3d(1.0, 1.0, 1.0), Eigen::Vector3d(5.0, 3.0, 2.0),
                                   Eigen::Vector3d(10.0, 10.0, 1.0)}) {  // last: outside the room
    for (const double range : {2.0, 50.0}) {
      std::vector<float> fan;
      world.raycast_fan(o, dirs, range, fan);
      ASSERT_EQ(fan.size(), dirs.size());
      for (std::size_t k = 0; k < dirs.size(); ++k) {
        const auto single = world.raycast(o, dirs[k].cast<double>(), range);
        if (!single) {
          EXPECT_LT(fan[k], 0.0f) << "ray " << k;
          ++misses;
          continue;
        }
        ++hits;
        EXPECT_NEAR(fan[k], single->distance, 1e-5) << "ray " << k;
      }
    }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 1000);
  std::vector<float> empty{1.0f};
  world.raycast_fan({1.0, 1.0, 1.0}, {}, 10.0, empty);
  EXPECT_TRUE(empty.empty());
}

TEST(World, FloorBelowTakesTheFloorUnderACeiling) {
  TriangleMesh m;
  add_box(m, {0.0f, 0.0f, 0.0f}, {6.0f, 4.0f, 2.5f}, true);
  add_box(m, {4.0f, 2.0f, 0.0f}, {5.0f, 3.0f, 0.8f}, false);  // a crate on the floor
  const World world("room", std::move(m), StartPose{1.0, 1.0, 0.0, std::nullopt});
  ASSERT_TRUE(world.floor_below(1.0, 1.0, 1.5, 3.0));
  EXPECT_NEAR(*world.floor_below(1.0, 1.0, 1.5, 3.0), 0.0, 1e-9);
  EXPECT_NEAR(*world.floor_below(4.5, 2.5, 1.5, 3.0), 0.8, 1e-6);  // the crate's top
  EXPECT_FALSE(world.floor_below(1.0, 1.0, 1.5, 1.0));             // beyond max_drop
  EXPECT_FALSE(world.floor_below(9.0, 9.0, 1.5, 3.0));             // outside the room
  // The start's height is the floor, not the ceiling the ray from above meets first.
  ASSERT_TRUE(world.start().z);
  EXPECT_NEAR(*world.start().z, 0.0, 1e-9);
}

TEST(World, FloorBelowIsTheExactPlaneHeightOnASlope) {
  TriangleMesh m;
  m.vertices = {{0.0f, 0.0f, 0.0f}, {10.0f, 0.0f, 1.0f}, {10.0f, 10.0f, 3.0f}, {0.0f, 10.0f, 2.0f}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  const World world("slope", std::move(m), StartPose{});
  for (const auto& [x, y] : {std::pair{2.5, 1.0}, {7.25, 3.5}, {1.0, 8.0}, {9.5, 9.0}}) {
    // Plane of triangle (0, 1, 2) below the diagonal y < x: z = 0.1 x + 0.2 y; above: 0.1 x + 0.2 y
    // too (the quad is planar).
    const auto z = world.floor_below(x, y, 10.0, 20.0);
    ASSERT_TRUE(z);
    EXPECT_NEAR(*z, 0.1 * x + 0.2 * y, 1e-6);
  }
}

TEST(World, StartHeightIsTheLowestFloorWithHeadroom) {
  TriangleMesh m;
  add_box(m, {0.0f, 0.0f, 0.0f}, {6.0f, 4.0f, 6.0f}, true);
  add_box(m, {0.0f, 0.0f, 3.0f}, {6.0f, 4.0f, 3.2f}, false);  // an upper level's slab
  const World lower("two levels", TriangleMesh(m), StartPose{2.0, 2.0, 0.0, std::nullopt});
  ASSERT_TRUE(lower.start().z);
  EXPECT_NEAR(*lower.start().z, 0.0, 1e-9);
  const World given("given", std::move(m), StartPose{2.0, 2.0, 0.0, 3.2});
  EXPECT_DOUBLE_EQ(*given.start().z, 3.2);
}

TEST(World, RejectsBadMeshes) {
  EXPECT_THROW(World("empty", TriangleMesh{}, StartPose{}), std::invalid_argument);
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 3}};
  EXPECT_THROW(World("bad index", TriangleMesh(m), StartPose{}), std::invalid_argument);
  m.triangles = {{0, -1, 2}};
  EXPECT_THROW(World("negative", TriangleMesh(m), StartPose{}), std::invalid_argument);
  m.triangles = {{0, 1, 2}};
  m.vertices[1].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(World("nan", std::move(m), StartPose{}), std::invalid_argument);
}

TEST(World, ConcurrentQueriesAgreeWithSequentialOnes) {
  TriangleMesh m;
  add_box(m, {0.0f, 0.0f, 0.0f}, {6.0f, 4.0f, 3.0f}, true);
  add_box(m, {2.0f, 1.0f, 0.0f}, {2.6f, 1.8f, 1.2f}, false);
  const World world("room", std::move(m), StartPose{1.0, 1.0, 0.0, std::nullopt});
  std::mt19937_64 rng(5);
  std::vector<Eigen::Vector3f> dirs;
  for (int k = 0; k < 4096; ++k) dirs.push_back(random_unit(rng).cast<float>());
  std::vector<float> expected;
  world.raycast_fan({1.0, 1.0, 1.0}, dirs, 20.0, expected);
  std::vector<std::vector<float>> results(4);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < results.size(); ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 5; ++rep) world.raycast_fan({1.0, 1.0, 1.0}, dirs, 20.0, results[t]);
    });
  }
  for (std::thread& t : threads) t.join();
  for (const auto& r : results) EXPECT_EQ(r, expected);
}

TEST(World, SameMeshSameResultsAndMovesKeepWorking) {
  TriangleMesh m;
  add_box(m, {0.0f, 0.0f, 0.0f}, {6.0f, 4.0f, 3.0f}, true);
  add_box(m, {2.0f, 1.0f, 0.0f}, {2.6f, 1.8f, 1.2f}, false);
  const World a("a", TriangleMesh(m), StartPose{1.0, 1.0, 0.0, std::nullopt});
  World b("b", TriangleMesh(m), StartPose{1.0, 1.0, 0.0, std::nullopt});
  EXPECT_EQ(mesh_hash(a.mesh()), mesh_hash(b.mesh()));
  std::mt19937_64 rng(9);
  std::vector<Eigen::Vector3f> dirs;
  for (int k = 0; k < 512; ++k) dirs.push_back(random_unit(rng).cast<float>());
  std::vector<float> da;
  std::vector<float> db;
  a.raycast_fan({5.0, 3.0, 2.0}, dirs, 20.0, da);
  World moved(std::move(b));
  moved.raycast_fan({5.0, 3.0, 2.0}, dirs, 20.0, db);
  EXPECT_EQ(da, db);
  EXPECT_GT(moved.memory_bytes(), m.vertices.size() * sizeof(Eigen::Vector3f));
  EXPECT_EQ(moved.bounds_min(), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(moved.bounds_max(), Eigen::Vector3d(6, 4, 3));
  // The hash sees a change of one vertex.
  TriangleMesh changed = m;
  changed.vertices[3].z() += 1e-3f;
  EXPECT_NE(mesh_hash(changed), mesh_hash(m));
}

}  // namespace
}  // namespace burrow::sim
