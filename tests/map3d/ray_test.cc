// for_each_ray_key (the 3D DDA) against a brute-force reference: every voxel of the segment's
// bounding box tested for intersection with the segment (slab test in double).

#include "burrow/map3d/ray.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <set>
#include <vector>

namespace burrow::map3d {
namespace {

std::vector<VoxelKey> ray_keys(const Eigen::Vector3f& o, const Eigen::Vector3f& e, double res) {
  std::vector<VoxelKey> keys;
  EXPECT_TRUE(
      for_each_ray_key(o, e, res, 1.0 / res, [&](const VoxelKey& k) { keys.push_back(k); }));
  return keys;
}

// Whether the segment a -> b meets the closed box [lo, hi] (slab test).
bool segment_meets_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t0 = 0.0;
  double t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double d = b[i] - a[i];
    if (d == 0.0) {
      if (a[i] < lo[i] || a[i] > hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - a[i]) / d;
    double tb = (hi[i] - a[i]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// The rules, with a margin eps (metres) for the float arithmetic of the walk:
//  - no voxel when both ends share one; else the walk starts in the origin's voxel, moves one
//    voxel along one axis a step, never repeats a voxel and leaves out the end's voxel;
//  - every voxel whose interior (shrunk by eps) the segment crosses is walked, except those whose
//    closed box holds the end point: the end's voxel, and the voxels that touch it where the end
//    lies on a voxel edge or corner (there the walk needs several steps at the segment's length,
//    and OctoMap's stop test, double crossing parameter > float length, ends it after the first;
//    ours does the same, OctomapAgreement.RayKeysAreComputeRayKeysKeyForKey);
//  - every voxel walked is within eps of the segment.
void check_ray(const Eigen::Vector3f& o, const Eigen::Vector3f& e, double res, double eps = 1e-4) {
  SCOPED_TRACE(testing::Message() << "ray (" << o.transpose() << ") -> (" << e.transpose()
                                  << ") at " << res);
  const std::vector<VoxelKey> keys = ray_keys(o, e, res);
  const VoxelKey ko = *key_of(o, 1.0 / res);
  const VoxelKey ke = *key_of(e, 1.0 / res);
  if (ko == ke) {
    EXPECT_TRUE(keys.empty());
    return;
  }
  ASSERT_FALSE(keys.empty());
  EXPECT_EQ(keys.front(), ko);
  const std::set<VoxelKey> walked(keys.begin(), keys.end());
  EXPECT_EQ(walked.size(), keys.size()) << "a voxel walked twice";
  EXPECT_EQ(walked.count(ke), 0u) << "the end voxel is not free";
  for (std::size_t i = 1; i < keys.size(); ++i) {
    const int d = std::abs(keys[i].x - keys[i - 1].x) + std::abs(keys[i].y - keys[i - 1].y) +
                  std::abs(keys[i].z - keys[i - 1].z);
    EXPECT_EQ(d, 1) << "step " << i;
  }
  const Eigen::Vector3d a = o.cast<double>();
  const Eigen::Vector3d b = e.cast<double>();
  const VoxelKey lo{std::min(ko.x, ke.x) - 1, std::min(ko.y, ke.y) - 1, std::min(ko.z, ke.z) - 1};
  const VoxelKey hi{std::max(ko.x, ke.x) + 1, std::max(ko.y, ke.y) + 1, std::max(ko.z, ke.z) + 1};
  for (std::int32_t z = lo.z; z <= hi.z; ++z) {
    for (std::int32_t y = lo.y; y <= hi.y; ++y) {
      for (std::int32_t x = lo.x; x <= hi.x; ++x) {
        const VoxelKey k{x, y, z};
        const Eigen::Vector3d vlo(x * res, y * res, z * res);
        const Eigen::Vector3d vhi((x + 1) * res, (y + 1) * res, (z + 1) * res);
        const Eigen::Vector3d m = Eigen::Vector3d::Constant(eps);
        const bool crosses = segment_meets_box(a, b, vlo + m, vhi - m);
        const bool near = segment_meets_box(a, b, vlo - m, vhi + m);
        const bool holds_end =
            ((b.array() >= (vlo - m).array()) && (b.array() <= (vhi + m).array())).all();
        if (crosses && !holds_end) {
          EXPECT_EQ(walked.count(k), 1u) << "voxel " << x << " " << y << " " << z << " missed";
        }
        if (walked.count(k) != 0) {
          EXPECT_TRUE(near) << "voxel " << x << " " << y << " " << z << " off the segment";
        }
      }
    }
  }
}

TEST(RayKeys, RandomRaysWalkTheVoxelsTheSegmentCrosses) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (const double res : {0.1, 0.075, 0.25}) {
    for (int n = 0; n < 400; ++n) {
      const Eigen::Vector3f o(u(rng), u(rng), u(rng));
      const Eigen::Vector3f e(u(rng), u(rng), u(rng));
      check_ray(o, e, res);
    }
  }
}

TEST(RayKeys, AxisAlignedRaysWalkAStraightLineOfVoxels) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector3f o(u(rng), u(rng), u(rng));
    Eigen::Vector3f e = o;
    e[n % 3] = u(rng);
    check_ray(o, e, 0.1);
    const std::vector<VoxelKey> keys = ray_keys(o, e, 0.1);
    for (const VoxelKey& k : keys) {
      // The two other coordinates never change.
      if (n % 3 != 0) {
        EXPECT_EQ(k.x, keys.front().x);
      }
      if (n % 3 != 1) {
        EXPECT_EQ(k.y, keys.front().y);
      }
      if (n % 3 != 2) {
        EXPECT_EQ(k.z, keys.front().z);
      }
    }
  }
}

TEST(RayKeys, RaysAlongVoxelBoundariesAndThroughCorners) {
  // At 0.25 m the boundaries are exact in float: rays in a boundary plane, along a boundary edge
  // and through voxel corners.
  const double res = 0.25;
  std::mt19937_64 rng(13);
  std::uniform_int_distribution<int> cell(-8, 8);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int n = 0; n < 300; ++n) {
    const float b = 0.25f * static_cast<float>(cell(rng));
    const float c = 0.25f * static_cast<float>(cell(rng));
    Eigen::Vector3f o(u(rng), b, u(rng));
    Eigen::Vector3f e(u(rng), b, u(rng));
    check_ray(o, e, res);  // in the plane y = b
    o = {u(rng), b, c};
    e = {u(rng), b, c};
    check_ray(o, e, res);  // along an edge
    const float s = 0.25f * static_cast<float>(cell(rng));
    o = {b, c, s};
    const float t = 0.25f * static_cast<float>(cell(rng) % 5);
    e = {b + t, c + t, s - t};
    check_ray(o, e, res);  // corner to corner on a diagonal
  }
  // Near-boundary resolution not exact in binary.
  for (int n = 0; n < 200; ++n) {
    const float b = static_cast<float>(0.1 * cell(rng));
    check_ray({u(rng), b, u(rng)}, {u(rng), b, u(rng)}, 0.1);
  }
}

