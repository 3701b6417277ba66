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
// Every storage gives the same map, hence the same layers and the same decisions.

#include <chrono>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "control/pose2.h"
#include "explore/config.h"
#include "explore/exploration_core.h"
#include "map/fusion.h"
#include "map/storage.h"
#include "map/storage_kind.h"
#include "sensor/cloud_to_measurements.h"
#include "sensor/point_cloud.h"
#include "sensor/pose_guard.h"

namespace burrow::explore {

template <map::ElevationStorage Storage>
class Explorer {
 public:
  // The explorer owns the map. Throws std::invalid_argument when the config is invalid or the
  // storage's resolution differs from config.terrain.resolution.
  Explorer(const ExplorerConfig& config, Storage storage)
      : storage_(std::move(storage)),
        builder_(storage_.geometry(), config.noise, config.surface_filter),
        core_(config, storage_.geometry()),
        guard_(config.pose_guard),
        config_surface_height_m_(config.surface_filter.sensor_height_m) {}
  // A fresh storage with the config's resolution and window.
  explicit Explorer(const ExplorerConfig& config)
      : Explorer(config, Storage(map::MapGeometry(config.terrain.resolution), config.window)) {}

  // One cloud: `sensor_pose` is the estimated sensor pose in the map frame, `robot` the
  // estimated robot pose (its cell centres the window), `time_s` the cloud's time. The pose
  // guard judges the pose first: a rejected cloud changes nothing (map, window, layers, memory)
  // and the returned check says why; it is counted in pose_guard().stats().
  sensor::PoseCheck integrate(const sensor::PointCloud& cloud, const sensor::Pose& sensor_pose,
                              const control::Pose2& robot, double time_s) {
    last_measurements_ = {};
    if (!(std::isfinite(robot.x) && std::isfinite(robot.y) && std::isfinite(robot.yaw))) {
      // The sensor pose may be fine while the robot's is not: judge the pair as one.
      sensor::Pose bad = sensor_pose;
      bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
      return guard_.check(bad, time_s);
    }
    sensor::PoseCheck check = guard_.check(sensor_pose, time_s);
    if (!check.accepted()) return check;
    const TimingClock clock = core_.config().timing_clock;
    const double t0 = timing_stamp_ms(clock);
    // The window first, so that the cloud's cells are written through the cache.
    if (auto cell = storage_.geometry().try_index_of(robot.x, robot.y)) {
      storage_.update_window(*cell);
    } else {
      throw std::invalid_argument("Explorer::integrate: robot position outside the map");
    }
    const double t1 = timing_stamp_ms(clock);
    const sensor::MeasurementBatch& batch = builder_.build(cloud, sensor_pose, storage_);
    fusion_conflicts_ += map::fuse_cloud(storage_, batch.measurements, core_.config().fusion);
    const double t2 = timing_stamp_ms(clock);
    last_stats_ = batch.stats;
    last_measurements_ = batch.measurements;
    core_.record_map_update(t1 - t0, t2 - t1);
    const auto view = storage_.view(storage_.window());
    // The base's height from the sensor's: what the surface filter takes it to be too.
    core_.process(view, robot, time_s, sensor_pose.translation().z() - config_surface_height_m_);
    // Only the cells this cloud wrote can have become known.
    map::CellBox written{};
    for (const map::CellMeasurement& m : batch.measurements) {
      written = written.united(map::CellBox::single(m.index));
    }
    core_.forget_closed_frontiers([this](map::CellIndex c) { return storage_.is_known(c); },
                                  written);
    return check;
  }

  Decision decide(const control::Pose2& robot, double time_s) {
    return core_.decide(robot, time_s);
  }
  control::Twist command(const control::Pose2& robot) { return core_.command(robot); }
  // See ExplorationCore::report_blocked.
  void report_blocked(const control::Pose2& robot, bool forward = true) {
    core_.report_blocked(robot, forward);
  }

  // See ExplorationCore::restore_memory.
  void restore_memory(ExplorerMemory memory) { core_.restore_memory(std::move(memory)); }

  bool finished() const { return core_.finished(); }
  const Storage& map() const { return storage_; }
  const ExplorationCore& core() const { return core_; }
  const sensor::MeasurementStats& last_measurement_stats() const { return last_stats_; }
  // The measurements the last integrate() fused (none when it refused the pose), valid until
  // the next integrate().
  std::span<const map::CellMeasurement> last_measurements() const { return last_measurements_; }
  // Measurements fused under the conflict rule so far (map::FusionConfig).
  std::int64_t fusion_conflicts() const { return fusion_conflicts_; }
  const sensor::PoseGuard& pose_guard() const { return guard_; }
  sensor::PoseGuard& pose_guard() { return guard_; }

  // Shortcuts into core().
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
  Storage storage_;
  sensor::HeightMeasurementBuilder builder_;
  ExplorationCore core_;
  sensor::MeasurementStats last_stats_;
  std::span<const map::CellMeasurement> last_measurements_;
  sensor::PoseGuard guard_;
  std::int64_t fusion_conflicts_ = 0;
  double config_surface_height_m_;
};

// Builds the storage of kind `kind` (with config's resolution and window) and an explorer over
// it, and returns f(explorer): run-time choice of storage, compile-time algorithms.
template <class F>
decltype(auto) with_explorer(map::StorageKind kind, const ExplorerConfig& config, F&& f) {
  return map::with_storage(kind, map::MapGeometry(config.terrain.resolution), config.window,
                           [&](auto& storage) -> decltype(auto) {
                             using S = std::remove_cvref_t<decltype(storage)>;
                             Explorer<S> explorer(config, std::move(storage));
                             return f(explorer);
                           });
}

}  // namespace burrow::explore
