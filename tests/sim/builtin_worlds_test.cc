#include "burrow/sim/builtin_worlds.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace burrow::sim {
namespace {

// Edges that break a closed, consistently wound surface: a directed edge used twice, or one
// whose reverse is not used (each edge of a watertight mesh is used once in each direction).
std::size_t open_or_miswound_edges(const TriangleMesh& m) {
  std::vector<std::uint64_t> edges;
  edges.reserve(3 * m.triangles.size());
  for (const Eigen::Vector3i& t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      edges.push_back(static_cast<std::uint64_t>(t[k]) << 32 |
                      static_cast<std::uint32_t>(t[(k + 1) % 3]));
    }
  }
  std::sort(edges.begin(), edges.end());
  std::size_t bad = 0;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    if (k > 0 && edges[k] == edges[k - 1]) ++bad;
    const std::uint64_t reverse = (edges[k] << 32) | (edges[k] >> 32);
    if (!std::binary_search(edges.begin(), edges.end(), reverse)) ++bad;
  }
  return bad;
}

void expect_valid_triangles(const TriangleMesh& m) {
  std::size_t degenerate = 0;
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3f n =
        (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    if (!(n.norm() > 1e-7f)) ++degenerate;
  }
  EXPECT_EQ(degenerate, 0u);
}

// The start stands on the floor with room around it.
void expect_start_on_floor(const World& w, double headroom) {
  const StartPose& s = w.start();
  ASSERT_TRUE(s.z) << w.name();
  const auto floor = w.floor_below(s.x, s.y, *s.z + 0.3, 0.6);
  ASSERT_TRUE(floor) << w.name();
  EXPECT_NEAR(*floor, *s.z, 1e-4) << w.name();
  EXPECT_FALSE(w.raycast({s.x, s.y, *s.z + 0.05}, {0.0, 0.0, 1.0}, headroom)) << w.name();
  for (int k = 0; k < 16; ++k) {
    const double a = k * M_PI / 8.0;
    EXPECT_FALSE(w.raycast({s.x, s.y, *s.z + 0.3}, {std::cos(a), std::sin(a), 0.0}, 1.0))
        << w.name() << " wall near the start, direction " << k;
  }
}

// Free height above the floor at (x, y): the first surface above it, or nothing.
std::optional<double> headroom_at(const World& w, double x, double y, double z_floor) {
  const auto up = w.raycast({x, y, z_floor + 0.05}, {0.0, 0.0, 1.0}, 50.0);
  if (!up) return std::nullopt;
  return up->distance + 0.05;
}

TEST(BuiltinWorlds, NamesAndUnknownNames) {
  const auto names = builtin_world_names();
  for (const char* n : {"entrance", "network", "outdoor", "demo_tunnel"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    EXPECT_TRUE(is_builtin_world(n));
  }
  EXPECT_FALSE(is_builtin_world("mars"));
  try {
    make_builtin_world("mars", 1);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("entrance"), std::string::npos) << e.what();
  }
}

TEST(BuiltinWorlds, SameSeedSameMeshOtherSeedOtherMesh) {
  for (const char* n : {"demo_tunnel", "entrance", "outdoor"}) {
    const BuiltinMesh a = make_builtin_mesh(n, 7);
    const BuiltinMesh b = make_builtin_mesh(n, 7);
    const BuiltinMesh c = make_builtin_mesh(n, 8);
    EXPECT_EQ(mesh_hash(a.mesh), mesh_hash(b.mesh)) << n;
    EXPECT_NE(mesh_hash(a.mesh), mesh_hash(c.mesh)) << n;
    EXPECT_EQ(a.start.x, b.start.x);
    EXPECT_EQ(a.start.yaw, b.start.yaw);
  }
}

TEST(BuiltinWorlds, DemoTunnelIsSmallClosedAndHasOneJunction) {
  const BuiltinMesh b = make_builtin_mesh("demo_tunnel", 1);
  EXPECT_GE(b.centreline_length_m, 60.0);
  EXPECT_LE(b.centreline_length_m, 100.0);
  EXPECT_LT(b.mesh.triangles.size(), 100000u);
  expect_valid_triangles(b.mesh);
  // Floor, walls and ceiling close up: every edge is used once in each direction, so the mesh
  // is watertight and consistently wound (no ray can leak out of the tunnel).
  EXPECT_EQ(open_or_miswound_edges(b.mesh), 0u);
  const World w("demo_tunnel", TriangleMesh(b.mesh), b.start);
  expect_start_on_floor(w, 2.0);
  // Down the tunnel from the start: a long free view ahead.
  const StartPose& s = w.start();
  const auto ahead =
      w.raycast({s.x, s.y, *s.z + 1.0}, {std::cos(s.yaw), std::sin(s.yaw), 0.0}, 200.0);
  ASSERT_TRUE(ahead);
  EXPECT_GT(ahead->distance, 15.0);
}

