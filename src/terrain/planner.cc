#include "burrow/terrain/planner.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace burrow::terrain {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.41421356237309504880;

struct Move {
  std::int32_t di;
  std::int32_t dj;
  bool diagonal;
};
constexpr Move kMoves[8] = {{-1, 0, false}, {1, 0, false}, {0, -1, false}, {0, 1, false},
                            {-1, -1, true}, {-1, 1, true}, {1, -1, true},  {1, 1, true}};

}  // namespace

PathPlanner::PathPlanner(const TerrainConfig& config) : config_(config) {
  if (!std::isfinite(config.resolution) || config.resolution <= 0.0) validate(config);
}

void PathPlanner::prepare(const TerrainLayers& layers) {
  detail::require_layer(layers, layers.grown.size(), "grown");
  detail::require_layer(layers, layers.cost.size(), "cost");
  if (layers.cells() > static_cast<std::size_t>(INT32_MAX)) {
    throw std::length_error("PathPlanner: box has more than 2^31 cells");
  }
  const std::size_t n = layers.cells();
  if (seen_.size() != n) {
    seen_.assign(n, 0);
    closed_.assign(n, 0);
    target_.assign(n, 0);
    g_.resize(n);
    parent_.resize(n);
    stamp_ = 0;
  }
  if (++stamp_ == 0) {  // wrapped: old stamps could alias the new one
    std::fill(seen_.begin(), seen_.end(), 0u);
    std::fill(closed_.begin(), closed_.end(), 0u);
    std::fill(target_.begin(), target_.end(), 0u);
    stamp_ = 1;
  }
  searched_box_ = layers.box;
  open_.clear();
}

bool PathPlanner::is_node(const TerrainLayers& layers, map::CellIndex c) const {
  return layers.contains(c) && layers.grown[layers.offset(c)] == kTraversable;
}

template <bool kAStar>
void PathPlanner::search(const TerrainLayers& layers, std::int32_t start, std::int32_t goal,
                         std::int64_t max_expansions, std::int64_t& expansions, bool& reached_goal,
                         std::size_t& targets_left) {
  const std::int32_t rows = layers.rows();
  const std::int32_t cols = layers.cols();
  const double r = config_.resolution;
  const double step_length[2] = {r, r * kSqrt2};
  const std::uint8_t* grown = layers.grown.data();
  const float* cost = layers.cost.data();
  const std::int32_t gi = goal / cols;
  const std::int32_t gj = goal % cols;
  auto heuristic = [&](std::int32_t i, std::int32_t j) {
    if constexpr (kAStar) {
      const double di = i - gi;
      const double dj = j - gj;
      return r * std::sqrt(di * di + dj * dj);
    } else {
      (void)i;
      (void)j;
      return 0.0;
    }
  };
  // Max-heap comparator: a below b when a is worse (higher f, then shallower, then later).
  auto worse = [](const OpenEntry& a, const OpenEntry& b) {
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;
    return a.k > b.k;
  };
  auto passable = [&](std::int32_t i, std::int32_t j) {
    return i >= 0 && i < rows && j >= 0 && j < cols &&
           grown[static_cast<std::size_t>(i) * cols + j] == kTraversable;
  };

  seen_[start] = stamp_;
  g_[start] = 0.0;
  parent_[start] = -1;
  open_.push_back({heuristic(start / cols, start % cols), 0.0, start});
  expansions = 0;
  reached_goal = false;
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(), worse);
    const OpenEntry e = open_.back();
    open_.pop_back();
    if (closed_[e.k] == stamp_) continue;  // a stale duplicate
    if (max_expansions > 0 && expansions >= max_expansions) break;
    ++expansions;
    closed_[e.k] = stamp_;
    if constexpr (kAStar) {
      if (e.k == goal) {
        reached_goal = true;
        return;
      }
    } else {
      settled_.push_back(e.k);
      if (target_[e.k] == stamp_ && --targets_left == 0) return;
    }
    const std::int32_t i = e.k / cols;
    const std::int32_t j = e.k % cols;
    const double g = g_[e.k];
    for (const Move& m : kMoves) {
      const std::int32_t ni = i + m.di;
      const std::int32_t nj = j + m.dj;
      if (!passable(ni, nj)) continue;
      // No corner cutting: a diagonal step needs both cells it passes beside.
      if (m.diagonal && !(passable(i + m.di, j) && passable(i, j + m.dj))) continue;
      const std::int32_t nk = ni * cols + nj;
      if (closed_[nk] == stamp_) continue;
      const double ng = g + step_length[m.diagonal] + static_cast<double>(cost[nk]);
      if (seen_[nk] == stamp_ && !(ng < g_[nk])) continue;
      seen_[nk] = stamp_;
      g_[nk] = ng;
      parent_[nk] = e.k;
      open_.push_back({ng + heuristic(ni, nj), ng, nk});
      std::push_heap(open_.begin(), open_.end(), worse);
    }
  }
}

