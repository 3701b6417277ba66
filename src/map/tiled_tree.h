#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "burrow/map/storage.h"
#include "burrow/map/tile_pool.h"

namespace burrow::map {

/// Options of TiledTree (outside the class so it can be a defaulted constructor argument).
struct TiledTreeOptions {
  /// Store heights as int16 millimetre offsets from a per-tile base and variances as an 8-bit
  /// log-scale code (3.25 B a cell instead of 8.125 B). Not bit-for-bit equal to DenseGrid; see
  /// "Quantised mode" below for the error bounds.
  bool quantised = false;
};

/// What the quantiser had to give up on (quantised mode only).
struct QuantisationStats {
  std::size_t height_clamps = 0;    ///< height not representable within the tile (or not finite)
  std::size_t variance_clamps = 0;  ///< variance outside [kVarianceMin, kVarianceMax] or not > 0
  std::size_t rebases = 0;          ///< tile base moved to make room for a height (lossless)
};

/// Lookup statistics of an Accessor (or a View): where each tile lookup was answered.
struct AccessorStats {
  std::size_t window_hits = 0;  ///< from the window's tile list
  std::size_t slot_hits = 0;    ///< from one of the accessor's cached leaf slots
  std::size_t descents = 0;     ///< walked down the tree (found or not)
};

/// burrow's own storage: a shallow, wide tree of 8 x 8 cell tiles in the style of OpenVDB.
///
/// Shape (per axis; both axes alike, signed 32-bit cell indices over their full range):
///   cell (i, j) -> leaf tile (i >> 3, j >> 3)        8 x 8 cells, struct of arrays
///   tile        -> lower node (ti >> 4, tj >> 4)     16 x 16 leaf slots  (128 x 128 cells)
///   lower       -> upper node (li >> 5, lj >> 5)     32 x 32 lower slots (4096 x 4096 cells)
///   upper       -> root: an open-addressing hash table keyed by the upper-node coordinate.
/// Shifts are arithmetic, so negative indices floor correctly. Inner nodes hold uint32 indices
/// into chunked pools plus an occupancy bitmask; a cell's bit in its tile is (i & 7) * 8 + (j & 7),
/// so one row of a tile is one byte of the known mask and 8 consecutive floats. Nothing is ever
/// freed before clear(), so tile addresses are stable and the window list / accessors keep raw
/// pointers.
///
/// Window. The tiles covering window() (the square around the robot) are held in a small 2-D
/// array of tile pointers (nullptr for absent tiles), shifted in place when update_window() moves
/// the robot across a tile border. A tile created inside that range is entered at once, so the
/// list is never stale. find(), fuse_all(), accessors and views look there first; outside it an
/// Accessor's 8 most recently used tiles (LRU, keyed by tile coordinate, so a stencil on a tile
/// corner does not thrash) and then its cached lower/upper node answer before the root table.
/// The window is CellBox::around(robot, cells_for(half_extent_m)) with the centre clamped so
/// the box stays inside the 32-bit range (as Quadtree does); very large windows (above 2048
/// tiles a side, ~16 000 cells) keep no list and read through the accessors and the tree.
///
/// Memory (memory()): sizeof(*this) + every heap block as glibc hands it out
/// (malloc_usable_size + 8-byte chunk header): the leaf-pool chunks (capacity, including the
/// unused tail of the last chunk), the lower and upper node pools, the chunk pointer arrays, the
/// root table's slot array (its capacity) and the window list. A full plain tile is 520 B
/// (8.125 B a cell), a quantised one 208 B (3.25 B a cell).
///
/// Quantised mode (Options{.quantised = true}). Height: rounded to the global 1 mm grid
/// (kHeightStep) and stored as an int16 offset from the tile's base, kept as an integer number of
/// millimetres (so rebasing is exact). A height more than 32.767 m from the base rebases the tile
/// (base to the middle of its known span) when the span stays within 65.534 m; beyond that the
/// new height is clamped to the nearest representable value (counted, QuantisationStats).
/// Variance: 8-bit code c, v = kVarianceMin * r^c, r = (kVarianceMax / kVarianceMin)^(1/255)
/// ~ 1.0945 (a step of 9.45 %) over 1e-8 .. 1e2 m^2; outside that it is clamped (counted).
/// set() and the first measurement round to nearest: |h' - h| <= 0.5 mm (+ half a float ulp of
/// h), v' / v within r^(+-1/2). fuse() dequantises the prior, applies map::fuse() exactly as the
/// plain mode does and requantises. Each fusion is thus within 0.5 mm (height, to nearest) and
/// one step (variance) of the exact update of the stored prior. Over a sequence:
///  - heights: every update is a convex combination of prior and measurement rounded to the mm
///    grid, so a cell's height never leaves [floor_mm(min z), ceil_mm(max z)] of its measurements;
///  - variances are rounded with a deterministic dither (stochastic rounding, a hash of cell and
///    measurement), unbiased in log scale, so they keep shrinking like 1/k instead of sticking
///    once a fusion changes them by less than half a step (to-nearest would stick after ~20
///    equal fusions, ~13x too large after 300). As 1/v grows additively, an earlier relative
///    error is scaled down by each update; after k equal fusions the log error is a weighted
///    mean of the dither errors: zero mean, standard deviation <= 0.045 sqrt(k / 3) (0.26 for
///    k = 100; 0.19 measured);
///  - the weights follow from the variances, so heights get somewhat noisier than unquantised:
///    100 fusions of 2 cm noise give 2.7 mm rms error against 2.0 mm (tests/map/tiled_tree_test).
class TiledTree {
  struct TileHeader;
  struct TileCache;

