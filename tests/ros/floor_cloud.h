#pragma once

#include "burrow/sensor/stamped_cloud.h"

namespace burrow::ros {

// A sensor 0.5 m above a floor at (x, y), looking down at a 1 m disc of it 1 m ahead (+x): each
// cloud maps a new patch of floor.
inline sensor::StampedCloud floor_cloud(double x, double stamp, double y = 0.0) {
  sensor::StampedCloud c;
  c.stamp_s = stamp;
  c.sensor_pose = sensor::Pose::Identity();
  c.sensor_pose.translation() = Eigen::Vector3d(x, y, 0.5);
  for (int a = -20; a <= 20; ++a) {
    for (int b = -20; b <= 20; ++b) {
      const float px = 0.05f * static_cast<float>(a), py = 0.05f * static_cast<float>(b);
      if (px * px + py * py > 1.0f) continue;
      c.points.points.emplace_back(px + 1.0f, py, -0.5f);
    }
  }
  return c;
}

}  // namespace burrow::ros
