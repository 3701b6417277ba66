#include "burrow/map/tiled_tree.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <utility>

namespace burrow::map {
namespace {

// A window list of more tiles than this a side (32 MiB of pointers) is not kept; such windows
// (above ~16 000 cells a side) read through the tree instead.
constexpr std::int64_t kMaxListSide = 2048;

constexpr unsigned kUpperMask = (1u << TiledTree::kUpperShift) - 1;
constexpr unsigned kLowerMask = (1u << TiledTree::kLowerShift) - 1;

constexpr std::int32_t kMaxOffset = INT16_MAX;  // offsets are kept in [-32767, 32767]
constexpr double kMmPerMetre = 1000.0;          // 1 / kHeightStep, exact

// log2 of the ratio between consecutive variance codes.
const double kLog2VarianceStep =
    std::log2(TiledTree::kVarianceMax / TiledTree::kVarianceMin) / 255.0;

// CellBox::around(robot, half) with the centre clamped so the box stays inside the signed
// 32-bit range (the same rule as Quadtree's window, so all storages agree).
CellBox window_around(CellIndex robot, std::int32_t half) {
  if (half < 0) return {};
  auto clamp_centre = [half](std::int32_t v) {
    const std::int64_t lo = std::int64_t{INT32_MIN} + half;
    const std::int64_t hi = std::int64_t{INT32_MAX} - half - 1;
    return static_cast<std::int32_t>(v < lo ? lo : (v > hi ? hi : v));
  };
  return CellBox::around({clamp_centre(robot.i), clamp_centre(robot.j)}, half);
}

// Byte b -> 8 bytes, byte t = bit t of b (little-endian memory order): the known flags of one
// tile row in one 8-byte store.
constexpr std::array<std::uint64_t, 256> make_byte_expansion() {
  std::array<std::uint64_t, 256> table{};
  for (unsigned b = 0; b < 256; ++b) {
    std::uint64_t v = 0;
    for (unsigned t = 0; t < 8; ++t) v |= static_cast<std::uint64_t>((b >> t) & 1u) << (8 * t);
    table[b] = v;
  }
  return table;
}
constexpr std::array<std::uint64_t, 256> kByteExpansion = make_byte_expansion();

void expand_known(std::uint64_t bits, int len, std::uint8_t* known) {
  if (std::endian::native == std::endian::little && len == 8) {
    std::memcpy(known, &kByteExpansion[bits & 0xffu], 8);
    return;
  }
  for (int t = 0; t < len; ++t) known[t] = static_cast<std::uint8_t>((bits >> t) & 1u);
}

// Deterministic dither in [0, 1) for the variance rounding of one fusion: a hash of everything
// that fusion depends on, so runs are reproducible and independent cells decorrelate.
double fusion_dither(std::uint64_t cell_key, const HeightMeasurement& z, std::uint8_t prior_code) {
  const std::uint64_t zbits =
      (static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(z.height)) << 32) |
      std::bit_cast<std::uint32_t>(z.variance);
  const std::uint64_t x =
      mix64(mix64(cell_key) ^ (zbits + 0x9e3779b97f4a7c15ULL * (prior_code + 1u)));
  return static_cast<double>(x >> 11) * 0x1p-53;
}

}  // namespace

double TiledTree::variance_step_ratio() {
  return std::exp2(kLog2VarianceStep);
}

const float* TiledTree::variance_table() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int c = 0; c < 256; ++c) {
      t[c] = static_cast<float>(kVarianceMin * std::exp2(c * kLog2VarianceStep));
    }
    return t;
  }();
  return table.data();
}

TiledTree::TiledTree(MapGeometry geometry, WindowConfig window, Options options)
    : geometry_(geometry),
      window_config_(window),
      options_(options),
      quantised_(options.quantised),
      half_cells_(geometry_.cells_for(window.half_extent_m)) {
  if (half_cells_ >= 0) {
    const std::int64_t width = 2 * std::int64_t{half_cells_} + 1;
    // Any `width` consecutive cells touch at most (width + 6) / 8 + 1 tiles.
    const std::int64_t side = (width + 6) / kTileSide + 1;
    if (side <= kMaxListSide) list_side_ = static_cast<std::uint32_t>(side);
  }
}