 public:
  using Options = TiledTreeOptions;
  class Accessor;
  class View;

  static constexpr int kTileShift = 3;   ///< 8 x 8 cells a tile
  static constexpr int kLowerShift = 4;  ///< 16 x 16 tiles a lower node
  static constexpr int kUpperShift = 5;  ///< 32 x 32 lower nodes an upper node
  static constexpr int kTileSide = 1 << kTileShift;
  static constexpr int kTileCells = kTileSide * kTileSide;

  static constexpr double kHeightStep = 1e-3;   ///< metres (quantised mode)
  static constexpr double kVarianceMin = 1e-8;  ///< m^2, code 0 (quantised mode)
  static constexpr double kVarianceMax = 1e2;   ///< m^2, code 255
  /// r, the ratio between consecutive variance codes.
  static double variance_step_ratio();

  explicit TiledTree(MapGeometry geometry = MapGeometry{}, WindowConfig window = {},
                     Options options = {});
  TiledTree(const TiledTree& other);  ///< deep copy
  TiledTree& operator=(const TiledTree& other);
  TiledTree(TiledTree&& other) noexcept;  ///< leaves `other` empty
  TiledTree& operator=(TiledTree&& other) noexcept;
  ~TiledTree() = default;

  const MapGeometry& geometry() const { return geometry_; }
  const Options& options() const { return options_; }

  std::optional<Cell> find(CellIndex c) const {
    const TileHeader* t = find_tile(c.i >> kTileShift, c.j >> kTileShift);
    const unsigned k = cell_bit(c);
    if (t == nullptr || !((t->known >> k) & 1u)) return std::nullopt;
    return cell_at(t, k);
  }
  bool is_known(CellIndex c) const {
    const TileHeader* t = find_tile(c.i >> kTileShift, c.j >> kTileShift);
    return t != nullptr && ((t->known >> cell_bit(c)) & 1u);
  }

  void set(CellIndex c, const Cell& value);
  void fuse(CellIndex c, const HeightMeasurement& z);
  void fuse_all(std::span<const CellMeasurement> batch);

