#pragma once

#include <algorithm>
#include <compare>
#include <cstdint>

namespace burrow::map {

/// Integer address of a map cell. Signed 32-bit: at 7.5 cm that spans +-161 000 km, so
/// the map is unbounded for any real mission, negative coordinates included.
struct CellIndex {
  std::int32_t i = 0;  ///< along the map x axis
  std::int32_t j = 0;  ///< along the map y axis

  friend constexpr bool operator==(CellIndex, CellIndex) = default;
  friend constexpr auto operator<=>(CellIndex, CellIndex) = default;
};

/// Half-open rectangle of cells [min.i, max.i) x [min.j, max.j).
struct CellBox {
  CellIndex min;
  CellIndex max;

  constexpr std::int64_t rows() const { return std::int64_t{max.i} - min.i; }
  constexpr std::int64_t cols() const { return std::int64_t{max.j} - min.j; }
  constexpr bool empty() const { return rows() <= 0 || cols() <= 0; }
  constexpr std::int64_t cells() const { return empty() ? 0 : rows() * cols(); }
  constexpr bool contains(CellIndex c) const {
    return c.i >= min.i && c.i < max.i && c.j >= min.j && c.j < max.j;
  }
  constexpr bool contains(const CellBox& b) const {
    return b.empty() ||
           (b.min.i >= min.i && b.max.i <= max.i && b.min.j >= min.j && b.max.j <= max.j);
  }
  /// Smallest box holding both (an empty box is the identity).
  constexpr CellBox united(const CellBox& b) const {
    if (empty()) return b;
    if (b.empty()) return *this;
    return {{std::min(min.i, b.min.i), std::min(min.j, b.min.j)},
            {std::max(max.i, b.max.i), std::max(max.j, b.max.j)}};
  }
  constexpr CellBox intersected(const CellBox& b) const {
    CellBox r{{std::max(min.i, b.min.i), std::max(min.j, b.min.j)},
              {std::min(max.i, b.max.i), std::min(max.j, b.max.j)}};
    return r.empty() ? CellBox{} : r;
  }
  /// The (2 * half + 1)^2 box centred on `c`.
  static constexpr CellBox around(CellIndex c, std::int32_t half) {
    return {{c.i - half, c.j - half}, {c.i + half + 1, c.j + half + 1}};
  }
  static constexpr CellBox single(CellIndex c) { return {c, {c.i + 1, c.j + 1}}; }

  friend constexpr bool operator==(const CellBox&, const CellBox&) = default;
};

}  // namespace burrow::map
