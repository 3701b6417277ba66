#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "burrow/map/leaf_view.h"
#include "burrow/map/quadtree.h"
#include "burrow/map/storage.h"

namespace burrow::map {

/// The paper's contribution (section 3.1): the Quadtree plus a robot-centric uniform grid of
/// references to its leaves (nullptr = unknown cell) covering window(), the
/// (2 h + 1) x (2 h + 1) square around the robot, h = cells_for(half_extent_m). Measurements and
/// the per-scan processes touch only that square, so they get grid-speed access (one pointer
/// dereference) while the map itself keeps the quadtree's memory footprint.
///
/// Consistency. Every write inside the window goes through the reference grid: a hit writes the
/// leaf directly; a miss (unknown cell) creates the leaf through the tree and stores its pointer.
/// Writes outside the window go to the tree. Leaves never move, so the grid and the tree cannot
/// disagree (cache_consistent() checks this by brute force).
///
/// Window update. The grid is a torus: a cell keeps its slot while it stays in the window, so
/// when the robot moves only the newly exposed rows and columns are cleared and looked up in the
/// tree (one visit of the tree restricted to each exposed strip); without overlap the grid is
/// rebuilt. Nothing happens while the robot stays in the same cell. Before the first
/// update_window() the window is empty and everything goes to the tree.
///
/// Memory: the tree's memory + the reference grid's capacity * sizeof(Node*) + sizeof(*this)
/// (sizeof(*this) includes the embedded tree object, which is therefore counted once).
class CachedQuadtree {
 public:
  using Node = Quadtree::Node;
  using View = LeafView<CachedQuadtree>;

  /// Throws std::invalid_argument unless 0 <= half_extent_m and the window has at most 8192
  /// cells each side of the robot.
  explicit CachedQuadtree(MapGeometry geometry = MapGeometry{}, WindowConfig window = {});
  CachedQuadtree(const CachedQuadtree& other);  ///< deep copy; the grid is rebuilt from the copy
  CachedQuadtree& operator=(const CachedQuadtree& other);
  CachedQuadtree(CachedQuadtree&& other) noexcept;
  CachedQuadtree& operator=(CachedQuadtree&& other) noexcept;
  ~CachedQuadtree() = default;

  const MapGeometry& geometry() const { return tree_.geometry(); }

  std::optional<Cell> find(CellIndex c) const {
    const Node* n = find_leaf(c);
    if (n == nullptr) return std::nullopt;
    return Cell{n->height, n->variance};
  }
  bool is_known(CellIndex c) const { return find_leaf(c) != nullptr; }

  void set(CellIndex c, const Cell& value);
  void fuse(CellIndex c, const HeightMeasurement& z);
  void fuse_all(std::span<const CellMeasurement> batch);

  std::size_t known_cells() const { return tree_.known_cells(); }
  std::optional<CellBox> known_bounds() const { return tree_.known_bounds(); }
  MemoryUsage memory() const;

  /// The robot is at `robot`: move the reference grid there (centre clamped, as for Quadtree, so
  /// the window stays inside the 32-bit index range).
  void update_window(CellIndex robot);
  CellBox window() const { return window_; }
  const WindowConfig& window_config() const { return tree_.window_config(); }

  View view(const CellBox& box) const;
  /// Cells j0 .. j0 + n - 1 of row i (the MapView row read): the part inside the window from
  /// the reference grid, the rest by tree descents.
  void read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                std::uint8_t* known) const;

  template <class F>
  void for_each_known(F&& f) const {
    tree_.for_each_known(f);
  }

  /// Forgets every cell; the window and the grid's allocation stay.
  void clear();

  const Quadtree& tree() const { return tree_; }

  /// The leaf of `c` (nullptr when unknown): from the reference grid inside the window, from a
  /// tree descent outside.
  Node* find_leaf(CellIndex c) const {
    return window_.contains(c) ? refs_[slot(c)] : tree_.find_leaf(c);
  }

  /// Brute force: for every cell of the window, the grid's reference equals the tree's leaf.
  bool cache_consistent() const;

 private:
  /// Slot of a window cell: the window's minimum corner sits at (row_offset_, col_offset_) of
  /// the torus.
  std::int32_t physical_row(std::int32_t i) const {
    const std::int32_t r = (i - window_.min.i) + row_offset_;
    return r >= side_ ? r - side_ : r;
  }
  std::int32_t physical_col(std::int32_t j) const {
    const std::int32_t q = (j - window_.min.j) + col_offset_;
    return q >= side_ ? q - side_ : q;
  }
  std::size_t slot(CellIndex c) const {
    return static_cast<std::size_t>(physical_row(c.i)) * static_cast<std::size_t>(side_) +
           static_cast<std::size_t>(physical_col(c.j));
  }
  void set_ref(std::size_t s, Node* leaf) {
    refs_[s] = leaf;
    known_[s] = leaf != nullptr ? 1 : 0;
  }
  /// Clears the slots of `region` (inside the window) and fills them from the tree.
  void refill(const CellBox& region);
  void rebuild();

  Quadtree tree_;
  std::int32_t half_ = 0;  ///< cells each side of the robot
  std::int32_t side_ = 1;  ///< 2 half_ + 1
  CellBox window_{};
  std::int32_t row_offset_ = 0;
  std::int32_t col_offset_ = 0;
  std::vector<Node*> refs_;  ///< side_ x side_, row-major over the torus; empty before a window
  /// known_[s] == (refs_[s] != nullptr), packed: processes that need only which cells are known
  /// (growing, the cost map, frontiers) copy a row of it instead of testing 8-byte references.
  std::vector<std::uint8_t> known_;
};

/// Reads through the reference grid inside the window and through the tree outside it; a box
/// inside window() never searches the tree.
static_assert(ElevationStorage<CachedQuadtree>);

}  // namespace burrow::map
