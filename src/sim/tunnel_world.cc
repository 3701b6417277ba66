#include "sim/tunnel_world.h"

#include <cmath>
#include <numbers>
#include <random>

namespace burrow::sim {

TunnelWorld::TunnelWorld(const TunnelScene& scene, double ceiling_height_m)
    : geometry_(scene.geometry), ceiling_(ceiling_height_m) {
  for (const auto& c : scene.cells) box_ = box_.united(map::CellBox::single(c));
  const auto n = static_cast<std::size_t>(box_.cells());
  floor_.assign(n, 0);
  height_.assign(n, 0.0f);
  for (std::size_t k = 0; k < scene.cells.size(); ++k) {
    const auto& c = scene.cells[k];
    const auto off = static_cast<std::size_t>((std::int64_t{c.i} - box_.min.i) * box_.cols() +
                                              (c.j - box_.min.j));
    floor_[off] = 1;
    height_[off] = scene.values[k].height;
  }
}

bool TunnelWorld::is_floor(map::CellIndex c) const {
  if (!box_.contains(c)) return false;
  return floor_[static_cast<std::size_t>((std::int64_t{c.i} - box_.min.i) * box_.cols() +
                                         (c.j - box_.min.j))] != 0;
}

std::optional<double> TunnelWorld::floor_height(double x, double y) const {
  const auto c = geometry_.try_index_of(x, y);
  if (!c || !is_floor(*c)) return std::nullopt;
  return tunnel_floor_height(x, y);
}

std::optional<Eigen::Vector3d> TunnelWorld::raycast(const Eigen::Vector3d& origin,
                                                    const Eigen::Vector3d& dir,
                                                    double max_range) const {
  // March in steps of a third of a cell; refine the floor and ceiling crossings by bisection.
  const double step = geometry_.resolution() / 3.0;
  auto inside = [&](const Eigen::Vector3d& p, double& floor) {
    const auto f = floor_height(p.x(), p.y());
    if (!f) return false;
    floor = *f;
    return p.z() > floor && p.z() < floor + ceiling_;
  };
  double floor = 0.0;
  if (!inside(origin, floor)) return std::nullopt;  // the sensor is inside rock
  double t_prev = 0.0;
  for (double t = step; t <= max_range; t += step) {
    const Eigen::Vector3d p = origin + t * dir;
    if (inside(p, floor)) {
      t_prev = t;
      continue;
    }
    // Left free space between t_prev and t: bisect for the surface.
    double a = t_prev, b = t;
    for (int k = 0; k < 12; ++k) {
      const double m = 0.5 * (a + b);
      double f = 0.0;
      if (inside(origin + m * dir, f)) {
        a = m;
      } else {
        b = m;
      }
    }
    return origin + b * dir;
  }
  return std::nullopt;
}

sensor::PointCloud TunnelWorld::scan(const sensor::Pose& sensor_pose,
                                     const DepthCameraModel& camera, std::uint64_t seed) const {
  sensor::PointCloud cloud;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double deg = std::numbers::pi / 180.0;
  const Eigen::Vector3d origin = sensor_pose.translation();
  const Eigen::Matrix3d rot = sensor_pose.rotation();
  for (int r = 0; r < camera.rows; ++r) {
    const double el = (0.5 - (r + 0.5) / camera.rows) * camera.vertical_fov_deg * deg;
    for (int c = 0; c < camera.columns; ++c) {
      const double az = (0.5 - (c + 0.5) / camera.columns) * camera.horizontal_fov_deg * deg;
      const Eigen::Vector3d d_sensor =
          Eigen::Vector3d(1.0, std::tan(az), std::tan(el)).normalized();
      const auto hit = raycast(origin, rot * d_sensor, camera.max_range_m);
      if (!hit) continue;
      const double range = (*hit - origin).norm();
      if (range < camera.min_range_m) continue;
      const double noisy = range + noise(rng) * camera.range_noise_per_m2 * range * range;
      cloud.points.push_back((d_sensor * noisy).cast<float>());
    }
  }
  return cloud;
}

}  // namespace burrow::sim