TiledTree::TiledTree(const TiledTree& o)
    : geometry_(o.geometry_),
      window_config_(o.window_config_),
      options_(o.options_),
      quantised_(o.quantised_),
      leaves_(o.leaves_),
      quantised_leaves_(o.quantised_leaves_),
      lowers_(o.lowers_),
      uppers_(o.uppers_),
      root_(o.root_),
      known_count_(o.known_count_),
      known_min_i_(o.known_min_i_),
      known_min_j_(o.known_min_j_),
      known_max_i_(o.known_max_i_),
      known_max_j_(o.known_max_j_),
      quant_stats_(o.quant_stats_),
      half_cells_(o.half_cells_),
      list_side_(o.list_side_),
      active_side_(o.active_side_),
      has_robot_(o.has_robot_),
      robot_(o.robot_),
      window_(o.window_),
      window_tile0_i_(o.window_tile0_i_),
      window_tile0_j_(o.window_tile0_j_),
      window_tiles_(o.window_tiles_.size(), nullptr) {
  // The list points into the other tree's pools: look the tiles up again in ours.
  refill_window_rows(0, active_side_, 0, active_side_);
}

TiledTree& TiledTree::operator=(const TiledTree& o) {
  if (this != &o) *this = TiledTree(o);
  return *this;
}

TiledTree::TiledTree(TiledTree&& o) noexcept
    : geometry_(o.geometry_),
      window_config_(o.window_config_),
      options_(o.options_),
      quantised_(o.quantised_),
      half_cells_(o.half_cells_),
      list_side_(o.list_side_) {
  steal(o);
}

TiledTree& TiledTree::operator=(TiledTree&& o) noexcept {
  if (this != &o) {
    geometry_ = o.geometry_;
    window_config_ = o.window_config_;
    options_ = o.options_;
    quantised_ = o.quantised_;
    half_cells_ = o.half_cells_;
    list_side_ = o.list_side_;
    steal(o);
  }
  return *this;
}

void TiledTree::steal(TiledTree& o) {
  // Chunks move with their pools, so the window list's pointers stay valid.
  leaves_ = std::move(o.leaves_);
  quantised_leaves_ = std::move(o.quantised_leaves_);
  lowers_ = std::move(o.lowers_);
  uppers_ = std::move(o.uppers_);
  root_ = std::move(o.root_);
  known_count_ = std::exchange(o.known_count_, 0);
  known_min_i_ = std::exchange(o.known_min_i_, INT32_MAX);
  known_min_j_ = std::exchange(o.known_min_j_, INT32_MAX);
  known_max_i_ = std::exchange(o.known_max_i_, INT32_MIN);
  known_max_j_ = std::exchange(o.known_max_j_, INT32_MIN);
  quant_stats_ = std::exchange(o.quant_stats_, {});
  active_side_ = std::exchange(o.active_side_, 0);
  has_robot_ = std::exchange(o.has_robot_, false);
  robot_ = std::exchange(o.robot_, {});
  window_ = std::exchange(o.window_, {});
  window_tile0_i_ = std::exchange(o.window_tile0_i_, 0);
  window_tile0_j_ = std::exchange(o.window_tile0_j_, 0);
  window_tiles_ = std::exchange(o.window_tiles_, {});
  // Accessors of either tree must drop their pointers.
  generation_ = std::max(generation_, o.generation_) + 1;
  o.generation_ = generation_ + 1;
  cache_.reset(generation_);
  o.cache_.reset(o.generation_);
}