std::vector<map::CellIndex> PathPlanner::trace(const TerrainLayers& layers, std::int32_t k) const {
  std::vector<map::CellIndex> path;
  for (std::int32_t p = k; p >= 0; p = parent_[p]) {
    path.push_back(layers.cell_at(static_cast<std::size_t>(p)));
  }
  std::reverse(path.begin(), path.end());
  return path;
}

PathResult PathPlanner::plan(const TerrainLayers& layers, map::CellIndex start, map::CellIndex goal,
                             std::int64_t max_expansions) {
  prepare(layers);
  priced_all_ = false;
  PathResult result;
  if (!is_node(layers, start) || !is_node(layers, goal)) return result;
  const auto s = static_cast<std::int32_t>(layers.offset(start));
  const auto t = static_cast<std::int32_t>(layers.offset(goal));
  std::size_t unused = 0;
  bool reached = false;
  search<true>(layers, s, t, max_expansions, result.expansions, reached, unused);
  if (!reached) return result;
  result.found = true;
  result.cost = g_[t];
  result.path = trace(layers, t);
  for (std::size_t q = 1; q < result.path.size(); ++q) {
    const bool diagonal =
        result.path[q].i != result.path[q - 1].i && result.path[q].j != result.path[q - 1].j;
    result.length_m += diagonal ? config_.resolution * kSqrt2 : config_.resolution;
  }
  return result;
}

PathPlanner::Pricing PathPlanner::price_all(const TerrainLayers& layers, map::CellIndex start,
                                            std::span<const map::CellIndex> targets,
                                            std::int64_t max_expansions) {
  prepare(layers);
  settled_.clear();
  priced_all_ = max_expansions <= 0;
  Pricing pricing;
  pricing.costs.assign(targets.size(), kInf);
  if (!is_node(layers, start)) return pricing;
  std::size_t left = 0;
  for (const map::CellIndex c : targets) {
    if (!is_node(layers, c)) continue;
    const std::size_t k = layers.offset(c);
    if (target_[k] != stamp_) {
      target_[k] = stamp_;
      ++left;
    }
  }
  if (left > 0) {
    const auto s = static_cast<std::int32_t>(layers.offset(start));
    bool unused = false;
    search<false>(layers, s, -1, max_expansions, pricing.expansions, unused, left);
  }
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (!is_node(layers, targets[t])) continue;
    const std::size_t k = layers.offset(targets[t]);
    if (closed_[k] == stamp_) pricing.costs[t] = g_[k];
  }
  return pricing;
}

std::vector<map::CellIndex> PathPlanner::path_to(const TerrainLayers& layers,
                                                 map::CellIndex target) const {
  if (!(layers.box == searched_box_) || !layers.contains(target) || stamp_ == 0) return {};
  const std::size_t k = layers.offset(target);
  if (k >= closed_.size() || closed_[k] != stamp_) return {};
  return trace(layers, static_cast<std::int32_t>(k));
}

