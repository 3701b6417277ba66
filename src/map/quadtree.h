#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>

#include "burrow/map/leaf_view.h"
#include "burrow/map/storage.h"

namespace burrow::map {

/// CellBox::around(robot, half) with the centre clamped so the whole box stays inside the signed
/// 32-bit index range (the box would not be representable otherwise). Needs 2 half + 1 <= 2^32.
inline CellBox clamped_window_around(CellIndex robot, std::int32_t half) {
  if (half < 0) return {};
  auto clamp_centre = [half](std::int32_t v) {
    const std::int64_t lo = std::int64_t{INT32_MIN} + half;
    const std::int64_t hi = std::int64_t{INT32_MAX} - half - 1;
    return static_cast<std::int32_t>(v < lo ? lo : (v > hi ? hi : v));
  };
  return CellBox::around({clamp_centre(robot.i), clamp_centre(robot.j)}, half);
}

/// The paper's "proposed quadtree representation" (section 3.1) without its cache: a pointer
/// quadtree whose leaves are the finest cells. Unknown space has no nodes at all, so the memory
/// follows the explored area, not its bounding box; access is a descent from the root, O(log n).
///
/// Shape. The root covers a square of 2^depth() x 2^depth() cells whose minimum corner is
/// (origin_i, origin_j) (64-bit, so it may reach beyond the 32-bit index range). A node at level
/// l covers 2^l x 2^l cells and its child q in 0..3 covers the half selected by bit l-1 of the
/// offset from the root corner, q = bit_i | bit_j << 1; level 0 nodes are the leaves. The first
/// cell is a lone leaf as root. When a cell outside the root's square is written, a new root with
/// the old one as one of its four children is made, on each axis extending towards the cell (or
/// upwards when that axis already fits, see grow_to_cover), until the cell fits. The depth never
/// exceeds 33 (kMaxDepth); it passes 32 only for maps spanning about the whole int32 range.
///
/// Nodes. ONE node type for inner nodes and leaves, each allocated individually with `new` (the
/// paper's 64 B a cell: 48 bytes of node, which glibc serves from a 64-byte chunk). A leaf is
/// never freed or moved before clear() or destruction, so leaf pointers are stable: the cached
/// variant keeps them in its reference grid.
///
/// Memory. memory() counts sizeof(*this) plus, for every node, malloc_usable_size(node) + 8 (the
/// glibc chunk header), added when the node is allocated and removed when it is freed (no walk).
/// A leaf is 64 B; the inner nodes add about a third in explored areas (a 40-cell-wide tunnel
/// comes to about 86 B per known cell).
///
/// Known bounds. A half-open CellBox cannot hold INT32_MAX + 1, so a cell at index INT32_MAX
/// widens known_bounds() only up to max = INT32_MAX (the box then misses that last row/column).
class Quadtree {
 public:
  struct Node {
    Node* child[4] = {nullptr, nullptr, nullptr, nullptr};
    float height = 0.0f;    ///< leaves only
    float variance = 0.0f;  ///< leaves only
    bool known = false;     ///< true exactly for leaves (every leaf is a measured cell)
  };
  using View = LeafView<Quadtree>;

  static constexpr int kMaxDepth = 33;

  explicit Quadtree(MapGeometry geometry = MapGeometry{}, WindowConfig window = {});
  ~Quadtree();
  Quadtree(const Quadtree& other);  ///< deep copy
  Quadtree& operator=(const Quadtree& other);
  Quadtree(Quadtree&& other) noexcept;
  Quadtree& operator=(Quadtree&& other) noexcept;

  const MapGeometry& geometry() const { return geometry_; }

  std::optional<Cell> find(CellIndex c) const {
    const Node* n = find_leaf(c);
    if (n == nullptr) return std::nullopt;
    return Cell{n->height, n->variance};
  }
  bool is_known(CellIndex c) const { return find_leaf(c) != nullptr; }

  void set(CellIndex c, const Cell& value);
  void fuse(CellIndex c, const HeightMeasurement& z);
  void fuse_all(std::span<const CellMeasurement> batch);

  std::size_t known_cells() const { return known_count_; }
  std::optional<CellBox> known_bounds() const;
  MemoryUsage memory() const;

  /// No cache: the window is only remembered, for view(window()). The centre is clamped so the
  /// window stays inside the 32-bit index range.
  void update_window(CellIndex robot);
  CellBox window() const { return window_; }
  const WindowConfig& window_config() const { return window_config_; }

  View view(const CellBox& box) const;
  /// Cells j0 .. j0 + n - 1 of row i: heights into h (when not null, 0 where unknown) and
  /// known flags (the MapView row read; a descent per cell).
  void read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                std::uint8_t* known) const;

