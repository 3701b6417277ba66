#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "map/cell_index.h"

namespace burrow::map {

inline constexpr double kDefaultResolution = 0.075;  // metres, the paper's cell size

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

// Conversion between map-frame positions (metres, doubles) and cell indices.
// Cell (i, j) covers [i r, (i + 1) r) x [j r, (j + 1) r); its centre is ((i + 0.5) r, (j + 0.5) r).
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

  // The cell holding (x, y), or nothing when the position is not finite or beyond the
  // signed 32-bit index range.
  std::optional<CellIndex> try_index_of(double x, double y) const {
    const double fi = std::floor(x / resolution_);
    const double fj = std::floor(y / resolution_);
    if (!(fi >= kMinIndex && fi <= kMaxIndex && fj >= kMinIndex && fj <= kMaxIndex)) {
      return std::nullopt;
    }
    return CellIndex{static_cast<std::int32_t>(fi), static_cast<std::int32_t>(fj)};
  }
  std::optional<CellIndex> try_index_of(Point2 p) const { return try_index_of(p.x, p.y); }

  // As try_index_of, but a position outside the addressable range is an error.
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

  // Number of whole cells in `metres` (rounded up), for windows and radii; saturated to the
  // 32-bit range (a fine resolution read from a file can make the quotient huge), 0 for NaN.
  std::int32_t cells_for(double metres) const {
    const double cells = std::ceil(metres / resolution_ - 1e-9);
    if (!(cells == cells)) return 0;
    return static_cast<std::int32_t>(std::clamp(cells, kMinIndex, kMaxIndex));
  }

  friend bool operator==(const MapGeometry&, const MapGeometry&) = default;

 private:
  static constexpr double kMinIndex = -2147483648.0;
  static constexpr double kMaxIndex = 2147483647.0;
  double resolution_;
};

}  // namespace burrow::map
