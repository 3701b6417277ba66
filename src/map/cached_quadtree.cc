#include "burrow/map/cached_quadtree.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace burrow::map {
namespace {

constexpr double kMaxHalfCells = 8192.0;  // 16385^2 references = 2 GiB: refuse beyond

std::int32_t checked_half_cells(const MapGeometry& geometry, const WindowConfig& window) {
  const double cells = window.half_extent_m / geometry.resolution();
  if (!std::isfinite(window.half_extent_m) || window.half_extent_m < 0.0 || cells > kMaxHalfCells) {
    throw std::invalid_argument("CachedQuadtree: window half extent must be between 0 and " +
                                std::to_string(kMaxHalfCells) + " cells, got " +
                                std::to_string(window.half_extent_m) + " m");
  }
  return geometry.cells_for(window.half_extent_m);
}

void copy_references(const Quadtree::Node* const* refs, std::int64_t count, float* h,
                     std::uint8_t* known) {
  for (std::int64_t k = 0; k < count; ++k) {
    const Quadtree::Node* leaf = refs[k];
    h[k] = leaf != nullptr ? leaf->height : 0.0f;
    known[k] = leaf != nullptr ? 1 : 0;
  }
}

}  // namespace

CachedQuadtree::CachedQuadtree(MapGeometry geometry, WindowConfig window)
    : tree_(geometry, window), half_(checked_half_cells(geometry, window)), side_(2 * half_ + 1) {}

CachedQuadtree::CachedQuadtree(const CachedQuadtree& other)
    : tree_(other.tree_),
      half_(other.half_),
      side_(other.side_),
      window_(other.window_),
      row_offset_(other.row_offset_),
      col_offset_(other.col_offset_) {
  // The copy's references must point into the copied tree, so they are looked up again.
  if (!other.refs_.empty()) {
    refs_.assign(other.refs_.size(), nullptr);
    known_.assign(other.known_.size(), 0);
    tree_.for_each_leaf_in(window_, [this](CellIndex c, Node* leaf) { set_ref(slot(c), leaf); });
  }
}

CachedQuadtree& CachedQuadtree::operator=(const CachedQuadtree& other) {
  if (this != &other) *this = CachedQuadtree(other);
  return *this;
}

CachedQuadtree::CachedQuadtree(CachedQuadtree&& other) noexcept
    : tree_(std::move(other.tree_)),
      half_(other.half_),
      side_(other.side_),
      window_(std::exchange(other.window_, CellBox{})),
      row_offset_(std::exchange(other.row_offset_, 0)),
      col_offset_(std::exchange(other.col_offset_, 0)),
      refs_(std::move(other.refs_)),
      known_(std::move(other.known_)) {
  other.refs_.clear();
  other.known_.clear();  // the moved-from map is empty with no window, hence still consistent
}

CachedQuadtree& CachedQuadtree::operator=(CachedQuadtree&& other) noexcept {
  if (this != &other) {
    tree_ = std::move(other.tree_);
    half_ = other.half_;
    side_ = other.side_;
    window_ = std::exchange(other.window_, CellBox{});
    row_offset_ = std::exchange(other.row_offset_, 0);
    col_offset_ = std::exchange(other.col_offset_, 0);
    refs_ = std::move(other.refs_);
    known_ = std::move(other.known_);
    other.refs_.clear();
    other.known_.clear();
  }
  return *this;
}

void CachedQuadtree::set(CellIndex c, const Cell& value) {
  if (!window_.contains(c)) {
    tree_.set(c, value);
    return;
  }
  const std::size_t s = slot(c);
  Node* ref = refs_[s];
  if (ref != nullptr) {
    ref->height = value.height;
    ref->variance = value.variance;
  } else {
    set_ref(s, tree_.leaf_for_write(c, value).first);
  }
}

void CachedQuadtree::fuse(CellIndex c, const HeightMeasurement& z) {
  if (!window_.contains(c)) {
    tree_.fuse(c, z);
    return;
  }
  const std::size_t s = slot(c);
  Node* ref = refs_[s];
  if (ref != nullptr) {
    const Cell v = map::fuse(Cell{ref->height, ref->variance}, z);
    ref->height = v.height;
    ref->variance = v.variance;
  } else {
    set_ref(s, tree_.leaf_for_write(c, first_measurement(z)).first);
  }
}

void CachedQuadtree::fuse_all(std::span<const CellMeasurement> batch) {
  for (const CellMeasurement& m : batch) fuse(m.index, m.measurement);
}

MemoryUsage CachedQuadtree::memory() const {
  MemoryUsage m = tree_.memory();
  m.bytes +=
      sizeof(*this) - sizeof(Quadtree) + refs_.capacity() * sizeof(Node*) + known_.capacity();
  return m;
}