  template <class F>
  void for_each_known(F&& f) const {
    if (root_ != nullptr) visit_known(root_, depth_, origin_i_, origin_j_, f);
  }

  void clear();

  /// The leaf of `c`, or nullptr when the cell is unknown. One descent from the root.
  Node* find_leaf(CellIndex c) const {
    const std::uint64_t di = static_cast<std::uint64_t>(std::int64_t{c.i} - origin_i_);
    const std::uint64_t dj = static_cast<std::uint64_t>(std::int64_t{c.j} - origin_j_);
    // Negative offsets wrap to huge values, so one comparison per axis tests both sides.
    if (root_ == nullptr || ((di | dj) >> depth_) != 0) return nullptr;
    Node* n = root_;
    for (int l = depth_ - 1; l >= 0; --l) {
      n = n->child[((di >> l) & 1u) | (((dj >> l) & 1u) << 1)];
      if (n == nullptr) return nullptr;
    }
    return n;
  }

  /// The leaf of `c`, created (with value `initial`, growing the root and making the inner nodes
  /// on the way) when the cell is unknown; `second` tells whether it was created.
  std::pair<Node*, bool> leaf_for_write(CellIndex c, const Cell& initial);

  /// Every leaf whose cell lies in `box`, as f(CellIndex, Node*); visits only the nodes that
  /// overlap the box, so it costs the known cells in the box, not the box's area.
  template <class F>
  void for_each_leaf_in(const CellBox& box, F&& f) const {
    if (root_ == nullptr || box.empty()) return;
    const std::int64_t size = std::int64_t{1} << depth_;
    if (origin_i_ >= box.max.i || origin_i_ + size <= box.min.i || origin_j_ >= box.max.j ||
        origin_j_ + size <= box.min.j) {
      return;  // a lone-leaf root outside the box, say
    }
    visit_box(root_, depth_, origin_i_, origin_j_, box, f);
  }

  /// Nodes allocated (inner nodes and leaves) and the root's level (0 for a lone leaf).
  std::size_t node_count() const { return node_count_; }
  int depth() const { return depth_; }

 private:
  Node* allocate();
  void release(Node* n);
  void destroy(Node* n);
  void clone_children(Node* dst, const Node* src);
  void steal(Quadtree& other) noexcept;
  void grow_to_cover(CellIndex c);
  void note_new_leaf(CellIndex c);

  template <class F>
  static void visit_known(const Node* n, int level, std::int64_t i0, std::int64_t j0, F& f) {
    if (level == 0) {
      f(CellIndex{static_cast<std::int32_t>(i0), static_cast<std::int32_t>(j0)},
        Cell{n->height, n->variance});
      return;
    }
    const std::int64_t half = std::int64_t{1} << (level - 1);
    for (int q = 0; q < 4; ++q) {
      if (n->child[q] != nullptr) {
        visit_known(n->child[q], level - 1, i0 + (q & 1) * half, j0 + (q >> 1) * half, f);
      }
    }
  }

  template <class F>
  static void visit_box(Node* n, int level, std::int64_t i0, std::int64_t j0, const CellBox& box,
                        F& f) {
    if (level == 0) {
      f(CellIndex{static_cast<std::int32_t>(i0), static_cast<std::int32_t>(j0)}, n);
      return;
    }
    const std::int64_t half = std::int64_t{1} << (level - 1);
    for (int q = 0; q < 4; ++q) {
      Node* child = n->child[q];
      if (child == nullptr) continue;
      const std::int64_t ci = i0 + (q & 1) * half;
      const std::int64_t cj = j0 + (q >> 1) * half;
      if (ci >= box.max.i || ci + half <= box.min.i || cj >= box.max.j || cj + half <= box.min.j) {
        continue;
      }
      visit_box(child, level - 1, ci, cj, box, f);
    }
  }

  MapGeometry geometry_;
  WindowConfig window_config_;
  CellBox window_{};
  Node* root_ = nullptr;
  int depth_ = 0;
  std::int64_t origin_i_ = 0;
  std::int64_t origin_j_ = 0;
  std::size_t known_count_ = 0;
  std::size_t node_count_ = 0;
  std::size_t node_bytes_ = 0;
  /// Inclusive bounds of the known cells, 64-bit so INT32_MAX needs no special case here.
  std::int64_t known_min_i_ = 0, known_min_j_ = 0, known_max_i_ = -1, known_max_j_ = -1;
};

/// The paper's "no cache" case: every sample is a plain descent from the root.
static_assert(ElevationStorage<Quadtree>);

}  // namespace burrow::map
