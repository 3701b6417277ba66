#pragma once

// A 2.5D tunnel world to scan: the floor of a TunnelScene, walls where the floor ends, and a
// ceiling at a fixed height above the floor. Rays are marched through it, which is exact enough
// for a floor that varies slowly and cheap enough for the demo. (Mesh worlds come with the
// simulator proper.)

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "sensor/point_cloud.h"
#include "sim/tunnel_scene.h"

namespace burrow::sim {

// A pinhole-like depth camera: a grid of rays over the field of view. Sensor frame: x forward,
// y left, z up.
struct DepthCameraModel {
  double horizontal_fov_deg = 87.0;  // the Intel RealSense D435
  double vertical_fov_deg = 58.0;
  int columns = 160;
  int rows = 100;
  double min_range_m = 0.2;
  double max_range_m = 10.0;
  double range_noise_per_m2 = 0.002;  // standard deviation k r^2 (structured light)
};

class TunnelWorld {
 public:
  TunnelWorld(const TunnelScene& scene, double ceiling_height_m = 2.7);

  bool is_floor(map::CellIndex c) const;
  // Floor height under (x, y), when (x, y) is inside a tunnel.
  std::optional<double> floor_height(double x, double y) const;
  double ceiling_height() const { return ceiling_; }

  // First surface hit by the ray from `origin` along unit `dir`, within [0, max_range].
  std::optional<Eigen::Vector3d> raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                         double max_range) const;

  // One depth image as a cloud in the sensor frame, with range noise from `seed`.
  sensor::PointCloud scan(const sensor::Pose& sensor_pose, const DepthCameraModel& camera,
                          std::uint64_t seed) const;

 private:
  map::MapGeometry geometry_;
  map::CellBox box_;
  std::vector<std::uint8_t> floor_;  // 1 where the cell is tunnel floor, over box_
  std::vector<float> height_;
  double ceiling_;
};

}  // namespace burrow::sim
