#include "burrow/sim/tour.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "burrow/map/polyline.h"

namespace burrow::sim {
namespace {

constexpr double kSqrt2 = 1.41421356237309504880;

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

constexpr std::int32_t kDi[8] = {-1, 1, 0, 0, -1, -1, 1, 1};
constexpr std::int32_t kDj[8] = {0, 0, -1, 1, -1, 1, -1, 1};

}  // namespace

void validate(const TourConfig& c) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (c.candidates < 1) throw std::invalid_argument("tour: candidates must be >= 1");
  if (!positive(c.clearance_m)) throw std::invalid_argument("tour: clearance_m must be > 0");
  if (!(std::isfinite(c.wall_penalty) && c.wall_penalty >= 0.0)) {
    throw std::invalid_argument("tour: wall_penalty must be >= 0");
  }
  if (!(std::isfinite(c.simplify_tolerance_m) && c.simplify_tolerance_m >= 0.0)) {
    throw std::invalid_argument("tour: simplify_tolerance_m must be >= 0");
  }
  if (!(std::isfinite(c.min_segment_clearance_m) && c.min_segment_clearance_m >= 0.0)) {
    throw std::invalid_argument("tour: min_segment_clearance_m must be >= 0");
  }
}

Tour::Tour(const GroundTruth& truth, const TourConfig& config)
    : config_(config), geometry_(truth.geometry()), rng_(config.seed) {
  validate(config_);
  cells_.reserve(static_cast<std::size_t>(truth.reachable_cells()));
  truth.for_each_reachable([&](map::CellIndex c) { cells_.push_back(c); });
  if (cells_.empty()) throw std::invalid_argument("tour: the ground truth has no reachable cell");
  if (cells_.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw std::invalid_argument("tour: too many reachable cells");
  }
  std::sort(cells_.begin(), cells_.end(),
            [](map::CellIndex a, map::CellIndex b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  row0_ = cells_.front().i;
  const auto rows = static_cast<std::size_t>(cells_.back().i - row0_ + 1);
  row_begin_.assign(rows + 1, 0);
  for (const map::CellIndex c : cells_) ++row_begin_[static_cast<std::size_t>(c.i - row0_) + 1];
  for (std::size_t r = 0; r < rows; ++r) row_begin_[r + 1] += row_begin_[r];
  compute_clearance();
  const std::size_t n = cells_.size();
  seen_.assign(n, 0);
  closed_.assign(n, 0);
  g_.assign(n, 0.0);
  parent_.assign(n, -1);
}

std::int32_t Tour::find(map::CellIndex c) const {
  const std::int64_t r = std::int64_t{c.i} - row0_;
  if (r < 0 || r + 1 >= static_cast<std::int64_t>(row_begin_.size())) return -1;
  const auto first = cells_.begin() + row_begin_[static_cast<std::size_t>(r)];
  const auto last = cells_.begin() + row_begin_[static_cast<std::size_t>(r) + 1];
  const auto it =
      std::lower_bound(first, last, c.j, [](map::CellIndex a, std::int32_t j) { return a.j < j; });
  if (it == last || it->j != c.j) return -1;
  return static_cast<std::int32_t>(it - cells_.begin());
}

void Tour::compute_clearance() {
  // Multi-source Dijkstra from the cells beside a cell that is not reachable, with chamfer steps
  // (1 and sqrt 2 cells), stopped at the cap: the band along the walls only.
  const float cap = static_cast<float>(config_.clearance_m / geometry_.resolution());
  clearance_cap_cells_ = std::max(cap, 1.0f);
  clearance_cells_.assign(cells_.size(), clearance_cap_cells_);
  std::vector<std::pair<float, std::int32_t>> heap;
  auto push = [&heap](float d, std::int32_t k) {
    heap.emplace_back(d, k);
    std::push_heap(heap.begin(), heap.end(), std::greater<>{});
  };
  for (std::size_t k = 0; k < cells_.size(); ++k) {
    const map::CellIndex c = cells_[k];
    for (int n = 0; n < 8; ++n) {
      if (find({c.i + kDi[n], c.j + kDj[n]}) < 0) {
        clearance_cells_[k] = std::min(1.0f, clearance_cap_cells_);
        push(clearance_cells_[k], static_cast<std::int32_t>(k));
        break;
      }
    }
  }
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), std::greater<>{});
    const auto [d, k] = heap.back();
    heap.pop_back();
    if (d > clearance_cells_[static_cast<std::size_t>(k)]) continue;  // stale entry
    const map::CellIndex c = cells_[static_cast<std::size_t>(k)];
    for (int n = 0; n < 8; ++n) {
      const std::int32_t m = find({c.i + kDi[n], c.j + kDj[n]});
      if (m < 0) continue;
      const float nd = d + (n < 4 ? 1.0f : static_cast<float>(kSqrt2));
      if (nd < clearance_cells_[static_cast<std::size_t>(m)]) {
        clearance_cells_[static_cast<std::size_t>(m)] = nd;
        push(nd, m);
      }
    }
  }
}

