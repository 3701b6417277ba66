#include "burrow/map/quadtree.h"

#include <malloc.h>

#include <algorithm>
#include <cassert>

namespace burrow::map {
namespace {

// glibc keeps an 8-byte size header in front of every chunk it hands out.
constexpr std::size_t kChunkHeader = 8;

std::int32_t saturate32(std::int64_t v) {
  return static_cast<std::int32_t>(std::clamp<std::int64_t>(v, INT32_MIN, INT32_MAX));
}

}  // namespace

static_assert(sizeof(void*) != 8 || sizeof(Quadtree::Node) == 48,
              "the paper's node: four child pointers, height, variance, known flag");

Quadtree::Quadtree(MapGeometry geometry, WindowConfig window)
    : geometry_(geometry), window_config_(window) {}

Quadtree::~Quadtree() {
  clear();
}

Quadtree::Quadtree(const Quadtree& other)
    : geometry_(other.geometry_),
      window_config_(other.window_config_),
      window_(other.window_),
      depth_(other.depth_),
      origin_i_(other.origin_i_),
      origin_j_(other.origin_j_),
      known_count_(other.known_count_),
      known_min_i_(other.known_min_i_),
      known_min_j_(other.known_min_j_),
      known_max_i_(other.known_max_i_),
      known_max_j_(other.known_max_j_) {
  if (other.root_ == nullptr) return;
  try {
    root_ = allocate();
    *root_ = *other.root_;
    std::fill(std::begin(root_->child), std::end(root_->child), nullptr);
    clone_children(root_, other.root_);
  } catch (...) {
    clear();  // every node made so far is linked from root_
    throw;
  }
}

Quadtree& Quadtree::operator=(const Quadtree& other) {
  if (this != &other) *this = Quadtree(other);
  return *this;
}

Quadtree::Quadtree(Quadtree&& other) noexcept {
  steal(other);
}

Quadtree& Quadtree::operator=(Quadtree&& other) noexcept {
  if (this != &other) {
    clear();
    steal(other);
  }
  return *this;
}

void Quadtree::steal(Quadtree& other) noexcept {
  geometry_ = other.geometry_;
  window_config_ = other.window_config_;
  window_ = other.window_;
  root_ = std::exchange(other.root_, nullptr);
  depth_ = std::exchange(other.depth_, 0);
  origin_i_ = std::exchange(other.origin_i_, 0);
  origin_j_ = std::exchange(other.origin_j_, 0);
  known_count_ = std::exchange(other.known_count_, 0);
  node_count_ = std::exchange(other.node_count_, 0);
  node_bytes_ = std::exchange(other.node_bytes_, 0);
  known_min_i_ = std::exchange(other.known_min_i_, 0);
  known_min_j_ = std::exchange(other.known_min_j_, 0);
  known_max_i_ = std::exchange(other.known_max_i_, -1);
  known_max_j_ = std::exchange(other.known_max_j_, -1);
}

void Quadtree::set(CellIndex c, const Cell& value) {
  auto [leaf, created] = leaf_for_write(c, value);
  if (!created) {
    leaf->height = value.height;
    leaf->variance = value.variance;
  }
}

void Quadtree::fuse(CellIndex c, const HeightMeasurement& z) {
  auto [leaf, created] = leaf_for_write(c, first_measurement(z));
  if (!created) {
    const Cell v = map::fuse(Cell{leaf->height, leaf->variance}, z);
    leaf->height = v.height;
    leaf->variance = v.variance;
  }
}

void Quadtree::fuse_all(std::span<const CellMeasurement> batch) {
  for (const CellMeasurement& m : batch) fuse(m.index, m.measurement);
}

std::pair<Quadtree::Node*, bool> Quadtree::leaf_for_write(CellIndex c, const Cell& initial) {
  auto make_leaf = [&](Node* leaf) {
    leaf->height = initial.height;
    leaf->variance = initial.variance;
    leaf->known = true;
    note_new_leaf(c);
    return std::pair<Node*, bool>{leaf, true};
  };
  if (root_ == nullptr) {
    root_ = allocate();
    depth_ = 0;
    origin_i_ = c.i;
    origin_j_ = c.j;
    return make_leaf(root_);
  }
  grow_to_cover(c);
  const std::uint64_t di = static_cast<std::uint64_t>(std::int64_t{c.i} - origin_i_);
  const std::uint64_t dj = static_cast<std::uint64_t>(std::int64_t{c.j} - origin_j_);
  Node* n = root_;
  for (int l = depth_ - 1; l >= 0; --l) {
    Node*& slot = n->child[((di >> l) & 1u) | (((dj >> l) & 1u) << 1)];
    if (slot == nullptr) {
      slot = allocate();
      if (l == 0) return make_leaf(slot);
    }
    n = slot;
  }
  return {n, false};
}

void Quadtree::grow_to_cover(CellIndex c) {
  for (;;) {
    const std::int64_t size = std::int64_t{1} << depth_;
    const std::int64_t di = std::int64_t{c.i} - origin_i_;
    const std::int64_t dj = std::int64_t{c.j} - origin_j_;
    if (di >= 0 && di < size && dj >= 0 && dj < size) return;
    // The old root becomes the quadrant of the new one that lies away from the cell. On an axis
    // that already fits, the new square extends upwards, except once it spans half the index
    // range: then it extends towards the larger uncovered part of the range. After a step from
    // 2^32 cells an axis covers the whole int32 range either way, so the depth stays <= 33
    // (extending upwards there could cost a second forced step on that axis, depth 34).
    Node* parent = allocate();
    auto extend_down = [&](std::int64_t d, std::int64_t origin) {
      if (d < 0) return true;                                         // the cell is below
      if (d >= size || size < (std::int64_t{1} << 31)) return false;  // above, or small
      const std::int64_t gap_below = origin - std::int64_t{INT32_MIN};
      const std::int64_t gap_above = std::int64_t{INT32_MAX} + 1 - (origin + size);
      return gap_below > gap_above;
    };
    const bool down_i = extend_down(di, origin_i_);
    const bool down_j = extend_down(dj, origin_j_);
    unsigned quadrant = 0;
    if (down_i) {
      origin_i_ -= size;
      quadrant |= 1u;
    }
    if (down_j) {
      origin_j_ -= size;
      quadrant |= 2u;
    }
    parent->child[quadrant] = root_;
    root_ = parent;
    ++depth_;
    assert(depth_ <= kMaxDepth);
  }
}

void Quadtree::note_new_leaf(CellIndex c) {
  if (known_count_++ == 0) {
    known_min_i_ = known_max_i_ = c.i;
    known_min_j_ = known_max_j_ = c.j;
    return;
  }
  known_min_i_ = std::min<std::int64_t>(known_min_i_, c.i);
  known_min_j_ = std::min<std::int64_t>(known_min_j_, c.j);
  known_max_i_ = std::max<std::int64_t>(known_max_i_, c.i);
  known_max_j_ = std::max<std::int64_t>(known_max_j_, c.j);
}

std::optional<CellBox> Quadtree::known_bounds() const {
  if (known_count_ == 0) return std::nullopt;
  return CellBox{{saturate32(known_min_i_), saturate32(known_min_j_)},
                 {saturate32(known_max_i_ + 1), saturate32(known_max_j_ + 1)}};
}

MemoryUsage Quadtree::memory() const {
  MemoryUsage m;
  m.bytes = sizeof(*this) + node_bytes_;
  m.known_cells = known_count_;
  return m;
}

void Quadtree::update_window(CellIndex robot) {
  window_ = clamped_window_around(robot, geometry_.cells_for(window_config_.half_extent_m));
}

Quadtree::View Quadtree::view(const CellBox& box) const {
  return View(*this, box);
}

void Quadtree::read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                        std::uint8_t* known) const {
  for (std::int32_t t = 0; t < n; ++t) {
    const Node* leaf = find_leaf({i, static_cast<std::int32_t>(std::int64_t{j0} + t)});
    if (h != nullptr) h[t] = leaf != nullptr ? leaf->height : 0.0f;
    known[t] = leaf != nullptr ? 1 : 0;
  }
}