  std::size_t known_cells() const { return known_count_; }
  /// Tight box of the known cells. A half-open CellBox cannot hold INT32_MAX + 1, so a cell at
  /// index INT32_MAX widens it only up to max = INT32_MAX (as Quadtree does).
  std::optional<CellBox> known_bounds() const;
  MemoryUsage memory() const;
  std::size_t tile_count() const { return quantised_ ? quantised_leaves_.size() : leaves_.size(); }
  const QuantisationStats& quantisation_stats() const { return quant_stats_; }

  /// No-op when the robot cell is unchanged; otherwise moves the window and its tile list.
  void update_window(CellIndex robot);
  CellBox window() const { return window_; }
  const WindowConfig& window_config() const { return window_config_; }

  View view(const CellBox& box) const;

  template <class F>
  void for_each_known(F&& f) const;

  void clear();

 private:
  struct TileHeader {
    std::uint64_t known = 0;  ///< bit (i & 7) * 8 + (j & 7)
  };
  struct LeafTile : TileHeader {
    float height[kTileCells];
    float variance[kTileCells];
  };
  struct QuantTile : TileHeader {
    std::int32_t base_mm;             ///< height of offset 0, millimetres
    std::int16_t offset[kTileCells];  ///< millimetres from base_mm
    std::uint8_t variance_code[kTileCells];
  };
  static_assert(sizeof(LeafTile) == 520 && sizeof(QuantTile) == 208);  ///< what memory() assumes
  static constexpr unsigned kLowerSlots = 1u << (2 * kLowerShift);
  static constexpr unsigned kUpperSlots = 1u << (2 * kUpperShift);
  struct LowerNode {
    std::uint64_t mask[kLowerSlots / 64];
    std::uint32_t child[kLowerSlots];  ///< index into the leaf pool
  };
  struct UpperNode {
    std::uint64_t mask[kUpperSlots / 64];
    std::uint32_t child[kUpperSlots];  ///< index into the lower pool
  };
  template <class Node>
  static bool occupied(const Node& n, unsigned s) {
    return (n.mask[s >> 6] >> (s & 63)) & 1u;
  }

  static constexpr std::uint64_t pack(std::int32_t a, std::int32_t b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
           static_cast<std::uint32_t>(b);
  }
  static unsigned cell_bit(CellIndex c) {
    return (static_cast<unsigned>(c.i & (kTileSide - 1)) << kTileShift) |
           static_cast<unsigned>(c.j & (kTileSide - 1));
  }

  /// The cache an Accessor or a View carries (and the tree itself, for set/fuse/fuse_all).
  struct TileCache {
    static constexpr int kSlots = 8;
    /// No real tile has coordinate INT32_MAX (tile coordinates are below 2^28).
    static constexpr std::uint64_t kNoKey = std::uint64_t{0x7fffffff} << 32;  ///< (INT32_MAX, 0)
    std::uint64_t key[kSlots] = {kNoKey, kNoKey, kNoKey, kNoKey,
                                 kNoKey, kNoKey, kNoKey, kNoKey};  // most recent first
    TileHeader* tile[kSlots] = {};
    std::uint64_t lower_key = kNoKey;
    std::uint64_t upper_key = kNoKey;
    LowerNode* lower = nullptr;
    UpperNode* upper = nullptr;
    std::uint64_t generation = 0;  ///< the tree's generation the pointers belong to
    AccessorStats stats;

    void reset(std::uint64_t gen) {
      const AccessorStats keep = stats;
      *this = TileCache{};
      stats = keep;
      generation = gen;
    }
    TileHeader* hit(std::uint64_t k) {
      for (int s = 0; s < kSlots; ++s) {
        if (key[s] == k) {
          TileHeader* t = tile[s];
          for (int r = s; r > 0; --r) {  // move to front (LRU order)
            key[r] = key[r - 1];
            tile[r] = tile[r - 1];
          }
          key[0] = k;
          tile[0] = t;
          ++stats.slot_hits;
          return t;
        }
      }
      return nullptr;
    }
    void push_front(std::uint64_t k, TileHeader* t) {
      for (int r = kSlots - 1; r > 0; --r) {
        key[r] = key[r - 1];
        tile[r] = tile[r - 1];
      }
      key[0] = k;
      tile[0] = t;
    }
  };

