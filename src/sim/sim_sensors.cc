#include "burrow/sim/sim_sensors.h"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "burrow/robot/sensor_models.h"

namespace burrow::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Standard normals in pairs from the Box-Muller transform of 53-bit uniforms: written out rather
// than std::normal_distribution, whose algorithm differs between standard libraries, so a seed
// gives the same cloud everywhere.
class GaussianPairs {
 public:
  explicit GaussianPairs(std::uint64_t seed) : rng_(seed) {}
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    constexpr double kScale = 1.0 / 9007199254740992.0;                    // 2^-53
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * kScale;  // (0, 1]
    const double u2 = static_cast<double>(rng_() >> 11) * kScale;          // [0, 1)
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * std::numbers::pi * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

std::vector<Eigen::Vector3f> camera_rays(const robot::RgbdCameraSpec& c) {
  check(c.columns >= 1 && c.rows >= 1, "rgbd camera: columns and rows must be >= 1");
  check(c.horizontal_fov_deg > 0.0 && c.horizontal_fov_deg < 180.0 && c.vertical_fov_deg > 0.0 &&
            c.vertical_fov_deg < 180.0,
        "rgbd camera: fields of view must lie in (0, 180) degrees");
  // Image plane at x = 1: pixel centres at u = (c + 0.5) / columns in (0, 1) map to y from
  // +tan(h/2) (left) to -tan(h/2) (right), rows likewise from the top down.
  const double ty = std::tan(0.5 * c.horizontal_fov_deg * kDeg);
  const double tz = std::tan(0.5 * c.vertical_fov_deg * kDeg);
  std::vector<Eigen::Vector3f> dirs;
  dirs.reserve(static_cast<std::size_t>(c.columns) * static_cast<std::size_t>(c.rows));
  for (int r = 0; r < c.rows; ++r) {
    const double z = tz * (1.0 - 2.0 * (r + 0.5) / c.rows);
    for (int col = 0; col < c.columns; ++col) {
      const double y = ty * (1.0 - 2.0 * (col + 0.5) / c.columns);
      dirs.push_back(Eigen::Vector3d(1.0, y, z).normalized().cast<float>());
    }
  }
  return dirs;
}

std::vector<Eigen::Vector3f> lidar_rays(const robot::LidarSpec& l) {
  check(l.beams >= 1 && l.azimuth_steps >= 1, "lidar: beams and azimuth_steps must be >= 1");
  check(l.vertical_fov_deg > 0.0 && l.vertical_fov_deg <= 180.0,
        "lidar: vertical_fov_deg must lie in (0, 180]");
  std::vector<double> elevations(static_cast<std::size_t>(l.beams), 0.0);
  for (int b = 0; b < l.beams && l.beams > 1; ++b) {
    elevations[static_cast<std::size_t>(b)] =
        (-0.5 + static_cast<double>(b) / (l.beams - 1)) * l.vertical_fov_deg * kDeg;
  }
  std::vector<Eigen::Vector3f> dirs;
  dirs.reserve(static_cast<std::size_t>(l.beams) * static_cast<std::size_t>(l.azimuth_steps));
  // Azimuth outer, beams inner: the order a spinning head fires them.
  for (int a = 0; a < l.azimuth_steps; ++a) {
    const double az = 2.0 * std::numbers::pi * a / l.azimuth_steps;
    for (const double el : elevations) {
      dirs.emplace_back(static_cast<float>(std::cos(el) * std::cos(az)),
                        static_cast<float>(std::cos(el) * std::sin(az)),
                        static_cast<float>(std::sin(el)));
    }
  }
  return dirs;
}

}  // namespace

Scanner::Scanner(const robot::SensorSpec& spec) : spec_(spec) {
  if (const auto error = robot::noise_model(spec).validation_error())
    throw std::invalid_argument(*error);
  directions_ = std::visit(
      [](const auto& s) {
        if constexpr (std::is_same_v<std::decay_t<decltype(s)>, robot::RgbdCameraSpec>) {
          return camera_rays(s);
        } else {
          return lidar_rays(s);
        }
      },
      spec_);
}

double Scanner::rate_hz() const {
  return std::visit([](const auto& s) { return s.rate_hz; }, spec_);
}

sensor::PointCloud Scanner::scan(const World& world, const sensor::Pose& true_sensor_pose,
                                 std::uint64_t seed) const {
  const sensor::NoiseModel noise = robot::noise_model(spec_);
  const double min_range = noise.min_range_m();
  const double max_range = noise.max_range_m();

  const Eigen::Matrix3f rot = true_sensor_pose.linear().cast<float>();
  std::vector<Eigen::Vector3f> world_dirs(directions_.size());
  for (std::size_t k = 0; k < directions_.size(); ++k) world_dirs[k] = rot * directions_[k];
  std::vector<float> distances;
  world.raycast_fan(true_sensor_pose.translation(), world_dirs, max_range, distances);

  sensor::PointCloud cloud;
  cloud.points.reserve(directions_.size());
  GaussianPairs gauss(seed);
  const auto n = std::min(distances.size(), directions_.size());
  const auto* lidar = std::get_if<robot::LidarSpec>(&spec_);
  const bool no_returns = lidar != nullptr && lidar->report_no_returns;
  const auto no_return_range = static_cast<float>(kNoReturnRangeM);
  for (std::size_t k = 0; k < n; ++k) {
    const double r = distances[k];
    if (!(r >= 0.0)) {  // no hit (negative), or NaN
      if (no_returns) cloud.points.push_back(directions_[k] * no_return_range);
      continue;
    }
    const double measured = r + noise.sigma(r) * gauss.next();
    if (no_returns && measured > max_range) {
      cloud.points.push_back(directions_[k] * no_return_range);
      continue;
    }
    if (!(measured >= min_range && measured <= max_range)) continue;
    cloud.points.push_back(directions_[k] * static_cast<float>(measured));
  }
  // Every beam kept (each hit, or no return when those are reported): the scan is organised,
  // firing after firing as lidar_rays orders them.
  if (lidar != nullptr && cloud.points.size() == directions_.size()) {
    cloud.layout = {static_cast<std::uint32_t>(lidar->beams),
                    sensor::ScanLayout::Order::kFiringMajor};
  }
  return cloud;
}

sensor::PointCloud scan(const World& world, const robot::SensorSpec& spec,
                        const sensor::Pose& true_sensor_pose, std::uint64_t seed) {
  return Scanner(spec).scan(world, true_sensor_pose, seed);
}

}  // namespace burrow::sim
