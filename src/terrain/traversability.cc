#include "burrow/terrain/traversability.h"

#include <cmath>

#include "burrow/map/cpu_dispatch.h"

namespace burrow::terrain::detail {

BURROW_ROW_KERNEL
void classify_row(const float* h, const std::uint8_t* known, const float* down_h,
                  const std::uint8_t* down_known, std::int32_t n, double g_max,
                  const std::uint8_t* steep_up, std::uint8_t* steep_down, std::uint8_t* steep_right,
                  std::uint8_t* out) {
  // No branches (bitwise & and |, every load unconditional; an unknown cell's height is masked
  // out by its flag), so that the loops vectorise.
  for (std::int32_t j = 0; j < n; ++j) {
    const bool s = std::fabs(static_cast<double>(h[j]) - static_cast<double>(down_h[j])) > g_max;
    steep_down[j] = static_cast<std::uint8_t>(s & (known[j] != 0) & (down_known[j] != 0));
  }
  // steep_right[j + 1]: cells j and j + 1, for j = -1 .. n - 1 (the padding is unknown).
  for (std::int32_t j = -1; j < n; ++j) {
    const bool s = std::fabs(static_cast<double>(h[j]) - static_cast<double>(h[j + 1])) > g_max;
    steep_right[j + 1] = static_cast<std::uint8_t>(s & (known[j] != 0) & (known[j + 1] != 0));
  }
  for (std::int32_t j = 0; j < n; ++j) {
    const int steep = steep_up[j] | steep_down[j] | steep_right[j] | steep_right[j + 1];
    const int is_known = known[j] != 0;
    // known: 1 - steep (kTraversable or kUntraversable); unknown: kUnknown.
    out[j] = static_cast<std::uint8_t>(kUnknown - is_known * (1 + steep));
  }
}

}  // namespace burrow::terrain::detail