  /// The window list entry of tile (ti, tj), or nullptr when the tile is outside its range.
  TileHeader* const* window_slot(std::int32_t ti, std::int32_t tj) const {
    const auto di = static_cast<std::uint32_t>(ti - window_tile0_i_);
    const auto dj = static_cast<std::uint32_t>(tj - window_tile0_j_);
    if (di >= active_side_ || dj >= active_side_) return nullptr;
    return window_tiles_.data() + std::size_t{di} * active_side_ + dj;
  }
  /// Window list, else a descent without cache (thread-safe for concurrent readers).
  const TileHeader* find_tile(std::int32_t ti, std::int32_t tj) const {
    if (TileHeader* const* w = window_slot(ti, tj)) return *w;
    return const_cast<TiledTree*>(this)->descend<false>(nullptr, ti, tj);
  }
  /// Window list, else the cache's slots, else a descent (the result enters the slots).
  TileHeader* lookup(TileCache& cache, std::int32_t ti, std::int32_t tj) const {
    if (TileHeader* const* w = window_slot(ti, tj)) {
      ++cache.stats.window_hits;
      return *w;
    }
    if (cache.generation != generation_) cache.reset(generation_);
    const std::uint64_t key = pack(ti, tj);
    if (TileHeader* t = cache.hit(key)) return t;
    ++cache.stats.descents;
    TileHeader* t = const_cast<TiledTree*>(this)->descend<false>(&cache, ti, tj);
    if (t != nullptr) cache.push_front(key, t);
    return t;
  }
  TileHeader* lookup_or_create(TileCache& cache, std::int32_t ti, std::int32_t tj) {
    if (TileHeader* const* w = window_slot(ti, tj)) {
      ++cache.stats.window_hits;
      if (*w != nullptr) return *w;
      if (cache.generation != generation_) cache.reset(generation_);
      return descend<true>(&cache, ti, tj);  // enters the new tile into the list
    }
    if (cache.generation != generation_) cache.reset(generation_);
    const std::uint64_t key = pack(ti, tj);
    if (TileHeader* t = cache.hit(key)) return t;
    ++cache.stats.descents;
    TileHeader* t = descend<true>(&cache, ti, tj);
    cache.push_front(key, t);
    return t;
  }
  /// Root -> upper -> lower -> leaf. kCreate makes missing nodes (and enters a new leaf into the
  /// window list); otherwise returns nullptr for a missing tile. `cache` may be null.
  template <bool kCreate>
  TileHeader* descend(TileCache* cache, std::int32_t ti, std::int32_t tj);

  const TileHeader* tile_ptr(std::uint32_t index) const {
    if (quantised_) return quantised_leaves_.get(index);
    return leaves_.get(index);
  }
  TileHeader* tile_ptr(std::uint32_t index) {
    if (quantised_) return quantised_leaves_.get(index);
    return leaves_.get(index);
  }

  static float dequantise_height(std::int32_t base_mm, std::int16_t offset) {
    return static_cast<float>(static_cast<double>(std::int64_t{base_mm} + offset) * kHeightStep);
  }
  static const float* variance_table();  ///< 256 decoded variance codes
  Cell cell_at(const TileHeader* t, unsigned k) const {
    if (quantised_) {
      const auto* q = static_cast<const QuantTile*>(t);
      return {dequantise_height(q->base_mm, q->offset[k]), variance_table()[q->variance_code[k]]};
    }
    const auto* p = static_cast<const LeafTile*>(t);
    return {p->height[k], p->variance[k]};
  }

