#pragma once

// The exploration loop of the paper (section 3, Figure 2) over one map storage:
//   integrate(cloud)  mapping: the window follows the robot, the cloud's per-cell measurements
//                     are fused (equations (1)-(2)), and the terrain processes run over the
//                     window: traversability, growing, cost map, frontiers, clusters;
//   decide()          exploration: a new goal when the path is finished or T_exp has elapsed,
//                     the representative with the cheapest A* path (budget 20 000 expansions);
//                     beyond the paper, a remembered frontier over the route graph when no goal
//                     in the window is reachable; the mission ends when none is reachable at all;
//   command()         path following: the velocity command towards the current waypoint.
//
// Every storage gives the same map, hence the same layers and the same decisions. The map is
// a map::ElevationMap: the storage is chosen at run time, the algorithms run on it as its own
// type (map::ElevationMap::visit).

#include <chrono>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "burrow/control/pose2.h"
#include "burrow/explore/config.h"
#include "burrow/explore/exploration_core.h"
#include "burrow/map/elevation_map.h"
#include "burrow/map/fusion.h"
#include "burrow/map/storage.h"
#include "burrow/map/storage_kind.h"
#include "burrow/mapping/elevation_mapper.h"
#include "burrow/sensor/cloud_to_measurements.h"
#include "burrow/sensor/point_cloud.h"
#include "burrow/sensor/pose_guard.h"

namespace burrow::explore {

class Explorer {
 public:
  /// The explorer owns the map: `map` (any storage, map::ElevationMap), or a new one of kind
  /// `storage` with the config's resolution and window. Throws std::invalid_argument when the
  /// config is invalid or the map's resolution differs from config.terrain.resolution.
  Explorer(const ExplorerConfig& config, map::ElevationMap map)
      : core_(config, map.geometry()), mapper_(mapper_config(config), std::move(map)) {}
  explicit Explorer(const ExplorerConfig& config,
                    map::StorageKind storage = map::StorageKind::kTiled)
      : Explorer(config, map::ElevationMap(storage, map::MapGeometry(config.terrain.resolution),
                                           config.window)) {}

  /// One cloud: `sensor_pose` is the estimated sensor pose in the map frame, `robot` the
  /// estimated robot pose (its cell centres the window), `time_s` the cloud's time. The mapper
  /// maps it (mapping::ElevationMapper: pose guard, window, measurements, fusion); a refused
  /// pose changes nothing (map, window, layers, memory) and the returned check says why; it is
  /// counted in pose_guard().stats(). Then the terrain processes run over the window.
  sensor::PoseCheck integrate(const sensor::PointCloud& cloud, const sensor::Pose& sensor_pose,
                              const control::Pose2& robot, double time_s) {
    const map::Point2 centre = std::isfinite(robot.yaw)
                                   ? map::Point2{robot.x, robot.y}
                                   : map::Point2{std::numeric_limits<double>::quiet_NaN(), 0.0};
    sensor::PoseCheck check = mapper_.integrate(cloud, sensor_pose, centre, time_s);
    if (!check.accepted()) return check;
    core_.record_map_update(mapper_.last_timings().window_ms, mapper_.last_timings().insert_ms);
    // Only the cells this cloud wrote can have become known.
    map::CellBox written{};
    for (const map::CellMeasurement& m : mapper_.last_measurements()) {
      written = written.united(map::CellBox::single(m.index));
    }
    mapper_.map().visit([&](const auto& storage) {
      const auto view = storage.view(storage.window());
      // The base's height from the sensor's: what the surface filter takes it to be too.
      core_.process(
          view, robot, time_s,
          sensor_pose.translation().z() - mapper_.config().surface_filter.sensor_height_m);
      core_.forget_closed_frontiers([&](map::CellIndex c) { return storage.is_known(c); }, written);
    });
    return check;
  }

  Decision decide(const control::Pose2& robot, double time_s) {
    return core_.decide(robot, time_s);
  }
  control::Twist command(const control::Pose2& robot) { return core_.command(robot); }
  /// See ExplorationCore::report_blocked.
  void report_blocked(const control::Pose2& robot, bool forward = true) {
    core_.report_blocked(robot, forward);
  }

  /// See ExplorationCore::restore_memory.
  void restore_memory(ExplorerMemory memory) { core_.restore_memory(std::move(memory)); }

  bool finished() const { return core_.finished(); }
  const map::ElevationMap& map() const { return mapper_.map(); }
  const mapping::ElevationMapper& mapper() const { return mapper_; }
  const ExplorationCore& core() const { return core_; }
  const sensor::MeasurementStats& last_measurement_stats() const { return mapper_.last_stats(); }
  /// The measurements the last integrate() fused (none when it refused the pose), valid until
  /// the next integrate().
  std::span<const map::CellMeasurement> last_measurements() const {
    return mapper_.last_measurements();
  }
  /// Measurements fused under the conflict rule so far (map::FusionConfig).
  std::int64_t fusion_conflicts() const { return mapper_.fusion_conflicts(); }
  const sensor::PoseGuard& pose_guard() const { return mapper_.pose_guard(); }
  sensor::PoseGuard& pose_guard() { return mapper_.pose_guard(); }

  /// Shortcuts into core().
  const terrain::TerrainLayers& layers() const { return core_.layers(); }
  const std::vector<terrain::FrontierCluster>& clusters() const { return core_.clusters(); }
  const std::vector<map::Point2>& path() const { return core_.path(); }
  const std::vector<Decision>& goals() const { return core_.goals(); }
  std::int64_t decision_count() const { return core_.decision_count(); }
  std::int64_t local_budget_hits() const { return core_.local_budget_hits(); }
  int given_up_retries() const { return core_.given_up_retries(); }
  const FrontierMemory& memory() const { return core_.memory(); }
  const RouteGraph& route_graph() const { return core_.route_graph(); }
  const StepTimings& timings() const { return core_.timings(); }

 private:
  ExplorationCore core_;  ///< first: it validates the config
  mapping::ElevationMapper mapper_;
};

}  // namespace burrow::explore
