#include "burrow/sim/coverage_bound.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

namespace burrow::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Distances on the raster from a set of sources (distance 0) over the cells `passable` lets
// through, 8 neighbours, corners cut; cells farther than `limit` are left at infinity.
class RasterDistances {
 public:
  explicit RasterDistances(const CoverageRaster& r) : r_(r) {}

  template <class Passable>
  std::vector<double> from(const std::vector<std::size_t>& sources, Passable passable,
                           double limit = kInf) const {
    std::vector<double> d(static_cast<std::size_t>(r_.rows) * r_.cols, kInf);
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
    for (const std::size_t s : sources) {
      if (d[s] > 0.0) {
        d[s] = 0.0;
        open.push({0.0, s});
      }
    }
    const double straight = r_.cell_m;
    const double diagonal = std::numbers::sqrt2 * r_.cell_m;
    while (!open.empty()) {
      const auto [dist, at] = open.top();
      open.pop();
      if (dist > d[at]) continue;
      const int row = static_cast<int>(at / static_cast<std::size_t>(r_.cols));
      const int col = static_cast<int>(at % static_cast<std::size_t>(r_.cols));
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          if (dr == 0 && dc == 0) continue;
          const int nr = row + dr, nc = col + dc;
          if (nr < 0 || nc < 0 || nr >= r_.rows || nc >= r_.cols) continue;
          const std::size_t n = static_cast<std::size_t>(nr) * r_.cols + nc;
          if (!passable(n)) continue;
          const double nd = dist + ((dr != 0 && dc != 0) ? diagonal : straight);
          if (nd < d[n] && nd <= limit) {
            d[n] = nd;
            open.push({nd, n});
          }
        }
      }
    }
    return d;
  }

 private:
  const CoverageRaster& r_;
};

// The length of the minimum spanning tree (Prim) over the nodes `keep` marks, node 0 always
// among them; `edge` is symmetric.
double spanning_tree_length(const std::vector<std::vector<double>>& edge,
                            const std::vector<char>& keep) {
  const std::size_t n = edge.size();
  std::vector<double> link(n, kInf);
  std::vector<char> in_tree(n, 0);
  link[0] = 0.0;
  double length = 0.0;
  for (;;) {
    std::size_t next = n;
    for (std::size_t v = 0; v < n; ++v) {
      if (keep[v] && !in_tree[v] && (next == n || link[v] < link[next])) next = v;
    }
    if (next == n) break;
    in_tree[next] = 1;
    length += link[next];
    for (std::size_t v = 0; v < n; ++v) {
      if (keep[v] && !in_tree[v]) link[v] = std::min(link[v], edge[next][v]);
    }
  }
  return length;
}

}  // namespace

std::int64_t CoverageRaster::reachable_cells() const {
  std::int64_t n = 0;
  for (const std::int64_t c : reachable) n += c;
  return n;
}

CoverageRaster coverage_raster(const GroundTruth& truth, int cells_per_side) {
  if (cells_per_side < 1)
    throw std::invalid_argument("coverage raster: cells_per_side must be >= 1");
  if (!truth.start_found()) throw std::invalid_argument("coverage raster: the truth has no start");
  const map::CellBox box = truth.floor_box();
  const map::MapGeometry& g = truth.geometry();
  CoverageRaster r;
  r.cell_m = g.resolution() * cells_per_side;
  r.rows = static_cast<int>((box.rows() + cells_per_side - 1) / cells_per_side);
  r.cols = static_cast<int>((box.cols() + cells_per_side - 1) / cells_per_side);
  r.origin_x = box.min.i * g.resolution();
  r.origin_y = box.min.j * g.resolution();
  const std::size_t n = static_cast<std::size_t>(r.rows) * r.cols;
  r.floor.assign(n, 0);
  r.reachable.assign(n, 0);
  const auto index = [&](map::CellIndex c) {
    const auto row = static_cast<std::size_t>((c.i - box.min.i) / cells_per_side);
    const auto col = static_cast<std::size_t>((c.j - box.min.j) / cells_per_side);
    return row * static_cast<std::size_t>(r.cols) + col;
  };
  truth.for_each_floor([&](map::CellIndex c) { r.floor[index(c)] = 1; });
  truth.for_each_reachable([&](map::CellIndex c) { ++r.reachable[index(c)]; });
  r.start = index(truth.start_cell());
  return r;
}