template <bool kCreate>
TiledTree::TileHeader* TiledTree::descend(TileCache* cache, std::int32_t ti, std::int32_t tj) {
  const std::int32_t li = ti >> kLowerShift;
  const std::int32_t lj = tj >> kLowerShift;
  const std::uint64_t lower_key = pack(li, lj);
  LowerNode* lower;
  if (cache != nullptr && cache->lower_key == lower_key) {
    lower = cache->lower;
  } else {
    const std::uint64_t upper_key = pack(li >> kUpperShift, lj >> kUpperShift);
    UpperNode* upper;
    if (cache != nullptr && cache->upper_key == upper_key) {
      upper = cache->upper;
    } else {
      std::uint32_t index = root_.find(upper_key);
      if (index == IndexTable::kAbsent) {
        if constexpr (!kCreate) {
          return nullptr;
        } else {
          index = uppers_.allocate();
          root_.insert(upper_key, index);
        }
      }
      upper = uppers_.get(index);
      if (cache != nullptr) {
        cache->upper_key = upper_key;
        cache->upper = upper;
      }
    }
    const unsigned s = ((static_cast<unsigned>(li) & kUpperMask) << kUpperShift) |
                       (static_cast<unsigned>(lj) & kUpperMask);
    if (!occupied(*upper, s)) {
      if constexpr (!kCreate) {
        return nullptr;
      } else {
        upper->child[s] = lowers_.allocate();
        upper->mask[s >> 6] |= std::uint64_t{1} << (s & 63);
      }
    }
    lower = lowers_.get(upper->child[s]);
    if (cache != nullptr) {
      cache->lower_key = lower_key;
      cache->lower = lower;
    }
  }
  const unsigned q = ((static_cast<unsigned>(ti) & kLowerMask) << kLowerShift) |
                     (static_cast<unsigned>(tj) & kLowerMask);
  if (!occupied(*lower, q)) {
    if constexpr (!kCreate) {
      return nullptr;
    } else {
      const std::uint32_t index = quantised_ ? quantised_leaves_.allocate() : leaves_.allocate();
      lower->child[q] = index;
      lower->mask[q >> 6] |= std::uint64_t{1} << (q & 63);
      TileHeader* t = tile_ptr(index);
      // Keep the window list complete: a tile in its range is entered the moment it exists.
      if (TileHeader* const* w = window_slot(ti, tj)) window_tiles_[w - window_tiles_.data()] = t;
      return t;
    }
  }
  return tile_ptr(lower->child[q]);
}

template TiledTree::TileHeader* TiledTree::descend<false>(TileCache*, std::int32_t, std::int32_t);
template TiledTree::TileHeader* TiledTree::descend<true>(TileCache*, std::int32_t, std::int32_t);

void TiledTree::set(CellIndex c, const Cell& value) {
  set_in(lookup_or_create(cache_, c.i >> kTileShift, c.j >> kTileShift), c, value);
}

void TiledTree::set_in(TileHeader* t, CellIndex c, const Cell& value) {
  const unsigned k = cell_bit(c);
  if (quantised_) {
    store_quantised(static_cast<QuantTile*>(t), k, value, 0.5);
  } else {
    auto* p = static_cast<LeafTile*>(t);
    p->height[k] = value.height;
    p->variance[k] = value.variance;
  }
  const std::uint64_t bit = std::uint64_t{1} << k;
  if (!(t->known & bit)) {
    t->known |= bit;
    note_known(c);
  }
}

template <bool kQuantised>
void TiledTree::fuse_in(TileHeader* t, CellIndex c, const HeightMeasurement& z) {
  const unsigned k = cell_bit(c);
  const std::uint64_t bit = std::uint64_t{1} << k;
  if constexpr (kQuantised) {
    auto* q = static_cast<QuantTile*>(t);
    if (!(t->known & bit)) {
      store_quantised(q, k, first_measurement(z), 0.5);
      t->known |= bit;
      note_known(c);
      return;
    }
    const std::uint8_t code = q->variance_code[k];
    const Cell prior{dequantise_height(q->base_mm, q->offset[k]), variance_table()[code]};
    store_quantised(q, k, map::fuse(prior, z), fusion_dither(pack(c.i, c.j), z, code));
  } else {
    auto* p = static_cast<LeafTile*>(t);
    if (!(t->known & bit)) {
      const Cell v = first_measurement(z);
      p->height[k] = v.height;
      p->variance[k] = v.variance;
      t->known |= bit;
      note_known(c);
      return;
    }
    const Cell v = map::fuse(Cell{p->height[k], p->variance[k]}, z);
    p->height[k] = v.height;
    p->variance[k] = v.variance;
  }
}

