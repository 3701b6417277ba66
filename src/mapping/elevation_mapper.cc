#include "burrow/mapping/elevation_mapper.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace burrow::mapping {

void validate(const MapperConfig& c) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("MapperConfig: " + what);
  };
  if (!(std::isfinite(c.resolution_m) && c.resolution_m > 0.0)) {
    fail("resolution_m must be finite and positive, got " + std::to_string(c.resolution_m));
  }
  (void)map::storage_name(c.storage);  // throws for a value outside the enum
  if (!(std::isfinite(c.window.half_extent_m) && c.window.half_extent_m >= 0.0)) {
    fail("window.half_extent_m must be finite and >= 0, got " +
         std::to_string(c.window.half_extent_m));
  }
  map::validate(c.fusion);
  if (auto e = c.noise.validation_error()) fail(*e);
  if (auto e = c.surface_filter.validation_error()) fail(*e);
  if (auto e = c.pose_guard.validation_error()) fail(*e);
  if (c.timing_clock != TimingClock::kWall && c.timing_clock != TimingClock::kThreadCpu) {
    fail("timing_clock is not a TimingClock (" + std::to_string(static_cast<int>(c.timing_clock)) +
         ")");
  }
}

namespace {

const MapperConfig& validated(const MapperConfig& c) {
  validate(c);
  return c;
}

}  // namespace

ElevationMapper::ElevationMapper(const MapperConfig& config)
    : ElevationMapper(config,
                      map::ElevationMap(validated(config).storage,
                                        map::MapGeometry(config.resolution_m), config.window)) {}

ElevationMapper::ElevationMapper(const MapperConfig& config, map::ElevationMap map)
    : config_(validated(config)),
      map_(std::move(map)),
      builder_(map_.geometry(), config.noise, config.surface_filter),
      guard_(config.pose_guard) {
  config_.storage = map_.kind();
  if (!(map_.geometry() == map::MapGeometry(config.resolution_m))) {
    throw std::invalid_argument(
        "ElevationMapper: the map's resolution (" + std::to_string(map_.geometry().resolution()) +
        " m) differs from the config's (" + std::to_string(config.resolution_m) + " m)");
  }
}

sensor::PoseCheck ElevationMapper::integrate(sensor::PointSpan cloud, sensor::ScanLayout layout,
                                             const sensor::Pose& sensor_pose,
                                             std::optional<map::Point2> robot_xy, double time_s) {
  last_measurements_ = {};
  last_timings_ = {};
  const map::Point2 centre =
      robot_xy.value_or(map::Point2{sensor_pose.translation().x(), sensor_pose.translation().y()});
  if (!(std::isfinite(centre.x) && std::isfinite(centre.y))) {
    // The sensor pose may be fine while the robot's is not: the guard judges the pair as one.
    sensor::Pose bad = sensor_pose;
    bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
    return guard_.check(bad, time_s);
  }
  sensor::PoseCheck check = guard_.check(sensor_pose, time_s);
  if (!check.accepted()) return check;
  const double t0 = timing_stamp_ms(config_.timing_clock);
  // The window first, so that the cloud's cells are written through the cache.
  const std::optional<map::CellIndex> cell = map_.geometry().try_index_of(centre.x, centre.y);
  if (!cell)
    throw std::invalid_argument("ElevationMapper::integrate: robot position outside the map");
  map_.update_window(*cell);
  const double t1 = timing_stamp_ms(config_.timing_clock);
  map_.visit([&](auto& storage) {
    const sensor::MeasurementBatch& batch = builder_.build(cloud, sensor_pose, storage, layout);
    fusion_conflicts_ +=
        static_cast<std::int64_t>(map::fuse_cloud(storage, batch.measurements, config_.fusion));
    last_stats_ = batch.stats;
    last_measurements_ = batch.measurements;
  });
  const double t2 = timing_stamp_ms(config_.timing_clock);
  last_timings_ = {t1 - t0, t2 - t1};
  return check;
}

}  // namespace burrow::mapping
