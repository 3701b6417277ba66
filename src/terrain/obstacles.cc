#include "burrow/terrain/obstacles.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "burrow/map/cpu_dispatch.h"

namespace burrow::terrain::detail {

BURROW_ROW_KERNEL
void grow_row(const double* squared, const std::uint8_t* traversable, std::int32_t n,
              double resolution, std::int64_t limit, float* distance, std::uint8_t* grown) {
  const auto lim = static_cast<double>(limit);  // squared distances are whole numbers
  // Two loops: each vectorises on its own, the fused one does not. (A table of the square roots
  // of small squared distances, looked up per cell, measured slower than the vectorised root.)
  for (std::int32_t j = 0; j < n; ++j) {
    // sqrt(+inf) = +inf: cells with no untraversable cell in the box.
    distance[j] = static_cast<float>(std::sqrt(squared[j]) * resolution);
  }
  for (std::int32_t j = 0; j < n; ++j) {
    const int near = squared[j] <= lim;
    const int is_known = traversable[j] != kUnknown;
    // known: kUntraversable near an obstacle, else kTraversable; unknown: kUnknown.
    grown[j] = static_cast<std::uint8_t>(kUnknown - is_known * (1 + near));
  }
}

BURROW_ROW_KERNEL
void cost_row(const float* distance, const std::uint8_t* grown, const std::uint8_t* traversable,
              std::int32_t n, const TerrainConfig& config, float* cost) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const double w = config.cost_weight;
  const double l = config.influence_distance;
  const bool enabled = w > 0.0 && l > 0.0;
  // Most cells lie beyond the influence distance, where the cost is exactly 0 (d / l >= 1, so
  // t = 0 and w * t * t = +0): blocks without a node closer than that skip the divisions.
  constexpr std::int32_t kBlock = 16;
  for (std::int32_t b = 0; b < n; b += kBlock) {
    const std::int32_t e = std::min(n, b + kBlock);
    int near = 0;
    for (std::int32_t j = b; j < e; ++j) {
      near |= (grown[j] == kTraversable) & (static_cast<double>(distance[j]) < l);
    }
    if (!(near && enabled)) {
      for (std::int32_t j = b; j < e; ++j) {
        const bool node = (traversable[j] != kUnknown) & (grown[j] == kTraversable);
        cost[j] = node ? 0.0f : kNaN;
      }
      continue;
    }
    for (std::int32_t j = b; j < e; ++j) {
      // obstacle_cost() without its branches (same operations, so the same bits).
      const double t = std::max(0.0, 1.0 - static_cast<double>(distance[j]) / l);
      const auto c = static_cast<float>(w * t * t);
      const bool node = (traversable[j] != kUnknown) & (grown[j] == kTraversable);
      cost[j] = node ? c : kNaN;
    }
  }
}

}  // namespace burrow::terrain::detail
