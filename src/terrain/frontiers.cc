#include "burrow/terrain/frontiers.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "burrow/map/cpu_dispatch.h"

namespace burrow::terrain {

namespace detail {

BURROW_ROW_KERNEL
void frontier_row(const std::uint8_t* up, const std::uint8_t* traversable, const std::uint8_t* down,
                  const std::uint8_t* grown, std::int32_t n, std::uint8_t* frontier) {
  const std::uint8_t* t = traversable;
  // Bitwise, without branches, so that the loops vectorise.
  // Known: what the map knows (codes below kUnknown); a bridged cell counts as unknown.
  auto node = [&](std::int32_t j) { return (t[j] < kUnknown) & (grown[j] == kTraversable); };
  if (!(up && down) || n <= 2) {
    // The first or last row of the box, or a row of at most two cells: every node has an
    // unknown neighbour outside the box.
    for (std::int32_t j = 0; j < n; ++j) frontier[j] = static_cast<std::uint8_t>(node(j));
    return;
  }
  frontier[0] = static_cast<std::uint8_t>(node(0));  // the left neighbour is outside
  for (std::int32_t j = 1; j + 1 < n; ++j) {
    const int all_known =
        (up[j] < kUnknown) & (down[j] < kUnknown) & (t[j - 1] < kUnknown) & (t[j + 1] < kUnknown);
    frontier[j] = static_cast<std::uint8_t>(node(j) & (all_known ^ 1));
  }
  frontier[n - 1] = static_cast<std::uint8_t>(node(n - 1));  // the right neighbour is outside
}

}  // namespace detail

// The split is done in place over cells_: a range of cells is rearranged into its 8-connected
// components, each sorted (components()); a component small enough becomes a group, a larger
// one is halved in place (halve()) and each half is split again. Marks only grow (generation_),
// so no clearing between ranges or calls.
std::vector<FrontierCluster> FrontierClusterer::cluster(const TerrainLayers& layers,
                                                        const TerrainConfig& config) {
  detail::require_layer(layers, layers.frontier.size(), "frontier");
  if (config.cluster_max_size < 1 || config.frontier_min_cells < 1) {
    validate(config);  // throws with the reason
  }
  rows_ = layers.rows();
  cols_ = layers.cols();
  max_size_ = static_cast<std::size_t>(config.cluster_max_size);
  min_size_ = static_cast<std::size_t>(config.frontier_min_cells);
  if (mark_.size() < layers.cells()) mark_.resize(layers.cells(), 0);
  cells_.clear();
  groups_.clear();
  const std::uint8_t* frontier = layers.frontier.data();
  for (std::int64_t i = 0; i < rows_; ++i) {
    const std::uint8_t* row = frontier + i * cols_;
    std::int64_t j = 0;
    // Frontier cells are few: skip eight empty cells at a time.
    for (; j + 8 <= cols_; j += 8) {
      std::uint64_t word;
      std::memcpy(&word, row + j, sizeof word);
      if (word == 0) continue;
      for (std::int64_t b = j; b < j + 8; ++b) {
        if (row[b]) cells_.push_back((static_cast<Key>(i) << 32) | static_cast<Key>(b));
      }
    }
    for (; j < cols_; ++j) {
      if (row[j]) cells_.push_back((static_cast<Key>(i) << 32) | static_cast<Key>(j));
    }
  }
  if (scratch_.size() < cells_.size()) scratch_.resize(cells_.size());
  split(0, cells_.size(), true);
  // Groups are disjoint: ordered by their first (smallest) cell.
  std::sort(groups_.begin(), groups_.end(),
            [this](const auto& a, const auto& b) { return cells_[a.first] < cells_[b.first]; });

  std::vector<FrontierCluster> clusters(groups_.size());
  for (std::size_t c = 0; c < groups_.size(); ++c) {
    const auto [begin, end] = groups_[c];
    double si = 0.0, sj = 0.0;
    for (std::size_t k = begin; k < end; ++k) {
      si += static_cast<double>(cells_[k] >> 32);
      sj += static_cast<double>(cells_[k] & 0xffffffffu);
    }
    const double n = static_cast<double>(end - begin);
    const double ci = si / n;
    const double cj = sj / n;
    Key best = cells_[begin];
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = begin; k < end; ++k) {  // row-major, so the first of equals wins
      const double di = static_cast<double>(cells_[k] >> 32) - ci;
      const double dj = static_cast<double>(cells_[k] & 0xffffffffu) - cj;
      const double d2 = di * di + dj * dj;
      if (d2 < best_d2) {
        best_d2 = d2;
        best = cells_[k];
      }
    }
    const auto cell_of = [&layers](Key key) {
      return map::CellIndex{layers.box.min.i + static_cast<std::int32_t>(key >> 32),
                            layers.box.min.j + static_cast<std::int32_t>(key & 0xffffffffu)};
    };
    FrontierCluster& out = clusters[c];
    out.id = static_cast<int>(c);
    out.representative = cell_of(best);
    out.cells.reserve(end - begin);
    for (std::size_t k = begin; k < end; ++k) out.cells.push_back(cell_of(cells_[k]));
  }
  return clusters;
}