CoverageBound coverage_distance_bound(const CoverageRaster& r, const CoverageBoundConfig& config) {
  if (!(config.sensor_reach_m >= 0.0) || !std::isfinite(config.sensor_reach_m)) {
    throw std::invalid_argument("coverage bound: sensor_reach_m must be finite and >= 0");
  }
  if (!(config.coverage > 0.0 && config.coverage <= 1.0)) {
    throw std::invalid_argument("coverage bound: coverage must lie in (0, 1]");
  }
  if (config.max_witnesses < 1) {
    throw std::invalid_argument("coverage bound: max_witnesses must be >= 1");
  }
  const std::size_t n = static_cast<std::size_t>(r.rows) * r.cols;
  if (r.floor.size() != n || r.reachable.size() != n || !(r.cell_m > 0.0)) {
    throw std::invalid_argument("coverage bound: the raster's layers do not match its size");
  }
  if (r.start >= n || r.reachable[r.start] == 0) {
    throw std::invalid_argument("coverage bound: the start cell is not reachable");
  }
  // A raster distance d stands for a floor distance of at least lower(d).
  const double scale = std::cos(std::numbers::pi / 8.0);
  const double slack = 2.0 * std::numbers::sqrt2 * r.cell_m;
  const auto lower = [&](double d) { return std::max(0.0, d * scale - slack); };
  // The raster distance whose lower() is the sensor's reach.
  const double reach_raster = (config.sensor_reach_m + slack) / scale;

  const RasterDistances distances(r);
  const auto reachable = [&](std::size_t c) { return r.reachable[c] > 0; };
  const auto floor = [&](std::size_t c) { return r.floor[c] != 0 || r.reachable[c] > 0; };
  const std::int64_t total = r.reachable_cells();
  // Q must hold more than this many reachable cells.
  const auto unseen_allowed =
      static_cast<std::int64_t>(std::floor((1.0 - config.coverage) * static_cast<double>(total)));

  CoverageBound bound;
  std::vector<std::vector<std::size_t>> sets;  // S_i: reachable cells within reach of Q_i
  // The tree's edges, taken when a set is added from the distances out of it (the raster graph
  // is undirected, so one direction serves both): earlier[i - 1][j] is between set i and node
  // j < i (node 0 the start), the lower bound of the raster distance between the two.
  std::vector<std::vector<double>> earlier;
  std::vector<double> from_known = distances.from({r.start}, reachable);
  std::vector<std::size_t> q;
  while (static_cast<int>(sets.size()) < config.max_witnesses) {
    // The witness: the reachable cell farthest from the start and the sets so far.
    std::size_t w = n;
    double farthest = 0.0;
    for (std::size_t c = 0; c < n; ++c) {
      if (reachable(c) && std::isfinite(from_known[c]) && from_known[c] > farthest) {
        farthest = from_known[c];
        w = c;
      }
    }
    if (w == n || lower(farthest) <= 0.0) break;
    // Q: the reachable cells nearest the witness until they hold more than the unseen share.
    const std::vector<double> around = distances.from({w}, reachable);
    std::vector<std::size_t> order;
    for (std::size_t c = 0; c < n; ++c) {
      if (reachable(c) && std::isfinite(around[c])) order.push_back(c);
    }
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return around[a] < around[b] || (around[a] == around[b] && a < b);
    });
    q.clear();
    std::int64_t held = 0;
    for (const std::size_t c : order) {
      q.push_back(c);
      held += r.reachable[c];
      if (held > unseen_allowed) break;
    }
    if (held <= unseen_allowed) break;  // the component cannot hold enough: nothing to force
    // S: robot positions (reachable cells) within the sensor's reach of Q along the floor.
    const std::vector<double> to_q = distances.from(q, floor, reach_raster);
    std::vector<std::size_t> s;
    for (std::size_t c = 0; c < n; ++c) {
      if (reachable(c) && to_q[c] <= reach_raster) s.push_back(c);
    }
    if (s.empty()) break;
    bound.witnesses.push_back(w);
    sets.push_back(std::move(s));
    const std::vector<double> from_set = distances.from(sets.back(), reachable);
    for (std::size_t c = 0; c < n; ++c) from_known[c] = std::min(from_known[c], from_set[c]);
    std::vector<double> row{from_set[r.start]};
    for (std::size_t j = 0; j + 1 < sets.size(); ++j) {
      double best = kInf;
      for (const std::size_t c : sets[j]) best = std::min(best, from_set[c]);
      row.push_back(best);
    }
    for (double& e : row) e = std::isfinite(e) ? lower(e) : 0.0;
    earlier.push_back(std::move(row));
  }

  const std::size_t k = sets.size();
  std::vector<std::vector<double>> edge(k + 1, std::vector<double>(k + 1, 0.0));
  for (std::size_t i = 1; i <= k; ++i) {
    for (std::size_t j = 0; j < i; ++j) edge[i][j] = edge[j][i] = earlier[i - 1][j];
  }
  // The tree over a subset of the sets is a bound too, and a set in the middle of a corridor
  // shortens the tree (it splits a long edge and adds two shorter ones): drop every set whose
  // removal lengthens the tree, latest first, until none does.
  std::vector<char> keep(k + 1, 1);
  double best = spanning_tree_length(edge, keep);
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t v = k; v >= 1; --v) {
      if (!keep[v]) continue;
      keep[v] = 0;
      const double without = spanning_tree_length(edge, keep);
      if (without > best) {
        best = without;
        changed = true;
      } else {
        keep[v] = 1;
      }
    }
  }
  bound.distance_m = best;
  std::vector<std::size_t> kept;
  for (std::size_t v = 1; v <= k; ++v) {
    if (keep[v]) kept.push_back(bound.witnesses[v - 1]);
  }
  bound.witnesses = std::move(kept);
  return bound;
}

}  // namespace burrow::sim
