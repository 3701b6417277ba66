#include "terrain/gap_bridging.h"

#include <algorithm>
#include <cmath>

namespace burrow::terrain::detail {

bool bridges(float a, float b, std::int32_t unknown, const TerrainConfig& config) {
  if (unknown < 1 || unknown > config.bridge_max_gap_cells) return false;
  const double rise = std::abs(double{a} - double{b});
  return rise <= std::min(config.bridge_max_rise, config.g_max * (unknown + 1));
}

void bridge_row(const float* h, const std::uint8_t* known, std::uint8_t* traversable,
                std::int32_t n, const TerrainConfig& config) {
  std::int32_t last = -1;  // the last known cell so far
  for (std::int32_t j = 0; j < n; ++j) {
    if (!known[j]) continue;
    const std::int32_t gap = j - last - 1;
    if (last >= 0 && gap > 0 && traversable[last] == kTraversable &&
        traversable[j] == kTraversable && bridges(h[last], h[j], gap, config)) {
      std::fill(traversable + last + 1, traversable + j, kBridged);
    }
    last = j;
  }
}

void ColumnGaps::add_row(std::int32_t r, const float* h, const std::uint8_t* known,
                         std::uint8_t* traversable, const TerrainConfig& config) {
  const auto n = static_cast<std::int32_t>(last_row_.size());
  std::uint8_t* row = traversable + static_cast<std::size_t>(r) * static_cast<std::size_t>(n);
  for (std::int32_t j = 0; j < n; ++j) {
    if (!known[j]) continue;
    const auto c = static_cast<std::size_t>(j);
    const bool ok = row[j] == kTraversable;
    const std::int32_t last = last_row_[c];
    if (last >= 0 && ok && last_ok_[c] && bridges(last_h_[c], h[j], r - last - 1, config)) {
      for (std::int32_t k = last + 1; k < r; ++k) {
        traversable[static_cast<std::size_t>(k) * static_cast<std::size_t>(n) + c] = kBridged;
      }
    }
    last_row_[c] = r;
    last_h_[c] = h[j];
    last_ok_[c] = ok;
  }
}

}  // namespace burrow::terrain::detail
