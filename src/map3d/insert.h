#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <vector>

#include "burrow/map3d/occupancy_params.h"
#include "burrow/map3d/voxel_key.h"

namespace burrow::map3d {

/// What one cloud changes: each voxel at most once, free and occupied disjoint.
struct CloudUpdate {
  std::vector<VoxelKey> free;
  std::vector<VoxelKey> occupied;
};

/// What became of a cloud's points.
struct InsertStats {
  std::size_t points = 0;            ///< points given
  std::size_t non_finite = 0;        ///< skipped: a coordinate NaN or infinite
  std::size_t out_of_range = 0;      ///< skipped: the point (or the origin) outside kKeyLimit
  std::size_t beyond_max_range = 0;  ///< only their free part up to max_range was used
  std::size_t free_voxels = 0;       ///< voxels given a miss
  std::size_t occupied_voxels = 0;   ///< voxels given a hit
};

/// How compute_cloud_update() removes duplicates. Not a result-changing choice (every mode gives
/// the same sets, CloudUpdate.EveryMarkingModeGivesTheSameSets); exposed for that test.
struct CloudUpdateOptions {
  /// Mark voxels in two bitmaps over the cloud's bounding box when it has at most this many
  /// voxels, else in hashed per-brick masks.
  std::size_t max_dense_voxels = std::size_t{1} << 27;
};

/// The voxels a cloud frees and occupies, with OctoMap's insertPointCloud semantics
/// (computeUpdate, no bounding box, discretize = false): for every point within max_range of the
/// origin (or every point if max_range < 0), the voxels the ray passes (for_each_ray_key, the end
/// voxel left out) are free and the end voxel is occupied; a point beyond max_range frees the
/// voxels up to the point at max_range along its ray (as OctoMap computes that point) and
/// occupies nothing. A voxel both passed and hit in the cloud is occupied only. Each voxel is
/// listed once, however many rays pass or end in it.
/// Bad input: points with a non-finite coordinate are skipped (OctoMap would try them and fail),
/// as are points outside kKeyLimit; a point in the origin's voxel (the origin itself among them)
/// occupies that voxel and frees nothing. A non-finite origin or one outside kKeyLimit skips the
/// whole cloud (counted as out_of_range; OctoMap would still occupy the points' voxels). Keys are
/// in no particular order.
InsertStats compute_cloud_update(const Eigen::Vector3f& origin,
                                 std::span<const Eigen::Vector3f> points,
                                 const OccupancyParams& params, CloudUpdate& out,
                                 const CloudUpdateOptions& options = {});

/// Inserts a cloud into a storage: a miss once per free voxel and a hit once per occupied one
/// (compute_cloud_update). Map is TiledOccupancyMap, BrickWindow or DenseVoxelGrid (anything with
/// params() and update(key, delta)); all three end with the same log-odds, bit for bit, and with
/// OctoMap's (tests/map3d). params gives the sensor model; its resolution must be the map's.
/// `scratch` holds the cloud's voxel lists: passing the same one for every cloud of a stream keeps
/// their capacity (millions of keys a scan at 5 cm) instead of growing new lists each time.
template <class Map>
InsertStats insert_point_cloud(Map& map, const Eigen::Vector3f& origin,
                               std::span<const Eigen::Vector3f> points,
                               const OccupancyParams& params, CloudUpdate& scratch) {
  if (params.resolution != map.params().resolution) {
    throw std::invalid_argument("insert_point_cloud: params.resolution is not the map's");
  }
  const InsertStats stats = compute_cloud_update(origin, points, params, scratch);
  for (const VoxelKey& k : scratch.free) map.update(k, params.miss);
  for (const VoxelKey& k : scratch.occupied) map.update(k, params.hit);
  return stats;
}

template <class Map>
InsertStats insert_point_cloud(Map& map, const Eigen::Vector3f& origin,
                               std::span<const Eigen::Vector3f> points,
                               const OccupancyParams& params) {
  CloudUpdate scratch;
  return insert_point_cloud(map, origin, points, params, scratch);
}

}  // namespace burrow::map3d
