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

  visit(*key_origin);

  Eigen::Vector3f direction = end - origin;
  const float length = static_cast<float>(
      std::sqrt(static_cast<double>(direction.x() * direction.x() + direction.y() * direction.y() +
                                    direction.z() * direction.z())));
  if (!(length > 0.0f)) return true;
  direction.x() /= length;
  direction.y() /= length;
  direction.z() /= length;

  // Per axis: the step (+-1 or 0), the ray parameter of the next voxel border and the parameter
  // between borders. Three named variables rather than arrays indexed by the axis: an indexed
  // array lives on the stack and each step then waits on a store and a reload.
  struct Axis {
    int step;
    double t_max;
    double t_delta;
  };
  const auto axis = [&](float d, std::int32_t key, float o) {
    const int step = d > 0.0f ? 1 : (d < 0.0f ? -1 : 0);
    if (step == 0) {
      return Axis{0, std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
    }
    // The voxel's border in the direction of the ray.
    double border = key_coordinate(key, resolution);
    border += static_cast<float>(step * resolution * 0.5);
    return Axis{step, (border - static_cast<double>(o)) / static_cast<double>(d),
                resolution / std::fabs(static_cast<double>(d))};
  };
  const Axis ax = axis(direction.x(), key_origin->x, origin.x());
  const Axis ay = axis(direction.y(), key_origin->y, origin.y());
  const Axis az = axis(direction.z(), key_origin->z, origin.z());
  double tx = ax.t_max;
  double ty = ay.t_max;
  double tz = az.t_max;
  VoxelKey k = *key_origin;
  const double len = static_cast<double>(length);
  for (;;) {
    // The axis of the smallest t_max, ties as OctoMap breaks them (z, then y, before x).
    if (tx < ty) {
      if (tx < tz) {
        k.x += ax.step;
        tx += ax.t_delta;
      } else {
        k.z += az.step;
        tz += az.t_delta;
      }
    } else if (ty < tz) {
      k.y += ay.step;
      ty += ay.t_delta;
    } else {
      k.z += az.step;
      tz += az.t_delta;
    }
    if (k == *key_end) return true;
    // Past the segment's length without reaching the end voxel (rounding): stop, as OctoMap does.
    if (std::min(std::min(tx, ty), tz) > len) return true;
    // Rounding can carry the walk a voxel past the end's coordinates; never out of range.
    if (!in_key_range(k)) return true;
    visit(k);
  }
}

}  // namespace burrow::map3d
