#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "burrow/map3d/voxel_key.h"

namespace burrow::map3d {

/// Calls visit(key) for every voxel the segment origin -> end passes, in order from the origin's
/// voxel, leaving out the end's voxel: the 3D DDA of Amanatides and Woo with OctoMap's
/// computeRayKeys arithmetic, operation for operation (float direction, double crossing
/// parameters, the same tie-breaking between axes and the same stop once the next crossing lies
/// beyond the segment's float length), so that a cloud marks the voxels OctoMap marks
/// (tests/map3d/octomap_agreement_test). Both ends in one voxel (a zero-length segment among
/// them): no voxel. Returns false, visiting nothing, when an end is not finite or outside
/// kKeyLimit.
///
/// One guard OctoMap lacks: a segment whose float length rounds to 0 (ends closer than ~1e-19 m,
/// in different voxels only next to a voxel boundary through 0) visits just the origin's voxel,
/// where OctoMap's direction would be infinite or NaN.
template <class Visit>
bool for_each_ray_key(const Eigen::Vector3f& origin, const Eigen::Vector3f& end, double resolution,
                      double inv_resolution, Visit&& visit) {
  const auto key_origin = key_of(origin, inv_resolution);
  const auto key_end = key_of(end, inv_resolution);
  if (!key_origin || !key_end) return false;
  if (*key_origin == *key_end) return true;

  std::int32_t current[3] = {key_origin->x, key_origin->y, key_origin->z};
  const std::int32_t last[3] = {key_end->x, key_end->y, key_end->z};
  visit(*key_origin);

  Eigen::Vector3f direction = end - origin;
  const float length = static_cast<float>(
      std::sqrt(static_cast<double>(direction.x() * direction.x() + direction.y() * direction.y() +
                                    direction.z() * direction.z())));
  if (!(length > 0.0f)) return true;
  direction.x() /= length;
  direction.y() /= length;
  direction.z() /= length;

  int step[3];
  double t_max[3];
  double t_delta[3];
  for (int i = 0; i < 3; ++i) {
    const float d = direction[i];
    step[i] = d > 0.0f ? 1 : (d < 0.0f ? -1 : 0);
    if (step[i] != 0) {
      // The voxel's border in the direction of the ray.
      double border = key_coordinate(current[i], resolution);
      border += static_cast<float>(step[i] * resolution * 0.5);
      t_max[i] = (border - static_cast<double>(origin[i])) / static_cast<double>(d);
      t_delta[i] = resolution / std::fabs(static_cast<double>(d));
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
    }
  }

  for (;;) {
    int dim;
    if (t_max[0] < t_max[1]) {
      dim = t_max[0] < t_max[2] ? 0 : 2;
    } else {
      dim = t_max[1] < t_max[2] ? 1 : 2;
    }
    current[dim] += step[dim];
    t_max[dim] += t_delta[dim];
    if (current[0] == last[0] && current[1] == last[1] && current[2] == last[2]) return true;
    // Past the segment's length without reaching the end voxel (rounding): stop, as OctoMap does.
    if (std::min(std::min(t_max[0], t_max[1]), t_max[2]) > static_cast<double>(length)) {
      return true;
    }
    const VoxelKey k{current[0], current[1], current[2]};
    // Rounding can carry the walk a voxel past the end's coordinates; never out of range.
    if (!in_key_range(k)) return true;
    visit(k);
  }
}

}  // namespace burrow::map3d
