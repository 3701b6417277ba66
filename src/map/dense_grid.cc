#include "burrow/map/dense_grid.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace burrow::map {

DenseGrid::DenseGrid(MapGeometry geometry, WindowConfig window)
    : geometry_(geometry), window_config_(window) {}

void DenseGrid::set(CellIndex c, const Cell& value) {
  const std::int64_t k = ensure(c);
  if (!known_[k]) {
    known_[k] = 1;
    ++known_count_;
    known_box_ = known_box_.united(CellBox::single(c));
  }
  height_[k] = value.height;
  variance_[k] = value.variance;
}

void DenseGrid::fuse(CellIndex c, const HeightMeasurement& z) {
  const std::int64_t k = ensure(c);
  if (!known_[k]) {
    known_[k] = 1;
    ++known_count_;
    known_box_ = known_box_.united(CellBox::single(c));
    const Cell v = first_measurement(z);
    height_[k] = v.height;
    variance_[k] = v.variance;
    return;
  }
  const Cell v = map::fuse(Cell{height_[k], variance_[k]}, z);
  height_[k] = v.height;
  variance_[k] = v.variance;
}

void DenseGrid::fuse_all(std::span<const CellMeasurement> batch) {
  if (batch.empty()) return;
  // Grow once for the whole cloud rather than cell by cell.
  CellBox need = CellBox::single(batch.front().index);
  for (const auto& m : batch) need = need.united(CellBox::single(m.index));
  if (!allocated_.contains(need)) {
    ensure(need.min);
    ensure({need.max.i - 1, need.max.j - 1});
  }
  for (const auto& m : batch) fuse(m.index, m.measurement);
}

std::optional<CellBox> DenseGrid::known_bounds() const {
  if (known_count_ == 0) return std::nullopt;
  return known_box_;
}

MemoryUsage DenseGrid::memory() const {
  MemoryUsage m;
  m.bytes = sizeof(*this) + height_.capacity() * sizeof(float) +
            variance_.capacity() * sizeof(float) + known_.capacity() * sizeof(std::uint8_t);
  m.known_cells = known_count_;
  return m;
}

void DenseGrid::update_window(CellIndex robot) {
  window_ = CellBox::around(robot, geometry_.cells_for(window_config_.half_extent_m));
}

DenseGrid::View DenseGrid::view(const CellBox& box) const {
  return View(*this, box);
}

void DenseGrid::View::read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                               std::uint8_t* known) const {
  if (n <= 0) return;
  const CellBox& a = grid_->allocated_;
  // Columns of the row that fall inside the allocated grid are copied; the rest is unknown.
  // (Cells that were never known hold height 0, so heights copy as they are.)
  const bool inside = i >= a.min.i && i < a.max.i;
  const std::int32_t lo = inside ? std::clamp(a.min.j, j0, j0 + n) : j0 + n;
  const std::int32_t hi = inside ? std::clamp(a.max.j, j0, j0 + n) : j0 + n;
  std::fill_n(known, lo - j0, std::uint8_t{0});
  std::fill_n(known + (hi - j0), j0 + n - hi, std::uint8_t{0});
  if (h != nullptr) {
    std::fill_n(h, lo - j0, 0.0f);
    std::fill_n(h + (hi - j0), j0 + n - hi, 0.0f);
  }
  if (hi > lo) {
    const std::int64_t k = (std::int64_t{i} - a.min.i) * a.cols() + (lo - a.min.j);
    const auto len = static_cast<std::size_t>(hi - lo);
    std::memcpy(known + (lo - j0), grid_->known_.data() + k, len);
    if (h != nullptr) std::memcpy(h + (lo - j0), grid_->height_.data() + k, len * sizeof(float));
  }
}

std::int64_t DenseGrid::ensure(CellIndex c) {
  if (!allocated_.contains(c)) {
    if (allocated_.empty()) {
      // First cell: start with a small box around it (one window's worth is typical).
      reallocate(CellBox::around(c, 64));
    } else {
      // Amortised growth: extend by at least half the current size on the side that needs it.
      CellBox b = allocated_;
      const std::int64_t gi = std::max<std::int64_t>(b.rows() / 2, 64);
      const std::int64_t gj = std::max<std::int64_t>(b.cols() / 2, 64);
      auto clamp32 = [](std::int64_t v) {
        return static_cast<std::int32_t>(std::clamp<std::int64_t>(v, INT32_MIN, INT32_MAX));
      };
      if (c.i < b.min.i) b.min.i = clamp32(std::min<std::int64_t>(c.i, b.min.i - gi));
      if (c.i >= b.max.i)
        b.max.i = clamp32(std::max<std::int64_t>(std::int64_t{c.i} + 1, b.max.i + gi));
      if (c.j < b.min.j) b.min.j = clamp32(std::min<std::int64_t>(c.j, b.min.j - gj));
      if (c.j >= b.max.j)
        b.max.j = clamp32(std::max<std::int64_t>(std::int64_t{c.j} + 1, b.max.j + gj));
      reallocate(b);
    }
  }
  return offset(c);
}

void DenseGrid::reallocate(const CellBox& box) {
  constexpr std::int64_t kMaxCells = std::int64_t{1} << 34;  // 16 Gi cells, 144 GiB: refuse
  if (box.cells() > kMaxCells) {
    throw std::length_error("DenseGrid: bounding box of " + std::to_string(box.rows()) + " x " +
                            std::to_string(box.cols()) +
                            " cells is too large for a uniform grid; use a tree storage");
  }
  const auto n = static_cast<std::size_t>(box.cells());
  std::vector<float> h(n, 0.0f), v(n, 0.0f);
  std::vector<std::uint8_t> k(n, 0);
  const CellBox keep = allocated_.intersected(box);
  for (std::int32_t i = keep.min.i; i < keep.max.i; ++i) {
    const std::int64_t src =
        (std::int64_t{i} - allocated_.min.i) * allocated_.cols() + (keep.min.j - allocated_.min.j);
    const std::int64_t dst = (std::int64_t{i} - box.min.i) * box.cols() + (keep.min.j - box.min.j);
    const auto len = static_cast<std::size_t>(keep.cols());
    std::memcpy(h.data() + dst, height_.data() + src, len * sizeof(float));
    std::memcpy(v.data() + dst, variance_.data() + src, len * sizeof(float));
    std::memcpy(k.data() + dst, known_.data() + src, len);
  }
  height_ = std::move(h);
  variance_ = std::move(v);
  known_ = std::move(k);
  allocated_ = box;
}

void DenseGrid::shrink_to_fit() {
  if (known_count_ == 0) {
    clear();
    return;
  }
  if (allocated_ != known_box_) reallocate(known_box_);
}

void DenseGrid::clear() {
  height_ = {};
  variance_ = {};
  known_ = {};
  allocated_ = {};
  known_box_ = {};
  known_count_ = 0;
}

}  // namespace burrow::map