TEST(RayKeys, ZeroLengthAndSameVoxelRaysWalkNothing) {
  const Eigen::Vector3f p(0.123f, -0.456f, 0.789f);
  EXPECT_TRUE(ray_keys(p, p, 0.1).empty());
  EXPECT_TRUE(ray_keys(p, p + Eigen::Vector3f(0.01f, 0.01f, -0.01f), 0.1).empty());
  // Across a boundary by one float step: the origin's voxel only.
  const Eigen::Vector3f o(0.2f, 0.05f, 0.05f);
  const Eigen::Vector3f e(std::nextafter(0.2f, 0.0f), 0.05f, 0.05f);
  if (!(*key_of(o, 10.0) == *key_of(e, 10.0))) {
    EXPECT_EQ(ray_keys(o, e, 0.1), std::vector<VoxelKey>{*key_of(o, 10.0)});
  }
}

TEST(RayKeys, NonFiniteOrOutOfRangeEndsWalkNothing) {
  const Eigen::Vector3f o(0, 0, 0);
  int visits = 0;
  const auto count = [&](const VoxelKey&) { ++visits; };
  EXPECT_FALSE(for_each_ray_key(o, {NAN, 0, 0}, 0.1, 10.0, count));
  EXPECT_FALSE(for_each_ray_key(o, {INFINITY, 0, 0}, 0.1, 10.0, count));
  EXPECT_FALSE(for_each_ray_key(o, {1e9f, 0, 0}, 0.1, 10.0, count));  // key 1e10 > kKeyLimit
  EXPECT_EQ(visits, 0);
}

}  // namespace
}  // namespace burrow::map3d