double Tour::clearance_m(map::CellIndex c) const {
  const std::int32_t k = find(c);
  if (k < 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(clearance_cells_[static_cast<std::size_t>(k)]) *
         geometry_.resolution();
}

double Tour::step_cost(map::CellIndex a, map::CellIndex b) const {
  const double r = geometry_.resolution();
  const double length = (a.i != b.i && a.j != b.j) ? kSqrt2 * r : r;
  const std::int32_t k = find(b);
  const double c = k < 0 ? 0.0 : clearance_cells_[static_cast<std::size_t>(k)];
  return length * (1.0 + config_.wall_penalty * (1.0 - c / clearance_cap_cells_));
}

std::optional<map::CellIndex> Tour::nearest_reachable(map::Point2 p, double radius_m) const {
  const std::optional<map::CellIndex> centre = geometry_.try_index_of(p);
  if (!centre) return std::nullopt;
  const std::int32_t r = std::max(0, geometry_.cells_for(radius_m));
  std::optional<map::CellIndex> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::int32_t di = -r; di <= r; ++di) {
    for (std::int32_t dj = -r; dj <= r; ++dj) {
      const map::CellIndex c{centre->i + di, centre->j + dj};
      const double d = distance(geometry_.centre_of(c), p);
      if (d > radius_m + 0.5 * kSqrt2 * geometry_.resolution() || d >= best_d) continue;
      if (find(c) < 0) continue;
      best = c;
      best_d = d;
    }
  }
  return best;
}

std::uint64_t Tour::next_random() {
  return splitmix64(rng_);
}

map::CellIndex Tour::next_target(map::Point2 from) {
  map::CellIndex best = cells_.front();
  double best_d = -1.0;
  for (int k = 0; k < config_.candidates; ++k) {
    const map::CellIndex c = cells_[next_random() % cells_.size()];
    const double d = distance(geometry_.centre_of(c), from);
    if (d > best_d) {
      best = c;
      best_d = d;
    }
  }
  return best;
}