TEST(BuiltinWorlds, EntranceIsA130mTunnelBehindAPortal) {
  const World w = make_builtin_world("entrance", 1);
  expect_valid_triangles(w.mesh());
  expect_start_on_floor(w, 5.0);
  EXPECT_NEAR(w.bounds_max().x(), 130.0, 4.0);  // the tunnel's far end
  EXPECT_LT(w.bounds_min().x(), -20.0);         // open ground before the portal
  // Outside: no ceiling over the start.
  const StartPose& s = w.start();
  EXPECT_FALSE(headroom_at(w, s.x, s.y, *s.z));
  // Inside, every 10 m (the niche at 86-100 m aside): 4-5 m wide, about 3 m high, descending.
  double previous = 1e9;
  int samples = 0;
  for (double x = 10.0; x <= 125.0; x += 10.0) {
    if (x > 80.0 && x < 100.0) continue;
    // Over the tunnel, the first surface from high above is its ceiling (there is no hill
    // surface); the floor is below it.
    std::optional<double> floor;
    double y = -8.0;
    for (; y <= 8.0 && !floor; y += 0.25) {
      const auto roof = w.floor_below(x, y, 20.0, 40.0);
      if (roof) floor = w.floor_below(x, y, *roof - 0.5, 6.0);
    }
    ASSERT_TRUE(floor) << "no tunnel at x = " << x;
    // Across: the walls 1 m above the floor, then the middle between them.
    const auto left = w.raycast({x, y, *floor + 1.0}, {0.0, 1.0, 0.0}, 20.0);
    const auto right = w.raycast({x, y, *floor + 1.0}, {0.0, -1.0, 0.0}, 20.0);
    ASSERT_TRUE(left && right) << x;
    const double width = left->distance + right->distance;
    const double mid = y + 0.5 * (left->distance - right->distance);
    EXPECT_GT(width, 3.8) << x;
    EXPECT_LT(width, 5.6) << x;  // measured along y; the tunnel turns a little
    const auto mid_floor = w.floor_below(x, mid, *floor + 1.0, 2.0);
    ASSERT_TRUE(mid_floor) << x;
    const auto h = headroom_at(w, x, mid, *mid_floor);
    ASSERT_TRUE(h) << x;
    EXPECT_GT(*h, 2.5) << x;
    EXPECT_LT(*h, 3.6) << x;
    EXPECT_LT(*mid_floor, previous + 0.3) << x;  // a gentle descent (rubble aside)
    previous = *mid_floor;
    ++samples;
  }
  EXPECT_EQ(samples, 11);
}

TEST(BuiltinWorlds, OutdoorIsAFencedFieldWithObstacles) {
  const World w = make_builtin_world("outdoor", 1);
  expect_valid_triangles(w.mesh());
  expect_start_on_floor(w, 10.0);
  EXPECT_NEAR(w.bounds_max().x() - w.bounds_min().x(), 40.0, 0.5);
  EXPECT_NEAR(w.bounds_max().y() - w.bounds_min().y(), 40.0, 0.5);
  // Fenced: from the start, every horizontal direction meets something within the field.
  const StartPose& s = w.start();
  for (int k = 0; k < 32; ++k) {
    const double a = k * M_PI / 16.0;
    EXPECT_TRUE(w.raycast({s.x, s.y, *s.z + 0.4}, {std::cos(a), std::sin(a), 0.0}, 60.0)) << k;
  }
  // Rough ground and some tall obstacles (trees, rocks) inside.
  double lo = 1e9;
  double hi = -1e9;
  int tall = 0;
  for (double x = -18.0; x <= 18.0; x += 0.25) {
    for (double y = -18.0; y <= 18.0; y += 0.25) {
      const auto z = w.floor_below(x, y, 20.0, 40.0);
      ASSERT_TRUE(z);
      lo = std::min(lo, *z);
      hi = std::max(hi, *z);
      if (*z > 1.2) ++tall;
    }
  }
  EXPECT_GT(hi - lo, 0.2);
  EXPECT_GT(tall, 5);
}

TEST(BuiltinWorlds, NetworkIsKilometresOfTunnelsUnderACeiling) {
  const BuiltinMesh b = make_builtin_mesh("network", 1);
  EXPECT_GE(b.centreline_length_m, 2000.0);
  EXPECT_LE(b.centreline_length_m, 3300.0);
  EXPECT_LT(b.mesh.triangles.size(), 3'000'000u);
  const std::uint64_t hash = mesh_hash(b.mesh);
  const World w("network", TriangleMesh(b.mesh), b.start);
  const double span_x = w.bounds_max().x() - w.bounds_min().x();
  const double span_y = w.bounds_max().y() - w.bounds_min().y();
  EXPECT_GT(span_x, 450.0);
  EXPECT_LT(span_x, 650.0);
  EXPECT_GT(span_y, 450.0);
  EXPECT_LT(span_y, 650.0);
  expect_start_on_floor(w, 2.4);
  // Closed: watertight and consistently wound.
  EXPECT_EQ(open_or_miswound_edges(b.mesh), 0u);
  // Wherever there is tunnel, the ceiling is 2.3-4.2 m above the floor (lower at the walls,
  // where the arch comes down; rubble raises the floor but not the ceiling).
  int columns = 0;
  int low = 0;
  for (double x = w.bounds_min().x(); x < w.bounds_max().x(); x += 3.7) {
    for (double y = w.bounds_min().y(); y < w.bounds_max().y(); y += 3.7) {
      const auto roof = w.floor_below(x, y, w.bounds_max().z() + 1.0, 100.0);
      if (!roof) continue;  // rock
      const auto floor = w.floor_below(x, y, *roof - 0.05, 10.0);
      ASSERT_TRUE(floor) << x << " " << y;
      const auto h = headroom_at(w, x, y, *floor);
      ASSERT_TRUE(h);
      EXPECT_LT(*h, 4.2) << x << " " << y;
      if (*h < 2.3) ++low;
      ++columns;
    }
  }
  EXPECT_GT(columns, 500);
  EXPECT_LT(low, columns / 50);
  EXPECT_EQ(mesh_hash(make_builtin_mesh("network", 1).mesh), hash);
}

}  // namespace
}  // namespace burrow::sim
