#include "terrain/traversability.h"

#include <cmath>

namespace burrow::terrain::detail {

void classify_row(const float* up_h, const std::uint8_t* up_known, const float* h,
                  const std::uint8_t* known, const float* down_h, const std::uint8_t* down_known,
                  std::int32_t n, double g_max, std::uint8_t* out) {
  // No branches (bitwise & and |, every load unconditional; an unknown neighbour's height is
  // masked out by its flag), so that the loop vectorises.
  for (std::int32_t j = 0; j < n; ++j) {
    const double c = h[j];
    const bool su = std::fabs(c - static_cast<double>(up_h[j])) > g_max;
    const bool sd = std::fabs(c - static_cast<double>(down_h[j])) > g_max;
    const bool sl = std::fabs(c - static_cast<double>(h[j - 1])) > g_max;
    const bool sr = std::fabs(c - static_cast<double>(h[j + 1])) > g_max;
    const int steep = (su & (up_known[j] != 0)) | (sd & (down_known[j] != 0)) |
                      (sl & (known[j - 1] != 0)) | (sr & (known[j + 1] != 0));
    const int is_known = known[j] != 0;
    // known: 1 - steep (kTraversable or kUntraversable); unknown: kUnknown.
    out[j] = static_cast<std::uint8_t>(kUnknown - is_known * (1 + steep));
  }
}

}  // namespace burrow::terrain::detail