Tour::Path Tour::plan(map::CellIndex start, map::CellIndex goal) {
  Path result;
  const std::int32_t s = find(start);
  const std::int32_t t = find(goal);
  if (s < 0 || t < 0) return result;
  if (++stamp_ == 0) {  // wrapped: clear the stamps once every 2^32 plans
    std::fill(seen_.begin(), seen_.end(), 0);
    std::fill(closed_.begin(), closed_.end(), 0);
    stamp_ = 1;
  }
  const map::Point2 goal_p = geometry_.centre_of(goal);
  auto heuristic = [&](map::CellIndex c) { return distance(geometry_.centre_of(c), goal_p); };
  // Min-heap on f, ties to the lower cell index: deterministic.
  auto later = [](const OpenEntry& a, const OpenEntry& b) {
    return a.f != b.f ? a.f > b.f : a.k > b.k;
  };
  open_.clear();
  seen_[static_cast<std::size_t>(s)] = stamp_;
  g_[static_cast<std::size_t>(s)] = 0.0;
  parent_[static_cast<std::size_t>(s)] = -1;
  open_.push_back({heuristic(start), s});
  bool reached = false;
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(), later);
    const OpenEntry e = open_.back();
    open_.pop_back();
    const auto ek = static_cast<std::size_t>(e.k);
    if (closed_[ek] == stamp_) continue;
    closed_[ek] = stamp_;
    ++result.expansions;
    if (e.k == t) {
      reached = true;
      break;
    }
    const map::CellIndex c = cells_[ek];
    std::int32_t nb[8];
    for (int n = 0; n < 8; ++n) nb[n] = find({c.i + kDi[n], c.j + kDj[n]});
    for (int n = 0; n < 8; ++n) {
      const std::int32_t m = nb[n];
      if (m < 0) continue;
      // A diagonal step only beside two reachable cells (no corner cutting): the offsets of
      // the two orthogonal neighbours it passes are those with the same di, and the same dj.
      if (n >= 4) {
        const int ni = kDi[n] < 0 ? 0 : 1;  // (-1, 0) or (1, 0)
        const int nj = kDj[n] < 0 ? 2 : 3;  // (0, -1) or (0, 1)
        if (nb[ni] < 0 || nb[nj] < 0) continue;
      }
      const auto mk = static_cast<std::size_t>(m);
      if (closed_[mk] == stamp_) continue;
      const map::CellIndex mc = cells_[mk];
      const double g = g_[ek] + step_cost(c, mc);
      if (seen_[mk] != stamp_ || g < g_[mk]) {
        seen_[mk] = stamp_;
        g_[mk] = g;
        parent_[mk] = e.k;
        open_.push_back({g + heuristic(mc), m});
        std::push_heap(open_.begin(), open_.end(), later);
      }
    }
  }
  if (!reached) return result;
  result.found = true;
  result.cost = g_[static_cast<std::size_t>(t)];
  for (std::int32_t k = t; k >= 0; k = parent_[static_cast<std::size_t>(k)]) {
    result.cells.push_back(cells_[static_cast<std::size_t>(k)]);
  }
  std::reverse(result.cells.begin(), result.cells.end());
  const double r = geometry_.resolution();
  for (std::size_t k = 1; k < result.cells.size(); ++k) {
    const map::CellIndex a = result.cells[k - 1], b = result.cells[k];
    result.length_m += (a.i != b.i && a.j != b.j) ? kSqrt2 * r : r;
  }
  result.waypoints = simplify(result.cells);
  return result;
}

bool Tour::segment_clear(map::Point2 a, map::Point2 b) const {
  const double step = geometry_.resolution() / 4.0;
  const auto n = static_cast<std::int64_t>(std::ceil(distance(a, b) / step));
  const double min_cells = config_.min_segment_clearance_m / geometry_.resolution();
  for (std::int64_t k = 0; k <= n; ++k) {
    const double s = n == 0 ? 0.0 : static_cast<double>(k) / static_cast<double>(n);
    const std::optional<map::CellIndex> c =
        geometry_.try_index_of(a.x + s * (b.x - a.x), a.y + s * (b.y - a.y));
    if (!c) return false;
    const std::int32_t i = find(*c);
    if (i < 0) return false;
    // The cap bounds what a clearance can be: a requirement above it asks for the cap.
    if (clearance_cells_[static_cast<std::size_t>(i)] <
        std::min(static_cast<float>(min_cells), clearance_cap_cells_)) {
      return false;
    }
  }
  return true;
}

std::vector<map::Point2> Tour::simplify(const std::vector<map::CellIndex>& path) const {
  std::vector<map::Point2> p;
  p.reserve(path.size());
  for (const map::CellIndex c : path) p.push_back(geometry_.centre_of(c));
  if (p.size() <= 1) return {};
  const std::vector<char> keep =
      map::douglas_peucker(p, config_.simplify_tolerance_m,
                           [&](std::size_t a, std::size_t b) { return segment_clear(p[a], p[b]); });
  std::vector<map::Point2> out;
  for (std::size_t k = 1; k < p.size(); ++k) {
    if (keep[k]) out.push_back(p[k]);
  }
  return out;
}

}  // namespace burrow::sim
