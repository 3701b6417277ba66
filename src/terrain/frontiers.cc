#include "terrain/frontiers.h"

#include <algorithm>
#include <limits>

namespace burrow::terrain {

namespace detail {

void frontier_row(const std::uint8_t* up_known, const std::uint8_t* known,
                  const std::uint8_t* down_known, const std::uint8_t* grown, std::int32_t n,
                  std::uint8_t* frontier) {
  // Bitwise, without branches, so that the loop vectorises.
  for (std::int32_t j = 0; j < n; ++j) {
    const int all_known =
        (up_known[j] != 0) & (down_known[j] != 0) & (known[j - 1] != 0) & (known[j + 1] != 0);
    const int node = (known[j] != 0) & (grown[j] == kTraversable);
    frontier[j] = static_cast<std::uint8_t>(node & (all_known ^ 1));
  }
}

}  // namespace detail

namespace {

// Splits frontier cells (layer offsets) into 8-connected components and clusters, reusing one
// mark per cell: cells of the set being split carry `generation`, visited ones generation + 1.
class Clusterer {
 public:
  Clusterer(const TerrainLayers& layers, std::size_t max_size)
      : rows_(layers.rows()), cols_(layers.cols()), max_size_(max_size), mark_(layers.cells(), 0) {}

  // Emits the clusters of `cells` into out.
  void cluster(const std::vector<std::int64_t>& cells,
               std::vector<std::vector<std::int64_t>>& out) {
    std::vector<std::vector<std::int64_t>> parts;
    components(cells, parts);
    for (auto& part : parts) {
      if (part.size() <= max_size_) {
        out.push_back(std::move(part));
      } else {
        std::vector<std::int64_t> low, high;
        halve(part, low, high);
        cluster(low, out);
        cluster(high, out);
      }
    }
  }

 private:
  void components(const std::vector<std::int64_t>& cells,
                  std::vector<std::vector<std::int64_t>>& parts) {
    generation_ += 2;
    const std::uint32_t member = generation_;
    const std::uint32_t visited = generation_ + 1;
    for (const std::int64_t k : cells) mark_[k] = member;
    for (const std::int64_t seed : cells) {
      if (mark_[seed] != member) continue;
      std::vector<std::int64_t> part{seed};
      mark_[seed] = visited;
      for (std::size_t q = 0; q < part.size(); ++q) {
        const std::int64_t k = part[q];
        const std::int64_t i = k / cols_;
        const std::int64_t j = k % cols_;
        for (std::int64_t di = -1; di <= 1; ++di) {
          for (std::int64_t dj = -1; dj <= 1; ++dj) {
            const std::int64_t ni = i + di;
            const std::int64_t nj = j + dj;
            if (ni < 0 || ni >= rows_ || nj < 0 || nj >= cols_) continue;
            const std::int64_t nk = ni * cols_ + nj;
            if (mark_[nk] != member) continue;
            mark_[nk] = visited;
            part.push_back(nk);
          }
        }
      }
      std::sort(part.begin(), part.end());
      parts.push_back(std::move(part));
    }
  }

  // Cuts at the median along the longer side of the bounding box (rows on a tie).
  void halve(const std::vector<std::int64_t>& part, std::vector<std::int64_t>& low,
             std::vector<std::int64_t>& high) const {
    std::int64_t i0 = std::numeric_limits<std::int64_t>::max(), i1 = -1;
    std::int64_t j0 = std::numeric_limits<std::int64_t>::max(), j1 = -1;
    for (const std::int64_t k : part) {
      i0 = std::min(i0, k / cols_);
      i1 = std::max(i1, k / cols_);
      j0 = std::min(j0, k % cols_);
      j1 = std::max(j1, k % cols_);
    }
    std::vector<std::int64_t> sorted = part;  // row-major already: sorted by (i, j)
    if (j1 - j0 > i1 - i0) {
      std::sort(sorted.begin(), sorted.end(), [this](std::int64_t a, std::int64_t b) {
        const std::int64_t ja = a % cols_, jb = b % cols_;
        return ja != jb ? ja < jb : a < b;
      });
    }
    const auto half = static_cast<std::ptrdiff_t>(sorted.size() / 2);
    low.assign(sorted.begin(), sorted.begin() + half);
    high.assign(sorted.begin() + half, sorted.end());
    std::sort(low.begin(), low.end());
    std::sort(high.begin(), high.end());
  }

  std::int64_t rows_;
  std::int64_t cols_;
  std::size_t max_size_;
  std::vector<std::uint32_t> mark_;
  std::uint32_t generation_ = 0;
};

}  // namespace

std::vector<FrontierCluster> cluster_frontiers(const TerrainLayers& layers,
                                               const TerrainConfig& config) {
  detail::require_layer(layers, layers.frontier.size(), "frontier");
  if (config.cluster_max_size < 1) validate(config);  // throws with the reason
  std::vector<std::int64_t> cells;
  for (std::size_t k = 0; k < layers.frontier.size(); ++k) {
    if (layers.frontier[k]) cells.push_back(static_cast<std::int64_t>(k));
  }
  std::vector<std::vector<std::int64_t>> groups;
  Clusterer(layers, static_cast<std::size_t>(config.cluster_max_size)).cluster(cells, groups);
  std::sort(groups.begin(), groups.end(),
            [](const auto& a, const auto& b) { return a.front() < b.front(); });

  const std::int64_t cols = layers.cols();
  std::vector<FrontierCluster> clusters(groups.size());
  for (std::size_t c = 0; c < groups.size(); ++c) {
    const auto& g = groups[c];
    double si = 0.0, sj = 0.0;
    for (const std::int64_t k : g) {
      si += static_cast<double>(k / cols);
      sj += static_cast<double>(k % cols);
    }
    const double ci = si / static_cast<double>(g.size());
    const double cj = sj / static_cast<double>(g.size());
    std::int64_t best = g.front();
    double best_d2 = std::numeric_limits<double>::infinity();
    for (const std::int64_t k : g) {  // row-major, so the first of equals wins
      const double di = static_cast<double>(k / cols) - ci;
      const double dj = static_cast<double>(k % cols) - cj;
      const double d2 = di * di + dj * dj;
      if (d2 < best_d2) {
        best_d2 = d2;
        best = k;
      }
    }
    FrontierCluster& out = clusters[c];
    out.id = static_cast<int>(c);
    out.representative = layers.cell_at(static_cast<std::size_t>(best));
    out.cells.reserve(g.size());
    for (const std::int64_t k : g) out.cells.push_back(layers.cell_at(static_cast<std::size_t>(k)));
  }
  return clusters;
}

}  // namespace burrow::terrain
