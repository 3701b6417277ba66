#pragma once

// Clouds the map3d tests share: random ones and a synthetic tunnel scan.

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "burrow/map3d/voxel_key.h"

namespace burrow::map3d::test {

/// n points uniform in a ball of the given radius around centre.
inline std::vector<Eigen::Vector3f> random_cloud(std::mt19937_64& rng, int n,
                                                 const Eigen::Vector3f& centre, float radius) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Eigen::Vector3f> cloud;
  while (static_cast<int>(cloud.size()) < n) {
    const Eigen::Vector3f d(u(rng), u(rng), u(rng));
    if (d.squaredNorm() <= 1.0f) cloud.push_back(centre + radius * d);
  }
  return cloud;
}

/// A scan of a straight tunnel: rings of points on a cylinder of radius 3 m about the x axis,
/// 20 m long (x in [-10, 10]), `rings` rings of `per_ring` points (a sensor on the axis sees the
/// whole wall).
inline std::vector<Eigen::Vector3f> tunnel_cloud(int rings = 340, int per_ring = 256) {
  std::vector<Eigen::Vector3f> cloud;
  cloud.reserve(static_cast<std::size_t>(rings) * static_cast<std::size_t>(per_ring));
  for (int r = 0; r < rings; ++r) {
    const double x = -10.0 + 20.0 * (r + 0.5) / rings;
    for (int a = 0; a < per_ring; ++a) {
      const double phi = 2.0 * std::numbers::pi * (a + 0.25) / per_ring;
      cloud.emplace_back(static_cast<float>(x), static_cast<float>(3.0 * std::cos(phi)),
                         static_cast<float>(3.0 * std::sin(phi)));
    }
  }
  return cloud;
}

/// A sensor origin on the tunnel's axis, off the voxel boundaries of the usual resolutions.
inline Eigen::Vector3f tunnel_origin() {
  return {0.013f, 0.021f, 0.037f};
}

/// The box of voxel keys (min, size) holding every voxel a cloud can touch: the origin and the
/// points with a voxel of margin.
inline std::pair<VoxelKey, VoxelKey> cloud_box(const std::vector<Eigen::Vector3f>& cloud,
                                               const Eigen::Vector3f& origin, double resolution) {
  Eigen::Vector3f lo = origin;
  Eigen::Vector3f hi = origin;
  for (const auto& p : cloud) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const auto a = *key_of(lo, 1.0 / resolution);
  const auto b = *key_of(hi, 1.0 / resolution);
  return {{a.x - 2, a.y - 2, a.z - 2}, {b.x - a.x + 5, b.y - a.y + 5, b.z - a.z + 5}};
}

}  // namespace burrow::map3d::test