template void TiledTree::fuse_in<false>(TileHeader*, CellIndex, const HeightMeasurement&);
template void TiledTree::fuse_in<true>(TileHeader*, CellIndex, const HeightMeasurement&);

void TiledTree::fuse(CellIndex c, const HeightMeasurement& z) {
  TileHeader* t = lookup_or_create(cache_, c.i >> kTileShift, c.j >> kTileShift);
  if (quantised_) {
    fuse_in<true>(t, c, z);
  } else {
    fuse_in<false>(t, c, z);
  }
}

template <bool kQuantised>
void TiledTree::fuse_batch(std::span<const CellMeasurement> batch) {
  for (const CellMeasurement& m : batch) {
    TileHeader* t = lookup_or_create(cache_, m.index.i >> kTileShift, m.index.j >> kTileShift);
    fuse_in<kQuantised>(t, m.index, m.measurement);
  }
}

void TiledTree::fuse_all(std::span<const CellMeasurement> batch) {
  if (quantised_) {
    fuse_batch<true>(batch);
  } else {
    fuse_batch<false>(batch);
  }
}

void TiledTree::store_quantised(QuantTile* q, unsigned k, const Cell& v, double dither) {
  // Height: the nearest millimetre (h * 1000 is exact in double for any float h).
  const double mm = static_cast<double>(v.height) * kMmPerMetre;
  std::int64_t h_mm;
  if (mm >= INT32_MIN && mm <= INT32_MAX) {
    h_mm = std::llround(mm);
  } else {
    ++quant_stats_.height_clamps;
    h_mm = std::isnan(mm) ? 0 : (mm < 0 ? INT32_MIN : INT32_MAX);
  }
  place_height(q, k, h_mm);

  // Variance: code c stands for kVarianceMin * r^c.
  const double var = v.variance;
  int code;
  if (!(var > 0.0) || !std::isfinite(var)) {
    ++quant_stats_.variance_clamps;
    code = var > 0.0 ? 255 : 0;  // +inf -> the largest; NaN, zero, negative -> the smallest
  } else {
    const double x = std::log2(var / kVarianceMin) / kLog2VarianceStep;
    if (x < -0.5 || x > 255.5) ++quant_stats_.variance_clamps;
    code = static_cast<int>(std::clamp(std::floor(x + dither), 0.0, 255.0));
  }
  q->variance_code[k] = static_cast<std::uint8_t>(code);
}