void CachedQuadtree::update_window(CellIndex robot) {
  const CellBox next = clamped_window_around(robot, half_);
  if (next == window_) return;  // same (clamped) centre: the grid is up to date
  tree_.update_window(robot);
  const CellBox old = window_;
  const CellBox keep = old.intersected(next);
  window_ = next;
  if (keep.empty()) {
    rebuild();
    return;
  }
  // Shift the torus so the cells in `keep` keep their slots; |delta| < side_ since they overlap.
  auto wrap = [this](std::int64_t v) {
    if (v < 0) v += side_;
    if (v >= side_) v -= side_;
    return static_cast<std::int32_t>(v);
  };
  row_offset_ = wrap(std::int64_t{row_offset_} + (std::int64_t{next.min.i} - old.min.i));
  col_offset_ = wrap(std::int64_t{col_offset_} + (std::int64_t{next.min.j} - old.min.j));
  // Newly exposed: the full-width rows outside the old window, then the overlap rows' columns
  // outside it.
  if (next.min.i > old.min.i) {
    refill({{old.max.i, next.min.j}, next.max});
  } else if (next.min.i < old.min.i) {
    refill({next.min, {old.min.i, next.max.j}});
  }
  if (next.min.j > old.min.j) {
    refill({{keep.min.i, old.max.j}, {keep.max.i, next.max.j}});
  } else if (next.min.j < old.min.j) {
    refill({{keep.min.i, next.min.j}, {keep.max.i, old.min.j}});
  }
}

void CachedQuadtree::rebuild() {
  const auto cells = static_cast<std::size_t>(side_) * static_cast<std::size_t>(side_);
  refs_.assign(cells, nullptr);  // allocates on the first window, reuses the block afterwards
  known_.assign(cells, 0);
  row_offset_ = col_offset_ = 0;
  tree_.for_each_leaf_in(window_, [this](CellIndex c, Node* leaf) { set_ref(slot(c), leaf); });
}

void CachedQuadtree::refill(const CellBox& region) {
  if (region.empty()) return;
  const auto side = static_cast<std::size_t>(side_);
  const std::int64_t cols = region.cols();
  for (std::int32_t i = region.min.i; i < region.max.i; ++i) {
    const std::size_t base = static_cast<std::size_t>(physical_row(i)) * side;
    Node** row = refs_.data() + base;
    std::uint8_t* known = known_.data() + base;
    const std::int32_t c0 = physical_col(region.min.j);
    const std::int64_t first = std::min<std::int64_t>(cols, side_ - c0);
    std::fill_n(row + c0, first, nullptr);
    std::fill_n(row, cols - first, nullptr);
    std::fill_n(known + c0, first, std::uint8_t{0});
    std::fill_n(known, cols - first, std::uint8_t{0});
  }
  tree_.for_each_leaf_in(region, [this](CellIndex c, Node* leaf) { set_ref(slot(c), leaf); });
}

void CachedQuadtree::clear() {
  tree_.clear();
  std::fill(refs_.begin(), refs_.end(), nullptr);
  std::fill(known_.begin(), known_.end(), std::uint8_t{0});
}

bool CachedQuadtree::cache_consistent() const {
  if (window_.empty()) return refs_.empty();
  if (refs_.size() != static_cast<std::size_t>(side_) * static_cast<std::size_t>(side_) ||
      known_.size() != refs_.size() || window_.rows() != side_ || window_.cols() != side_) {
    return false;
  }
  for (std::int32_t i = window_.min.i; i < window_.max.i; ++i) {
    for (std::int32_t j = window_.min.j; j < window_.max.j; ++j) {
      const std::size_t s = slot({i, j});
      if (refs_[s] != tree_.find_leaf({i, j})) return false;
      if (known_[s] != (refs_[s] != nullptr ? 1 : 0)) return false;
    }
  }
  return true;
}

CachedQuadtree::View CachedQuadtree::view(const CellBox& box) const {
  return View(*this, box);
}

void CachedQuadtree::read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                              std::uint8_t* known) const {
  if (n <= 0) return;
  const CachedQuadtree& m = *this;
  const CellBox& w = m.window_;
  const std::int64_t end = std::int64_t{j0} + n;
  // [lo, hi) is the part of the row inside the window; the rest goes to the tree.
  std::int64_t lo = end;
  std::int64_t hi = end;
  if (i >= w.min.i && i < w.max.i) {
    lo = std::clamp<std::int64_t>(w.min.j, j0, end);
    hi = std::clamp<std::int64_t>(w.max.j, j0, end);
  }
  auto from_tree = [&](std::int64_t a, std::int64_t b) {
    for (std::int64_t j = a; j < b; ++j) {
      const Node* leaf = m.tree_.find_leaf({i, static_cast<std::int32_t>(j)});
      if (h != nullptr) h[j - j0] = leaf != nullptr ? leaf->height : 0.0f;
      known[j - j0] = leaf != nullptr ? 1 : 0;
    }
  };
  from_tree(j0, lo);
  if (hi > lo) {
    const std::size_t base =
        static_cast<std::size_t>(m.physical_row(i)) * static_cast<std::size_t>(m.side_);
    const std::int32_t c0 = m.physical_col(static_cast<std::int32_t>(lo));
    const std::int64_t len = hi - lo;
    const std::int64_t first = std::min<std::int64_t>(len, m.side_ - c0);
    std::uint8_t* const kl = known + (lo - j0);
    if (h == nullptr) {
      // Known flags only: the packed flag row beside the references is copied as it is.
      const std::uint8_t* flags = m.known_.data() + base;
      std::memcpy(kl, flags + c0, static_cast<std::size_t>(first));
      std::memcpy(kl + first, flags, static_cast<std::size_t>(len - first));
    } else {
      const Node* const* row = m.refs_.data() + base;
      float* const hl = h + (lo - j0);
      copy_references(row + c0, first, hl, kl);
      copy_references(row, len - first, hl + first, kl + first);
    }
  }
  from_tree(hi, end);
}

}  // namespace burrow::map
