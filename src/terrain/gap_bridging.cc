#include "burrow/terrain/gap_bridging.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace burrow::terrain::detail {

bool bridges(float a, float b, std::int32_t unknown, const TerrainConfig& config) {
  if (unknown < 1 || unknown > config.bridge_max_gap_cells) return false;
  const double rise = std::abs(double{a} - double{b});
  return rise <= std::min(config.bridge_max_rise, config.g_max * (unknown + 1));
}

namespace {

constexpr std::uint64_t kOnes = 0x0101010101010101ULL;

// Eight flags at once: none set, or all set (the classic zero-byte test).
std::uint64_t load8(const std::uint8_t* p) {
  std::uint64_t w;
  std::memcpy(&w, p, sizeof w);
  return w;
}
bool all_set(std::uint64_t w) {
  return ((w - kOnes) & ~w & (kOnes << 7)) == 0;
}

}  // namespace

void bridge_row(const float* h, const std::uint8_t* known, std::uint8_t* traversable,
                std::int32_t n, const TerrainConfig& config) {
  std::int32_t last = -1;  // the last known cell so far
  std::int32_t j = 0;
  while (j < n) {
    // Most of a window is long runs of known or of unknown cells: eight at a time.
    if (j + 8 <= n) {
      const std::uint64_t w = load8(known + j);
      if (w == 0) {  // the gap (or the unknown start of the row) goes on
        j += 8;
        continue;
      }
      if (last == j - 1 && all_set(w)) {  // no gap open, none in these eight
        last = j + 7;
        j += 8;
        continue;
      }
    }
    if (known[j]) {
      if (last >= 0 && j - last > 1 && traversable[last] == kTraversable &&
          traversable[j] == kTraversable && bridges(h[last], h[j], j - last - 1, config)) {
        std::fill(traversable + last + 1, traversable + j, kBridged);
      }
      last = j;
    }
    ++j;
  }
}

void ColumnGaps::add_row(std::int32_t r, const float* h, const std::uint8_t* known,
                         std::uint8_t* traversable, const TerrainConfig& config) {
  const auto n = static_cast<std::int32_t>(last_row_.size());
  const auto stride = static_cast<std::size_t>(n);
  std::uint8_t* row = traversable + static_cast<std::size_t>(r) * stride;
  std::int32_t* last_row = last_row_.data();
  float* last_h = last_h_.data();
  std::uint8_t* last_ok = last_ok_.data();
  std::uint8_t* closes = closes_.data();
  // Three loops, the first and the last without branches (they vectorise): which known cells
  // close a gap in their column (rare: the end of an unknown run), those gaps, then the state.
  for (std::int32_t j = 0; j < n; ++j) {
    closes[j] =
        static_cast<std::uint8_t>((known[j] != 0) & (last_row[j] >= 0) & (r - last_row[j] > 1));
  }
  for (std::int32_t j = 0; j < n; ++j) {
    if (j + 8 <= n && (j & 7) == 0 && load8(closes + j) == 0) {
      j += 7;
      continue;
    }
    if (!closes[j]) continue;
    const std::int32_t last = last_row[j];
    if (last_ok[j] && row[j] == kTraversable && bridges(last_h[j], h[j], r - last - 1, config)) {
      for (std::int32_t q = last + 1; q < r; ++q) {
        traversable[static_cast<std::size_t>(q) * stride + static_cast<std::size_t>(j)] = kBridged;
      }
    }
  }
  for (std::int32_t j = 0; j < n; ++j) {
    const bool k = known[j] != 0;
    last_row[j] = k ? r : last_row[j];
    last_h[j] = k ? h[j] : last_h[j];
    last_ok[j] = k ? static_cast<std::uint8_t>(row[j] == kTraversable) : last_ok[j];
  }
}

}  // namespace burrow::terrain::detail
