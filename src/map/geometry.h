#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "burrow/map/cell_index.h"

namespace burrow::map {

inline constexpr double kDefaultResolution = 0.075;  ///< metres, the paper's cell size

struct Point2 {
  double x = 0.0;
  double y = 0.0;

  friend bool operator==(const Point2&, const Point2&) = default;
};

/// Euclidean distance between two map-frame points, metres.
inline double distance(Point2 a, Point2 b) {
  return std::hypot(b.x - a.x, b.y - a.y);
}

/// Conversion between map-frame positions (metres, doubles) and cell indices.
/// Cell (i, j) covers [i r, (i + 1) r) x [j r, (j + 1) r); its centre is ((i + 0.5) r, (j + 0.5)
/// r).
class MapGeometry {
 public:
  explicit MapGeometry(double resolution = kDefaultResolution) : resolution_(resolution) {
    if (!std::isfinite(resolution) || resolution <= 0.0 || resolution > 1e3) {
      throw std::invalid_argument(
          "map resolution must be a finite positive number of metres, got " +
          std::to_string(resolution));
    }
  }

  double resolution() const { return resolution_; }

  /// The cell holding (x, y), or nothing when the position is not finite or beyond the
  /// signed 32-bit index range.
  std::optional<CellIndex> try_index_of(double x, double y) const {
    CellIndex c;
    if (!try_index_of(x, y, c.i, c.j)) return std::nullopt;
    return c;
  }
  /// The same cell through i and j (untouched when there is none), for loops over every point of
  /// a cloud: an optional's CellIndex is put together in memory from its two halves and read back
  /// whole, which stalls such a loop on the failed store forward.
  bool try_index_of(double x, double y, std::int32_t& i, std::int32_t& j) const {
    const double qi = x / resolution_;
    const double qj = y / resolution_;
    // floor(q) lies in [kMinIndex, kMaxIndex] exactly when q lies in [kMinIndex, kMaxIndex + 1)
    // (both bounds are integers); NaN fails every comparison.
    if (!(qi >= kMinIndex && qi < kMaxIndex + 1.0 && qj >= kMinIndex && qj < kMaxIndex + 1.0)) {
      return false;
    }
    i = floor_in_range(qi);
    j = floor_in_range(qj);
    return true;
  }
  std::optional<CellIndex> try_index_of(Point2 p) const { return try_index_of(p.x, p.y); }

  /// As try_index_of, but a position outside the addressable range is an error.
  CellIndex index_of(double x, double y) const {
    if (auto c = try_index_of(x, y)) return *c;
    throw std::out_of_range("position (" + std::to_string(x) + ", " + std::to_string(y) +
                            ") is outside the addressable map");
  }
  CellIndex index_of(Point2 p) const { return index_of(p.x, p.y); }

  Point2 centre_of(CellIndex c) const {
    return {(static_cast<double>(c.i) + 0.5) * resolution_,
            (static_cast<double>(c.j) + 0.5) * resolution_};
  }

  /// Number of whole cells in `metres` (rounded up), for windows and radii; saturated to the
  /// 32-bit range (a fine resolution read from a file can make the quotient huge), 0 for NaN.
  std::int32_t cells_for(double metres) const {
    const double cells = std::ceil(metres / resolution_ - 1e-9);
    if (!(cells == cells)) return 0;
    return static_cast<std::int32_t>(std::clamp(cells, kMinIndex, kMaxIndex));
  }

  friend bool operator==(const MapGeometry&, const MapGeometry&) = default;

 private:
  /// floor(q) for q in [kMinIndex, kMaxIndex + 1): truncation, one less for a negative
  /// non-integer. The same value as std::floor, without the library call or the long inline
  /// sequence that targets lacking a rounding instruction (baseline x86-64) get for it; binning
  /// every point of every cloud goes through here.
  static std::int32_t floor_in_range(double q) {
    const auto t = static_cast<std::int64_t>(q);
    return static_cast<std::int32_t>(t - static_cast<std::int64_t>(static_cast<double>(t) > q));
  }

  static constexpr double kMinIndex = -2147483648.0;
  static constexpr double kMaxIndex = 2147483647.0;
  double resolution_;
};

}  // namespace burrow::map