  void note_known(CellIndex c) {
    ++known_count_;
    known_min_i_ = std::min(known_min_i_, c.i);
    known_min_j_ = std::min(known_min_j_, c.j);
    known_max_i_ = std::max(known_max_i_, c.i);
    known_max_j_ = std::max(known_max_j_, c.j);
  }
  void set_in(TileHeader* t, CellIndex c, const Cell& value);
  template <bool kQuantised>
  void fuse_in(TileHeader* t, CellIndex c, const HeightMeasurement& z);
  template <bool kQuantised>
  void fuse_batch(std::span<const CellMeasurement> batch);
  /// Stores a (fused) value into a quantised tile; `dither` in [0, 1) is added before flooring
  /// the variance code (0.5: round to nearest).
  void store_quantised(QuantTile* q, unsigned k, const Cell& v, double dither);
  void place_height(QuantTile* q, unsigned k, std::int64_t mm);

  void refill_window_rows(std::int64_t r0, std::int64_t r1, std::int64_t c0, std::int64_t c1);
  void steal(TiledTree& other);

  MapGeometry geometry_;
  WindowConfig window_config_;
  Options options_;
  bool quantised_ = false;

  ChunkedPool<LeafTile, 3, 6> leaves_;             ///< full chunks of 64 tiles (33 KB)
  ChunkedPool<QuantTile, 3, 7> quantised_leaves_;  ///< full chunks of 128 tiles (27 KB)
  ChunkedPool<LowerNode, 0, 4> lowers_;            ///< full chunks of 16 nodes (17 KB)
  ChunkedPool<UpperNode, 0, 2> uppers_;            ///< full chunks of 4 nodes (17 KB)
  IndexTable root_;                                ///< upper-node coordinate -> upper pool index

  std::size_t known_count_ = 0;
  std::int32_t known_min_i_ = INT32_MAX, known_min_j_ = INT32_MAX;  ///< inclusive known bounds
  std::int32_t known_max_i_ = INT32_MIN, known_max_j_ = INT32_MIN;
  QuantisationStats quant_stats_;

  /// Window and its tile list: tiles [window_tile0_i_, window_tile0_i_ + side) x [window_tile0_j_,
  /// window_tile0_j_ + side), row-major.
  std::int32_t half_cells_ = 0;
  std::uint32_t list_side_ = 0;    ///< side of the list for this window size (0: none)
  std::uint32_t active_side_ = 0;  ///< list_side_ once a window is set, else 0
  bool has_robot_ = false;
  CellIndex robot_{};
  CellBox window_{};
  std::int32_t window_tile0_i_ = 0, window_tile0_j_ = 0;
  std::vector<TileHeader*> window_tiles_;

  /// Bumped by clear() and assignment: caches of an older generation drop their pointers.
  std::uint64_t generation_ = 1;
  TileCache cache_;  ///< for set(), fuse(), fuse_all()
};

/// Reads and writes through a private cache of recently used tiles. Bound to one tree; stays
/// valid across the tree's clear() (it notices and drops its pointers). Not thread-safe itself,
/// but several accessors may read one tree concurrently while nobody writes.
class TiledTree::Accessor {
 public:
  static constexpr int kSlots = TileCache::kSlots;

  explicit Accessor(TiledTree& tree) : tree_(&tree) {}

  std::optional<Cell> find(CellIndex c) {
    const TileHeader* t = tree_->lookup(cache_, c.i >> kTileShift, c.j >> kTileShift);
    const unsigned k = cell_bit(c);
    if (t == nullptr || !((t->known >> k) & 1u)) return std::nullopt;
    return tree_->cell_at(t, k);
  }
  bool is_known(CellIndex c) {
    const TileHeader* t = tree_->lookup(cache_, c.i >> kTileShift, c.j >> kTileShift);
    return t != nullptr && ((t->known >> cell_bit(c)) & 1u);
  }
  void set(CellIndex c, const Cell& value) {
    tree_->set_in(tree_->lookup_or_create(cache_, c.i >> kTileShift, c.j >> kTileShift), c, value);
  }
  void fuse(CellIndex c, const HeightMeasurement& z) {
    TileHeader* t = tree_->lookup_or_create(cache_, c.i >> kTileShift, c.j >> kTileShift);
    if (tree_->quantised_) {
      tree_->fuse_in<true>(t, c, z);
    } else {
      tree_->fuse_in<false>(t, c, z);
    }
  }

