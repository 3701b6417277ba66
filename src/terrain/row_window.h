#pragma once

// Row buffers through which the processes read the map: each row of the box is fetched with
// one MapView::read_row call, which every storage serves at its best speed (a copy for the
// grid, a walk along the cached references or tiles for the others).

#include <cstdint>
#include <vector>

#include "burrow/map/storage.h"

namespace burrow::terrain::detail {

/// One row of the box with one unknown cell of padding on each side: h(r)[-1] and h(r)[cols]
/// are valid and unknown, so stencils need no edge cases.
template <map::MapView V>
class PaddedRow {
 public:
  explicit PaddedRow(const V& view)
      : view_(&view),
        box_(view.box()),
        n_(static_cast<std::int32_t>(box_.cols())),
        h_(static_cast<std::size_t>(n_) + 2, 0.0f),
        known_(static_cast<std::size_t>(n_) + 2, 0) {}

  /// Reads row r (0-based within the box).
  void read(std::int32_t r) {
    view_->read_row(box_.min.i + r, box_.min.j, n_, h_.data() + 1, known_.data() + 1);
  }
  /// Reads only the known flags of row r (h() is then stale): for processes that need no heights.
  void read_known(std::int32_t r) {
    view_->read_row(box_.min.i + r, box_.min.j, n_, nullptr, known_.data() + 1);
  }
  const float* h() const { return h_.data() + 1; }
  const std::uint8_t* known() const { return known_.data() + 1; }

 private:
  const V* view_;
  map::CellBox box_;
  std::int32_t n_;
  std::vector<float> h_;
  std::vector<std::uint8_t> known_;
};

/// Rows r - 1, r, r + 1 around the current row r, each read from the map exactly once while r
/// walks 0, 1, ..., rows - 1. Rows outside the box read as unknown (the box is all the
/// processes see of the map).
template <map::MapView V>
class RollingRows {
 public:
  explicit RollingRows(const V& view)
      : rows_(static_cast<std::int32_t>(view.box().rows())),
        slots_{PaddedRow<V>(view), PaddedRow<V>(view), PaddedRow<V>(view)},
        outside_(view) {}

  /// Makes r the current row; call with r = 0, 1, 2, ... in order. With known_only, rows are
  /// read without heights.
  void advance(std::int32_t r, bool known_only = false) {
    auto fetch = [&](PaddedRow<V>& row, std::int32_t k) {
      if (known_only) {
        row.read_known(k);
      } else {
        row.read(k);
      }
    };
    if (r == 0 && rows_ > 0) fetch(slots_[0], 0);
    if (r + 1 < rows_) fetch(slots_[(r + 1) % 3], r + 1);
    prev_ = r > 0 ? &slots_[(r - 1) % 3] : &outside_;
    cur_ = &slots_[r % 3];
    next_ = r + 1 < rows_ ? &slots_[(r + 1) % 3] : &outside_;
  }
  const PaddedRow<V>& prev() const { return *prev_; }
  const PaddedRow<V>& cur() const { return *cur_; }
  const PaddedRow<V>& next() const { return *next_; }

 private:
  std::int32_t rows_;
  PaddedRow<V> slots_[3];
  PaddedRow<V> outside_;  ///< never read: all unknown
  const PaddedRow<V>* prev_ = nullptr;
  const PaddedRow<V>* cur_ = nullptr;
  const PaddedRow<V>* next_ = nullptr;
};

}  // namespace burrow::terrain::detail