void FrontierClusterer::split(std::size_t begin, std::size_t end, bool whole) {
  const std::size_t base = bounds_.size();
  const std::size_t parts = components(begin, end);
  for (std::size_t p = 0; p < parts; ++p) {
    // bounds_ may grow (and move) in the recursive calls: read by index.
    const std::size_t b = bounds_[base + p];
    const std::size_t e = bounds_[base + p + 1];
    if (whole && e - b < min_size_) continue;
    if (e - b <= max_size_) {
      groups_.emplace_back(b, e);
    } else {
      halve(b, e);
      const std::size_t mid = b + (e - b) / 2;
      split(b, mid);
      split(mid, e);
    }
  }
  bounds_.resize(base);
}

// Rearranges cells_[begin, end) (sorted) into its 8-connected components, each sorted, in the
// order of their smallest cells; pushes the parts' boundaries (parts + 1 of them) onto bounds_
// and returns the number of parts. The flood fill labels each cell with its component (in the
// mark: generation_ + 1 + label); a counting sort of the sorted range by label then keeps each
// component in row-major order, so no component is sorted.
std::size_t FrontierClusterer::components(std::size_t begin, std::size_t end) {
  const std::size_t n = end - begin;
  if (generation_ >= 0xfffffff0u - n) {  // wrap: start the generations again from clean marks
    std::fill(mark_.begin(), mark_.end(), 0u);
    generation_ = 0;
  }
  const std::uint32_t member = generation_ + 1;
  const std::uint32_t first_label = generation_ + 2;
  const auto offset = [this](Key key) {
    return static_cast<std::size_t>(static_cast<std::int64_t>(key >> 32) * cols_ +
                                    static_cast<std::int64_t>(key & 0xffffffffu));
  };
  for (std::size_t k = begin; k < end; ++k) mark_[offset(cells_[k])] = member;
  std::uint32_t label = first_label;
  for (std::size_t s = begin; s < end; ++s) {
    const Key seed = cells_[s];
    if (mark_[offset(seed)] != member) continue;
    mark_[offset(seed)] = label;
    std::size_t out = 0;
    scratch_[out++] = seed;  // the fill's queue
    for (std::size_t q = 0; q < out; ++q) {
      const Key key = scratch_[q];
      const auto i = static_cast<std::int64_t>(key >> 32);
      const auto j = static_cast<std::int64_t>(key & 0xffffffffu);
      if (i > 0 && i + 1 < rows_ && j > 0 && j + 1 < cols_) {
        // Away from the box's border (almost every cell): no bounds to test. The order in which
        // neighbours join the queue does not matter, only which component they join.
        const std::size_t at = static_cast<std::size_t>(i * cols_ + j);
        const std::size_t up = at - static_cast<std::size_t>(cols_);
        const std::size_t down = at + static_cast<std::size_t>(cols_);
        const std::size_t near[8] = {up - 1, up, up + 1, at - 1, at + 1, down - 1, down, down + 1};
        const Key keys[8] = {key - (Key{1} << 32) - 1,
                             key - (Key{1} << 32),
                             key - (Key{1} << 32) + 1,
                             key - 1,
                             key + 1,
                             key + (Key{1} << 32) - 1,
                             key + (Key{1} << 32),
                             key + (Key{1} << 32) + 1};
        for (int t = 0; t < 8; ++t) {
          std::uint32_t& m = mark_[near[t]];
          if (m != member) continue;
          m = label;
          scratch_[out++] = keys[t];
        }
        continue;
      }
      for (std::int64_t di = -1; di <= 1; ++di) {
        const std::int64_t ni = i + di;
        if (ni < 0 || ni >= rows_) continue;
        for (std::int64_t dj = -1; dj <= 1; ++dj) {
          const std::int64_t nj = j + dj;
          if (nj < 0 || nj >= cols_) continue;
          std::uint32_t& m = mark_[static_cast<std::size_t>(ni * cols_ + nj)];
          if (m != member) continue;
          m = label;
          scratch_[out++] = (static_cast<Key>(ni) << 32) | static_cast<Key>(nj);
        }
      }
    }
    ++label;
    if (out == n) break;  // the first fill reached every cell: one component
  }
  generation_ = label;
  const std::size_t parts = label - first_label;
  if (parts == 1) {
    // One component (most ranges once a cluster is being halved): already sorted, in place.
    bounds_.push_back(begin);
    bounds_.push_back(end);
    return 1;
  }
  // Counting sort by label, stable over the sorted range.
  counts_.assign(parts + 1, 0);
  for (std::size_t k = begin; k < end; ++k) ++counts_[mark_[offset(cells_[k])] - first_label + 1];
  const std::size_t base = bounds_.size();
  std::size_t at = begin;
  for (std::size_t p = 0; p <= parts; ++p) {
    at += counts_[p];
    counts_[p] = at;  // where part p begins (p < parts), in cells_ coordinates
    bounds_.push_back(at);
  }
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t p = mark_[offset(cells_[k])] - first_label;
    scratch_[counts_[p]++ - begin] = cells_[k];
  }
  std::copy(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(n),
            cells_.begin() + static_cast<std::ptrdiff_t>(begin));
  return bounds_.size() - base - 1;
}