void Quadtree::clear() {
  if (root_ != nullptr) destroy(root_);
  assert(node_count_ == 0 && node_bytes_ == 0);
  root_ = nullptr;
  depth_ = 0;
  origin_i_ = origin_j_ = 0;
  known_count_ = 0;
  known_min_i_ = known_min_j_ = 0;
  known_max_i_ = known_max_j_ = -1;
}

Quadtree::Node* Quadtree::allocate() {
  Node* n = new Node;
  node_bytes_ += malloc_usable_size(n) + kChunkHeader;
  ++node_count_;
  return n;
}

void Quadtree::release(Node* n) {
  node_bytes_ -= malloc_usable_size(n) + kChunkHeader;
  --node_count_;
  delete n;
}

void Quadtree::destroy(Node* n) {
  for (Node* child : n->child) {
    if (child != nullptr) destroy(child);
  }
  release(n);
}

void Quadtree::clone_children(Node* dst, const Node* src) {
  for (int q = 0; q < 4; ++q) {
    if (src->child[q] == nullptr) continue;
    Node* copy = allocate();
    *copy = *src->child[q];
    std::fill(std::begin(copy->child), std::end(copy->child), nullptr);
    dst->child[q] = copy;  // linked before recursing, so a failed copy can still be freed
    clone_children(copy, src->child[q]);
  }
}

}  // namespace burrow::map
