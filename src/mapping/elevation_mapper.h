#pragma once

// ElevationMapper: depth clouds and their sensor poses in, a 2.5D elevation map out, with
// nothing of terrain or exploration. Per cloud it
//   1. judges the pose (sensor::PoseGuard): a rejected cloud changes nothing;
//   2. moves the robot-centric window to the robot (the cache of references the storage keeps
//      over it, so the cloud's cells are written through it);
//   3. turns the cloud into one height measurement per cell (sensor::HeightMeasurementBuilder:
//      the noise model and the surface filter);
//   4. fuses them into the map (map::fuse_cloud: the paper's equations (1)-(2) and the conflict
//      rule).
// The explorer maps through one (explore::Explorer), as do `burrow map` and the ROS node.
//
//   burrow::ElevationMapper mapper;                        // TiledTree, 0.075 m, the defaults
//   mapper.integrate(cloud, sensor_pose);                  // window centred under the sensor
//   const burrow::ElevationMap& map = mapper.map();
//   std::optional<burrow::map::Cell> c = map.find(map.geometry().index_of(1.0, 2.0));

#include <cstdint>
#include <optional>
#include <span>

#include "burrow/map/elevation_map.h"
#include "burrow/map/fusion.h"
#include "burrow/map/storage.h"
#include "burrow/map/storage_kind.h"
#include "burrow/mapping/timing_clock.h"
#include "burrow/sensor/cloud_to_measurements.h"
#include "burrow/sensor/noise_model.h"
#include "burrow/sensor/point_cloud.h"
#include "burrow/sensor/pose_guard.h"

namespace burrow::mapping {

struct MapperConfig {
  /// The map's cell size, metres.
  double resolution_m = map::kDefaultResolution;
  /// Which storage holds the map (map/storage_kind.h). TiledTree: the smallest and fastest.
  map::StorageKind storage = map::StorageKind::kTiled;
  /// The robot-centric window the storage caches.
  map::WindowConfig window;
  /// Cloud -> per-cell measurements: the sensor's noise and the surface filter.
  sensor::NoiseModel noise;
  sensor::SurfaceFilterConfig surface_filter;
  /// How measurements are fused (the conflict rule).
  map::FusionConfig fusion;
  /// Poses refused (non-finite, not rigid, too far, jumping, going back in time).
  sensor::PoseGuardConfig pose_guard;
  /// The clock of last_timings().
  TimingClock timing_clock = TimingClock::kWall;
};

/// Throws std::invalid_argument naming the first unusable field.
void validate(const MapperConfig& config);

/// What one integrate() took, milliseconds on the config's clock (0 for a refused cloud).
struct MappingTimings {
  double window_ms = 0.0;
  double insert_ms = 0.0;  ///< measurements built and fused
};

class ElevationMapper {
 public:
  /// An empty map. Throws std::invalid_argument for an unusable config.
  explicit ElevationMapper(const MapperConfig& config = {});
  /// Goes on mapping into `map` (a loaded one, say); its resolution must be the config's, and
  /// config().storage becomes its kind.
  ElevationMapper(const MapperConfig& config, map::ElevationMap map);

  /// One cloud (its points, read in place), in the sensor frame, taken at `sensor_pose` (map frame)
  /// at `time_s`; the window is centred on `robot_xy` (the robot's position in the map frame;
  /// unset: under the sensor). Returns the pose guard's verdict: a refused cloud changes nothing
  /// and says why. Throws std::invalid_argument when the window's centre lies outside the map's
  /// index range.
  sensor::PoseCheck integrate(sensor::PointSpan cloud, const sensor::Pose& sensor_pose,
                              std::optional<map::Point2> robot_xy = std::nullopt,
                              double time_s = 0.0) {
    return integrate(cloud, {}, sensor_pose, robot_xy, time_s);
  }
  /// The same for a cloud whose order `layout` gives (an organised lidar scan).
  sensor::PoseCheck integrate(sensor::PointSpan cloud, sensor::ScanLayout layout,
                              const sensor::Pose& sensor_pose,
                              std::optional<map::Point2> robot_xy = std::nullopt,
                              double time_s = 0.0);
  sensor::PoseCheck integrate(const sensor::PointCloud& cloud, const sensor::Pose& sensor_pose,
                              std::optional<map::Point2> robot_xy = std::nullopt,
                              double time_s = 0.0) {
    return integrate(sensor::PointSpan(cloud.points), cloud.layout, sensor_pose, robot_xy, time_s);
  }

  const map::ElevationMap& map() const { return map_; }
  /// For what the mapper itself does not do (load a file into it, clear it).
  map::ElevationMap& map() { return map_; }
  const MapperConfig& config() const { return config_; }

  /// The last integrate(): its measurements (none when it refused the pose; valid until the next
  /// integrate()), the builder's counts and the time it took.
  std::span<const map::CellMeasurement> last_measurements() const { return last_measurements_; }
  const sensor::MeasurementStats& last_stats() const { return last_stats_; }
  const MappingTimings& last_timings() const { return last_timings_; }
  /// Measurements fused under the conflict rule so far (map::FusionConfig).
  std::int64_t fusion_conflicts() const { return fusion_conflicts_; }
  const sensor::PoseGuard& pose_guard() const { return guard_; }
  sensor::PoseGuard& pose_guard() { return guard_; }

 private:
  MapperConfig config_;
  map::ElevationMap map_;
  sensor::HeightMeasurementBuilder builder_;
  sensor::PoseGuard guard_;
  std::span<const map::CellMeasurement> last_measurements_;
  sensor::MeasurementStats last_stats_;
  MappingTimings last_timings_;
  std::int64_t fusion_conflicts_ = 0;
};

}  // namespace burrow::mapping

namespace burrow {
using map::ElevationMap;
using mapping::ElevationMapper;
}  // namespace burrow