std::optional<bool> PathPlanner::reaches_within(const TerrainLayers& layers, map::CellIndex goal,
                                                std::int64_t max_expansions) const {
  if (!priced_all_ || !(layers.box == searched_box_) || !layers.contains(goal) ||
      settled_.empty()) {
    return std::nullopt;
  }
  const std::size_t t = layers.offset(goal);
  if (t >= closed_.size() || closed_[t] != stamp_) return std::nullopt;
  if (max_expansions <= 0) return true;
  const std::int32_t cols = layers.cols();
  const std::int32_t gi = static_cast<std::int32_t>(t) / cols;
  const std::int32_t gj = static_cast<std::int32_t>(t) % cols;
  const double r = config_.resolution;
  const double cost = g_[t];
  const double eps = 1e-9 * std::max(1.0, cost);
  // The start comes off the open list first, whatever its f.
  const bool start_is_goal = settled_.front() == static_cast<std::int32_t>(t);
  std::int64_t below = start_is_goal ? 0 : 1;  // cells surely expanded before the goal
  std::int64_t maybe = below;                  // and those perhaps expanded before it
  for (std::size_t q = 1; q < settled_.size(); ++q) {
    const std::int32_t k = settled_[q];
    const double g = g_[k];
    if (!(g < cost + eps)) break;  // settled in order of g: f >= g beyond
    // The heuristic as search<true> computes it, so that f is the same number.
    const double di = k / cols - gi;
    const double dj = k % cols - gj;
    const double f = g + r * std::sqrt(di * di + dj * dj);
    if (f < cost - eps) ++below;
    if (f < cost + eps) ++maybe;
    if (below >= max_expansions) return false;  // the budget runs out before the goal
  }
  if (maybe < max_expansions) return true;
  return std::nullopt;
}

PathResult plan_path(const TerrainLayers& layers, map::CellIndex start, map::CellIndex goal,
                     const TerrainConfig& config) {
  PathPlanner planner(config);
  return planner.plan(layers, start, goal);
}

int cheapest(std::span<const double> costs) {
  double lowest = kInf;
  for (const double c : costs) lowest = std::min(lowest, c);
  if (!std::isfinite(lowest)) return -1;
  const double tolerance = 1e-9 * std::max(1.0, std::fabs(lowest));
  for (std::size_t t = 0; t < costs.size(); ++t) {
    if (costs[t] <= lowest + tolerance) return static_cast<int>(t);
  }
  return -1;  // not reached
}

GoalSelection select_goal_astar(PathPlanner& planner, const TerrainLayers& layers,
                                map::CellIndex robot, std::span<const FrontierCluster> clusters,
                                std::int64_t max_expansions) {
  GoalSelection sel;
  sel.costs.assign(clusters.size(), kInf);
  std::vector<std::vector<map::CellIndex>> paths(clusters.size());
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    PathResult p = planner.plan(layers, robot, clusters[c].representative, max_expansions);
    sel.expansions += p.expansions;
    if (p.found) {
      sel.costs[c] = p.cost;
      paths[c] = std::move(p.path);
    }
  }
  const int best = cheapest(sel.costs);
  if (best >= 0) {
    sel.cluster = clusters[best].id;
    sel.goal = clusters[best].representative;
    sel.cost = sel.costs[best];
    sel.path = std::move(paths[best]);
  }
  return sel;
}

GoalSelection select_goal_dijkstra(PathPlanner& planner, const TerrainLayers& layers,
                                   map::CellIndex robot, std::span<const FrontierCluster> clusters,
                                   std::int64_t max_expansions) {
  std::vector<map::CellIndex> targets;
  targets.reserve(clusters.size());
  for (const FrontierCluster& c : clusters) targets.push_back(c.representative);
  PathPlanner::Pricing pricing = planner.price_all(layers, robot, targets, max_expansions);
  GoalSelection sel;
  sel.costs = std::move(pricing.costs);
  sel.expansions = pricing.expansions;
  const int best = cheapest(sel.costs);
  if (best >= 0) {
    sel.cluster = clusters[best].id;
    sel.goal = clusters[best].representative;
    sel.cost = sel.costs[best];
    sel.path = planner.path_to(layers, sel.goal);
  }
  return sel;
}

}  // namespace burrow::terrain