  const AccessorStats& stats() const { return cache_.stats; }

 private:
  TiledTree* tree_;
  TileCache cache_;
};

/// A read view of a box. Tiles in the window come from the tile list, others through the view's
/// own accessor cache (so a view is cheap to copy and each thread should use its own).
class TiledTree::View {
 public:
  View(const TiledTree& tree, const CellBox& box) : tree_(&tree), box_(box) {}

  CellBox box() const { return box_; }
  CellSample sample(CellIndex c) const {
    const TileHeader* t = tree_->lookup(cache_, c.i >> kTileShift, c.j >> kTileShift);
    const unsigned k = cell_bit(c);
    if (t == nullptr || !((t->known >> k) & 1u)) return {};
    const Cell v = tree_->cell_at(t, k);
    return {v.height, v.variance, true};
  }
  /// Copies runs of up to 8 cells a tile: the tile row's byte of the known mask expands to the
  /// known flags, heights are copied where known and 0 elsewhere.
  void read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                std::uint8_t* known) const;

  const AccessorStats& stats() const { return cache_.stats; }

 private:
  const TiledTree* tree_;
  CellBox box_;
  mutable TileCache cache_;
};

template <class F>
void TiledTree::for_each_known(F&& f) const {
  root_.for_each([&](std::uint64_t key, std::uint32_t upper_index) {
    // Coordinates are rebuilt in uint32 arithmetic (left shifts of negatives would be UB before
    // C++20 and are flagged by some sanitizers), then converted back.
    const auto ui = static_cast<std::uint32_t>(key >> 32);
    const auto uj = static_cast<std::uint32_t>(key);
    const UpperNode& upper = *uppers_.get(upper_index);
    for (unsigned uw = 0; uw < kUpperSlots / 64; ++uw) {
      for (std::uint64_t um = upper.mask[uw]; um != 0; um &= um - 1) {
        const unsigned s = uw * 64 + static_cast<unsigned>(std::countr_zero(um));
        const std::uint32_t li = (ui << kUpperShift) | (s >> kUpperShift);
        const std::uint32_t lj = (uj << kUpperShift) | (s & ((1u << kUpperShift) - 1));
        const LowerNode& lower = *lowers_.get(upper.child[s]);
        for (unsigned lw = 0; lw < kLowerSlots / 64; ++lw) {
          for (std::uint64_t lm = lower.mask[lw]; lm != 0; lm &= lm - 1) {
            const unsigned q = lw * 64 + static_cast<unsigned>(std::countr_zero(lm));
            const std::uint32_t ti = (li << kLowerShift) | (q >> kLowerShift);
            const std::uint32_t tj = (lj << kLowerShift) | (q & ((1u << kLowerShift) - 1));
            const auto i0 = static_cast<std::int32_t>(ti << kTileShift);
            const auto j0 = static_cast<std::int32_t>(tj << kTileShift);
            const TileHeader* t = tile_ptr(lower.child[q]);
            for (std::uint64_t km = t->known; km != 0; km &= km - 1) {
              const auto k = static_cast<unsigned>(std::countr_zero(km));
              f(CellIndex{i0 + static_cast<std::int32_t>(k >> kTileShift),
                          j0 + static_cast<std::int32_t>(k & (kTileSide - 1))},
                cell_at(t, k));
            }
          }
        }
      }
    }
  });
}

static_assert(ElevationStorage<TiledTree>);
static_assert(MapView<TiledTree::View>);

}  // namespace burrow::map
