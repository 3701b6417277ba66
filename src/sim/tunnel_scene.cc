#include "burrow/sim/tunnel_scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "burrow/map/checksum.h"

namespace burrow::sim {
namespace {

// A uniform bit set over the square, to rasterise each cell exactly once.
class CellSet {
 public:
  explicit CellSet(std::int32_t side)
      : side_(side), bits_((static_cast<std::size_t>(side) * side + 63) / 64, 0) {}
  bool insert(std::int32_t i, std::int32_t j) {
    if (i < 0 || j < 0 || i >= side_ || j >= side_) return false;
    const std::size_t k = static_cast<std::size_t>(i) * side_ + j;
    const std::uint64_t bit = std::uint64_t{1} << (k & 63);
    if (bits_[k >> 6] & bit) return false;
    bits_[k >> 6] |= bit;
    return true;
  }

 private:
  std::int32_t side_;
  std::vector<std::uint64_t> bits_;
};

}  // namespace

double tunnel_floor_height(double x, double y) {
  // Gentle undulation and a slope, like a mine floor that follows a seam.
  return 0.6 * std::sin(x / 37.0) + 0.4 * std::cos(y / 23.0) + 0.3 * std::sin((x + y) / 11.0) +
         0.002 * x;
}

TunnelScene make_tunnel_scene(const TunnelSceneConfig& config) {
  if (!(config.size_m > 20.0) || !(config.tunnel_length_m > 0.0) || !(config.min_width_m > 0.0) ||
      config.max_width_m < config.min_width_m) {
    throw std::invalid_argument("tunnel scene: size must exceed 20 m, widths 0 < min <= max");
  }
  TunnelScene scene{map::MapGeometry(config.resolution), {}, {}, {}, 0.0};
  std::mt19937_64 rng(config.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> turn(0.0, 0.06);

  const double margin = config.max_width_m + 2.0;
  const double lo = margin, hi = config.size_m - margin;
  const std::int32_t side = scene.geometry.cells_for(config.size_m);
  CellSet seen(side);

  auto rasterise_disc = [&](map::Point2 c, double radius) {
    const double r = scene.geometry.resolution();
    const auto i0 = static_cast<std::int32_t>(std::floor((c.x - radius) / r));
    const auto i1 = static_cast<std::int32_t>(std::floor((c.x + radius) / r));
    const auto j0 = static_cast<std::int32_t>(std::floor((c.y - radius) / r));
    const auto j1 = static_cast<std::int32_t>(std::floor((c.y + radius) / r));
    for (std::int32_t i = i0; i <= i1; ++i) {
      for (std::int32_t j = j0; j <= j1; ++j) {
        const map::Point2 p = scene.geometry.centre_of({i, j});
        const double dx = p.x - c.x, dy = p.y - c.y;
        if (dx * dx + dy * dy > radius * radius) continue;
        if (!seen.insert(i, j)) continue;
        const std::uint64_t key =
            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
            static_cast<std::uint32_t>(j);
        const std::uint64_t h = map::mix64(key ^ config.seed);
        const double offset = static_cast<double>(h >> 11) * 0x1.0p-53 * 1e-3;
        const double var = 1e-4 * (1.0 + static_cast<double>(h & 0xff) / 256.0);
        scene.cells.push_back({i, j});
        scene.values.push_back(
            {static_cast<float>(tunnel_floor_height(p.x, p.y) + offset), static_cast<float>(var)});
      }
    }
  };

  double total = 0.0;
  while (total < config.tunnel_length_m) {
    // The first tunnel starts at the centre; the others branch off a tunnel already dug, so the
    // scene is one connected network with junctions.
    map::Point2 p{config.size_m / 2.0, config.size_m / 2.0};
    if (!scene.tunnels.empty()) {
      const auto& from = scene.tunnels[std::uniform_int_distribution<std::size_t>(
          0, scene.tunnels.size() - 1)(rng)];
      p = from[std::uniform_int_distribution<std::size_t>(0, from.size() - 1)(rng)];
    }
    double heading = uni(rng) * 2.0 * std::numbers::pi;
    const double length = std::min(150.0 + uni(rng) * 450.0, config.tunnel_length_m - total + 1.0);
    const double phase = uni(rng) * 100.0;
    std::vector<map::Point2> line{p};
    for (double s = 0.0; s < length; s += 1.0) {
      heading += turn(rng);
      map::Point2 q{p.x + std::cos(heading), p.y + std::sin(heading)};
      if (q.x < lo || q.x > hi || q.y < lo || q.y > hi) {
        // Turn back into the square instead of leaving it.
        heading += std::numbers::pi / 2.0;
        q = {std::clamp(p.x + std::cos(heading), lo, hi),
             std::clamp(p.y + std::sin(heading), lo, hi)};
      }
      p = q;
      line.push_back(p);
    }
    for (std::size_t k = 1; k < line.size(); ++k) {
      const double w =
          config.min_width_m + (config.max_width_m - config.min_width_m) *
                                   (0.5 + 0.5 * std::sin((phase + static_cast<double>(k)) / 17.0));
      // Discs every 0.25 m along the segment give a band of (almost exactly) width w.
      for (int t = 0; t < 4; ++t) {
        const double a = t / 4.0;
        rasterise_disc({line[k - 1].x + a * (line[k].x - line[k - 1].x),
                        line[k - 1].y + a * (line[k].y - line[k - 1].y)},
                       w / 2.0);
      }
    }
    total += length;
    scene.tunnels.push_back(std::move(line));
  }
  scene.centreline_length_m = total;
  return scene;
}

}  // namespace burrow::sim