// Cuts cells_[begin, end) (sorted, one component) in place at the median along the longer side
// of its bounding box (rows on a tie): afterwards [begin, mid) holds the first half of the cells
// in that axis' order (ties broken row-major) and [mid, end) the rest, each sorted, with
// mid = begin + (end - begin) / 2.
void FrontierClusterer::halve(std::size_t begin, std::size_t end) {
  std::int64_t i0 = std::numeric_limits<std::int64_t>::max(), i1 = -1;
  std::int64_t j0 = std::numeric_limits<std::int64_t>::max(), j1 = -1;
  for (std::size_t k = begin; k < end; ++k) {
    const auto i = static_cast<std::int64_t>(cells_[k] >> 32);
    const auto j = static_cast<std::int64_t>(cells_[k] & 0xffffffffu);
    i0 = std::min(i0, i);
    i1 = std::max(i1, i);
    j0 = std::min(j0, j);
    j1 = std::max(j1, j);
  }
  // Along rows the sorted range is already in cut order: its halves are the two halves.
  if (!(j1 - j0 > i1 - i0)) return;
  // Along columns: the key with its halves swapped orders by (column, row). The half-th of them
  // is the pivot; a stable partition at it keeps both halves in row-major order.
  const std::size_t n = end - begin;
  const std::size_t half = n / 2;
  const auto by_column = [](Key k) { return (k << 32) | (k >> 32); };
  for (std::size_t k = 0; k < n; ++k) scratch_[k] = by_column(cells_[begin + k]);
  std::nth_element(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(half),
                   scratch_.begin() + static_cast<std::ptrdiff_t>(n));
  const Key pivot = scratch_[half];
  std::size_t low = 0, high = half;
  for (std::size_t k = begin; k < end; ++k) {
    if (by_column(cells_[k]) < pivot) {
      scratch_[low++] = cells_[k];
    } else {
      scratch_[high++] = cells_[k];
    }
  }
  std::copy(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(n),
            cells_.begin() + static_cast<std::ptrdiff_t>(begin));
}

std::vector<FrontierCluster> cluster_frontiers(const TerrainLayers& layers,
                                               const TerrainConfig& config) {
  return FrontierClusterer().cluster(layers, config);
}

}  // namespace burrow::terrain
