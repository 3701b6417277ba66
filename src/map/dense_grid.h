#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "burrow/map/storage.h"

namespace burrow::map {

/// The paper's "grid based representation": one uniform grid over the bounding box of what is
/// known, 9 bytes a cell (float height, float variance, one byte known), struct of arrays.
/// Grows by reallocation when a cell outside the box becomes known; growth is amortised (the box
/// grows by at least half its size in the direction it has to), and shrink_to_fit() trims it to
/// the tight bounding box of the known cells.
class DenseGrid {
 public:
  class View;

  explicit DenseGrid(MapGeometry geometry = MapGeometry{}, WindowConfig window = {});

  const MapGeometry& geometry() const { return geometry_; }

  std::optional<Cell> find(CellIndex c) const {
    const std::int64_t k = offset(c);
    if (k < 0 || !known_[k]) return std::nullopt;
    return Cell{height_[k], variance_[k]};
  }
  bool is_known(CellIndex c) const {
    const std::int64_t k = offset(c);
    return k >= 0 && known_[k] != 0;
  }

  void set(CellIndex c, const Cell& value);
  void fuse(CellIndex c, const HeightMeasurement& z);
  void fuse_all(std::span<const CellMeasurement> batch);

  std::size_t known_cells() const { return known_count_; }
  std::optional<CellBox> known_bounds() const;
  MemoryUsage memory() const;

  /// The grid has no cache: the window is only remembered, for view(window()).
  void update_window(CellIndex robot);
  CellBox window() const { return window_; }
  const WindowConfig& window_config() const { return window_config_; }

  View view(const CellBox& box) const;

  template <class F>
  void for_each_known(F&& f) const {
    for (std::int64_t r = 0; r < allocated_.rows(); ++r) {
      const std::int64_t base = r * allocated_.cols();
      for (std::int64_t c = 0; c < allocated_.cols(); ++c) {
        if (known_[base + c]) {
          f(CellIndex{static_cast<std::int32_t>(allocated_.min.i + r),
                      static_cast<std::int32_t>(allocated_.min.j + c)},
            Cell{height_[base + c], variance_[base + c]});
        }
      }
    }
  }

  /// Reallocate to the tight bounding box of the known cells (the size Table 3 reports).
  void shrink_to_fit();
  void clear();

  /// The allocated box (at least the known bounds).
  CellBox allocated_box() const { return allocated_; }

  /// Raw access for code that wants dense rows (the view, benchmarks).
  const float* height_data() const { return height_.data(); }
  const float* variance_data() const { return variance_.data(); }
  const std::uint8_t* known_data() const { return known_.data(); }

 private:
  std::int64_t offset(CellIndex c) const {
    if (!allocated_.contains(c)) return -1;
    return (std::int64_t{c.i} - allocated_.min.i) * allocated_.cols() + (c.j - allocated_.min.j);
  }
  /// Make sure `c` lies in the allocated box; returns its offset.
  std::int64_t ensure(CellIndex c);
  void reallocate(const CellBox& box);

  MapGeometry geometry_;
  WindowConfig window_config_;
  CellBox allocated_{};
  CellBox known_box_{};
  CellBox window_{};
  std::size_t known_count_ = 0;
  std::vector<float> height_;
  std::vector<float> variance_;
  std::vector<std::uint8_t> known_;
};

class DenseGrid::View {
 public:
  View(const DenseGrid& grid, const CellBox& box) : grid_(&grid), box_(box) {}
  CellBox box() const { return box_; }
  CellSample sample(CellIndex c) const {
    const std::int64_t k = grid_->offset(c);
    if (k < 0 || !grid_->known_[k]) return {};
    return {grid_->height_[k], grid_->variance_[k], true};
  }
  void read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                std::uint8_t* known) const;

 private:
  const DenseGrid* grid_;
  CellBox box_;
};

}  // namespace burrow::map
