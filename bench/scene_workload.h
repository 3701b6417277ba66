#pragma once

// What the benchmarks do with the standard tunnel scene: fill a storage with it the way a robot
// would (one batch per "cloud", the window following), and the robot positions along the tunnels.

#include <algorithm>
#include <cmath>
#include <vector>

#include "burrow/map/storage.h"
#include "burrow/sim/tunnel_scene.h"

namespace burrow::bench {

// Up to `count` cells along the tunnel centrelines, `spacing_m` apart.
inline std::vector<map::CellIndex> positions_along_tunnels(const sim::TunnelScene& scene,
                                                           double spacing_m, int count) {
  std::vector<map::CellIndex> path;
  double since = spacing_m;
  for (const auto& line : scene.tunnels) {
    for (std::size_t k = 1; k < line.size(); ++k) {
      since += std::hypot(line[k].x - line[k - 1].x, line[k].y - line[k - 1].y);
      if (since >= spacing_m) {
        since = 0.0;
        path.push_back(scene.geometry.index_of(line[k]));
        if (static_cast<int>(path.size()) >= count) return path;
      }
    }
  }
  return path;
}

// Fuses the whole scene into `s` in batches of `batch_size` cells, the window moved to each
// batch first. `timed` wraps each fuse_all call (for insertion timings) and returns its seconds.
template <map::ElevationStorage S, class Timed>
double fill_with_scene(S& s, const sim::TunnelScene& scene, std::size_t batch_size, Timed&& timed) {
  std::vector<map::CellMeasurement> batch;
  double seconds = 0.0;
  for (std::size_t k0 = 0; k0 < scene.cells.size(); k0 += batch_size) {
    const std::size_t k1 = std::min(scene.cells.size(), k0 + batch_size);
    batch.clear();
    for (std::size_t k = k0; k < k1; ++k) {
      batch.push_back({scene.cells[k], {scene.values[k].height, scene.values[k].variance}});
    }
    s.update_window(scene.cells[(k0 + k1) / 2]);
    seconds += timed([&] { s.fuse_all(batch); });
  }
  return seconds;
}

}  // namespace burrow::bench
