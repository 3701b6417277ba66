#pragma once

// Mapping a recorded stream (a bag, a folder of clouds) with the explorer, as a mission maps
// what its sensor sees. A recording carries the sensor's pose only, so the robot-centric window
// follows the sensor's position; the ROS node does the same with live clouds (robot_pose_of) so
// that both build the same map from the same clouds.

#include <cmath>
#include <cstdint>

#include "burrow/control/pose2.h"
#include "burrow/explore/explorer.h"
#include "burrow/map/storage.h"
#include "burrow/sensor/point_cloud.h"
#include "burrow/sensor/stamped_cloud.h"

namespace burrow::explore {

/// The planar pose (x, y, heading of the x axis) of a 3D pose.
inline control::Pose2 planar_pose(const sensor::Pose& p) {
  const Eigen::Vector3d x = p.rotation().col(0);
  return {p.translation().x(), p.translation().y(), std::atan2(x.y(), x.x())};
}

/// The pose the window and the terrain processes are centred on for a recorded cloud.
inline control::Pose2 robot_pose_of(const sensor::StampedCloud& cloud) {
  return planar_pose(cloud.sensor_pose);
}

/// One recorded cloud into the map (the per-cloud step of replay(), and of the ROS node).
inline void integrate_recorded(Explorer& explorer, const sensor::StampedCloud& cloud) {
  explorer.integrate(cloud.points, cloud.sensor_pose, robot_pose_of(cloud), cloud.stamp_s);
}

struct ReplayStats {
  std::int64_t clouds = 0;
  std::int64_t points = 0;
};

/// Integrates every cloud `source` yields, in order.
inline ReplayStats replay(Explorer& explorer, sensor::CloudSource& source) {
  ReplayStats stats;
  sensor::StampedCloud cloud;
  while (source.next(cloud)) {
    integrate_recorded(explorer, cloud);
    ++stats.clouds;
    stats.points += static_cast<std::int64_t>(cloud.points.size());
  }
  return stats;
}

}  // namespace burrow::explore