void TiledTree::place_height(QuantTile* q, unsigned k, std::int64_t mm) {
  const std::uint64_t others = q->known & ~(std::uint64_t{1} << k);
  if (others == 0) {  // alone in the tile: centre the base on it
    q->base_mm = static_cast<std::int32_t>(mm);
    q->offset[k] = 0;
    return;
  }
  const std::int64_t off = mm - q->base_mm;
  if (off >= -kMaxOffset && off <= kMaxOffset) {
    q->offset[k] = static_cast<std::int16_t>(off);
    return;
  }
  // Out of reach of the base. The other known cells span at most 2 * kMaxOffset: rebase to the
  // middle of the span including the new height if that fits, else clamp the new height to the
  // end of the representable range nearest to it (the others stay exact).
  std::int64_t lo = INT64_MAX, hi = INT64_MIN;
  for (std::uint64_t m = others; m != 0; m &= m - 1) {
    const std::int64_t h = std::int64_t{q->base_mm} + q->offset[std::countr_zero(m)];
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  std::int64_t base;
  if (std::max(hi, mm) - std::min(lo, mm) <= 2 * kMaxOffset) {
    const std::int64_t nlo = std::min(lo, mm);
    base = nlo + (std::max(hi, mm) - nlo) / 2;
    ++quant_stats_.rebases;
  } else {
    ++quant_stats_.height_clamps;
    if (mm > hi) {
      base = lo + kMaxOffset;
      mm = base + kMaxOffset;
    } else {
      base = hi - kMaxOffset;
      mm = base - kMaxOffset;
    }
    if (base != q->base_mm) ++quant_stats_.rebases;
  }
  const std::int64_t shift = std::int64_t{q->base_mm} - base;
  for (std::uint64_t m = others; m != 0; m &= m - 1) {
    const int c = std::countr_zero(m);
    q->offset[c] = static_cast<std::int16_t>(q->offset[c] + shift);
  }
  q->base_mm = static_cast<std::int32_t>(base);
  q->offset[k] = static_cast<std::int16_t>(mm - base);
}

std::optional<CellBox> TiledTree::known_bounds() const {
  if (known_count_ == 0) return std::nullopt;
  auto past = [](std::int32_t v) { return v == INT32_MAX ? INT32_MAX : v + 1; };
  return CellBox{{known_min_i_, known_min_j_}, {past(known_max_i_), past(known_max_j_)}};
}

MemoryUsage TiledTree::memory() const {
  MemoryUsage m;
  m.bytes = sizeof(*this) + leaves_.heap_bytes() + quantised_leaves_.heap_bytes() +
            lowers_.heap_bytes() + uppers_.heap_bytes() + root_.heap_bytes() +
            (window_tiles_.capacity() == 0 ? 0 : heap_block_bytes(window_tiles_.data()));
  m.known_cells = known_count_;
  return m;
}

void TiledTree::refill_window_rows(std::int64_t r0, std::int64_t r1, std::int64_t c0,
                                   std::int64_t c1) {
  TileCache cache;  // lower/upper node reuse between neighbouring entries
  cache.generation = generation_;
  const std::int64_t side = active_side_;
  for (std::int64_t r = r0; r < r1; ++r) {
    for (std::int64_t c = c0; c < c1; ++c) {
      window_tiles_[r * side + c] =
          descend<false>(&cache, static_cast<std::int32_t>(window_tile0_i_ + r),
                         static_cast<std::int32_t>(window_tile0_j_ + c));
    }
  }
}

void TiledTree::update_window(CellIndex robot) {
  if (has_robot_ && robot == robot_) return;
  has_robot_ = true;
  robot_ = robot;
  window_ = window_around(robot, half_cells_);
  if (list_side_ == 0) return;
  const std::int32_t t0i = window_.min.i >> kTileShift;
  const std::int32_t t0j = window_.min.j >> kTileShift;
  const std::int64_t side = list_side_;
  if (active_side_ == 0) {
    window_tiles_.assign(static_cast<std::size_t>(side * side), nullptr);
    active_side_ = list_side_;
    window_tile0_i_ = t0i;
    window_tile0_j_ = t0j;
    refill_window_rows(0, side, 0, side);
    return;
  }
  const std::int64_t di = std::int64_t{t0i} - window_tile0_i_;
  const std::int64_t dj = std::int64_t{t0j} - window_tile0_j_;
  if (di == 0 && dj == 0) return;  // the robot moved within the same tile range
  window_tile0_i_ = t0i;
  window_tile0_j_ = t0j;
  if (di >= side || -di >= side || dj >= side || -dj >= side) {
    refill_window_rows(0, side, 0, side);
    return;
  }
  // Shift in place: entry (r, c) takes (r + di, c + dj). Rows are walked so that a source row is
  // read before it is overwritten; memmove handles the overlap within a row when di == 0.
  TileHeader** list = window_tiles_.data();
  const std::int64_t keep = side - (dj < 0 ? -dj : dj);
  const std::int64_t dst_c = dj < 0 ? -dj : 0;
  const std::int64_t src_c = dj > 0 ? dj : 0;
  auto move_row = [&](std::int64_t r) {
    const std::int64_t src = r + di;
    if (src < 0 || src >= side) return;
    std::memmove(list + r * side + dst_c, list + src * side + src_c,
                 static_cast<std::size_t>(keep) * sizeof(TileHeader*));
  };
  if (di >= 0) {
    for (std::int64_t r = 0; r < side; ++r) move_row(r);
  } else {
    for (std::int64_t r = side - 1; r >= 0; --r) move_row(r);
  }
  // Look up what entered: whole rows without a source, then the new columns of the others.
  const std::int64_t kept_r0 = di < 0 ? -di : 0;
  const std::int64_t kept_r1 = di > 0 ? side - di : side;
  refill_window_rows(0, kept_r0, 0, side);
  refill_window_rows(kept_r1, side, 0, side);
  if (dj > 0) refill_window_rows(kept_r0, kept_r1, side - dj, side);
  if (dj < 0) refill_window_rows(kept_r0, kept_r1, 0, -dj);
}

TiledTree::View TiledTree::view(const CellBox& box) const {
  return View(*this, box);
}

void TiledTree::View::read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                               std::uint8_t* known) const {
  if (n <= 0) return;
  const TiledTree& tree = *tree_;
  const std::int32_t ti = i >> kTileShift;
  const unsigned row_first = static_cast<unsigned>(i & (kTileSide - 1)) << kTileShift;
  // The window list's row of tile row ti, when it has one.
  TileHeader* const* list_row = nullptr;
  const auto di = static_cast<std::uint32_t>(ti - tree.window_tile0_i_);
  if (di < tree.active_side_)
    list_row = tree.window_tiles_.data() + std::size_t{di} * tree.active_side_;

  const std::int64_t end = std::int64_t{j0} + n;
  for (std::int64_t j = j0; j < end;) {
    const auto jj = static_cast<std::int32_t>(j);
    const std::int32_t tj = jj >> kTileShift;
    const unsigned col = static_cast<unsigned>(jj & (kTileSide - 1));
    const int len = static_cast<int>(std::min<std::int64_t>(kTileSide - col, end - j));
    const auto dj = static_cast<std::uint32_t>(tj - tree.window_tile0_j_);
    const TileHeader* t =
        list_row != nullptr && dj < tree.active_side_ ? list_row[dj] : tree.lookup(cache_, ti, tj);
    float* hd = h != nullptr ? h + (j - j0) : nullptr;
    std::uint8_t* kd = known + (j - j0);
    if (t == nullptr) {
      if (hd != nullptr) std::memset(hd, 0, static_cast<std::size_t>(len) * sizeof(float));
      std::memset(kd, 0, static_cast<std::size_t>(len));
    } else {
      const unsigned first = row_first + col;
      const std::uint64_t bits = t->known >> first;
      expand_known(bits, len, kd);
      if (hd == nullptr) {
        // known flags only
      } else if (!tree.quantised_) {
        // A plain tile's unknown cells hold 0 (tiles start zeroed and only a write that makes a
        // cell known stores into it), so the heights copy as they are.
        std::memcpy(hd, static_cast<const LeafTile*>(t)->height + first,
                    static_cast<std::size_t>(len) * sizeof(float));
      } else {
        const auto* q = static_cast<const QuantTile*>(t);
        for (int c = 0; c < len; ++c) {
          hd[c] = ((bits >> c) & 1u) ? dequantise_height(q->base_mm, q->offset[first + c]) : 0.0f;
        }
      }
    }
    j += len;
  }
}

void TiledTree::clear() {
  leaves_.clear();
  quantised_leaves_.clear();
  lowers_.clear();
  uppers_.clear();
  root_.clear();
  known_count_ = 0;
  known_min_i_ = known_min_j_ = INT32_MAX;
  known_max_i_ = known_max_j_ = INT32_MIN;
  quant_stats_ = {};
  std::fill(window_tiles_.begin(), window_tiles_.end(), nullptr);  // the window itself stays
  ++generation_;
  cache_.reset(generation_);
}

}  // namespace burrow::map
