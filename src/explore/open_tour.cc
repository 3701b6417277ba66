#include "burrow/explore/open_tour.h"

#include <lemon/full_graph.h>
#include <lemon/greedy_tsp.h>
#include <lemon/nearest_neighbor_tsp.h>
#include <lemon/opt2_tsp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace burrow::explore {
namespace {

constexpr double kNoWay = 1e7;
// Up to this many stops the tour is the optimum (exact_open_tour, 2^12 x 144 steps at most);
// beyond, LEMON's heuristics. On random instances of up to 8 stops those were up to 20 % above
// the optimum (OpenTour tests).
constexpr std::size_t kExactStops = 12;

double capped(double c) {
  if (std::isnan(c) || c < 0.0) throw std::invalid_argument("open_tour: a cost is negative or NaN");
  return std::min(c, kNoWay);
}

// The optimum by dynamic programming over subsets (Held-Karp): best[mask][last] is the cheapest
// way from the start through the stops of `mask`, ending at `last`. 2^n n^2 steps.
std::vector<int> exact_open_tour(std::span<const double> from_start,
                                 std::span<const double> between) {
  const std::size_t n = from_start.size();
  const std::size_t masks = std::size_t{1} << n;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> best(masks * n, inf);
  std::vector<int> previous(masks * n, -1);
  for (std::size_t i = 0; i < n; ++i) best[(std::size_t{1} << i) * n + i] = capped(from_start[i]);
  for (std::size_t mask = 1; mask < masks; ++mask) {
    for (std::size_t last = 0; last < n; ++last) {
      const double here = best[mask * n + last];
      if (!(mask >> last & 1U) || here == inf) continue;
      for (std::size_t next = 0; next < n; ++next) {
        if (mask >> next & 1U) continue;
        const std::size_t to = (mask | std::size_t{1} << next) * n + next;
        const double c = here + capped(between[last * n + next]);
        if (c < best[to]) {
          best[to] = c;
          previous[to] = static_cast<int>(last);
        }
      }
    }
  }
  const std::size_t all = masks - 1;
  std::size_t last = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (best[all * n + i] < best[all * n + last]) last = i;
  }
  std::vector<int> order;
  for (std::size_t mask = all; mask != 0;) {
    order.push_back(static_cast<int>(last));
    const int p = previous[mask * n + last];
    mask &= ~(std::size_t{1} << last);
    if (p < 0) break;
    last = static_cast<std::size_t>(p);
  }
  std::reverse(order.begin(), order.end());
  return order;
}

}  // namespace

double open_tour_cost(std::span<const double> from_start, std::span<const double> between,
                      std::span<const int> order) {
  const std::size_t n = from_start.size();
  double cost = 0.0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto s = static_cast<std::size_t>(order[k]);
    cost += k == 0 ? capped(from_start[s])
                   : capped(between[static_cast<std::size_t>(order[k - 1]) * n + s]);
  }
  return cost;
}

OpenTour open_tour(std::span<const double> from_start, std::span<const double> between) {
  const std::size_t n = from_start.size();
  if (between.size() != n * n) {
    throw std::invalid_argument("open_tour: between must hold n x n costs");
  }
  for (std::size_t i = 0; i < n; ++i) {
    (void)capped(from_start[i]);
    for (std::size_t j = 0; j < n; ++j) {
      if (capped(between[i * n + j]) != capped(between[j * n + i])) {
        throw std::invalid_argument("open_tour: between must be symmetric");
      }
    }
  }
  OpenTour tour;
  if (n == 0) return tour;
  if (n == 1) {
    tour.order = {0};
    tour.cost = capped(from_start[0]);
    return tour;
  }
  if (n <= kExactStops) {
    tour.order = exact_open_tour(from_start, between);
    tour.cost = open_tour_cost(from_start, between, tour.order);
    return tour;
  }
  // Nodes: 0 the start, 1..n the stops, n + 1 the extra node that closes the tour.
  const int nodes = static_cast<int>(n) + 2;
  lemon::FullGraph graph(nodes);
  lemon::FullGraph::EdgeMap<double> cost(graph);
  const int extra = nodes - 1;
  // Larger than any open tour, so that a closed tour uses exactly one of the extra node's
  // expensive edges: the one at the open tour's end.
  const double join = (static_cast<double>(n) + 2.0) * kNoWay;
  for (lemon::FullGraph::EdgeIt e(graph); e != lemon::INVALID; ++e) {
    int a = graph.id(graph.u(e)), b = graph.id(graph.v(e));
    if (a > b) std::swap(a, b);
    double c = 0.0;
    if (b == extra) {
      c = a == 0 ? 0.0 : join;
    } else if (a == 0) {
      c = capped(from_start[static_cast<std::size_t>(b - 1)]);
    } else {
      c = capped(between[static_cast<std::size_t>(a - 1) * n + static_cast<std::size_t>(b - 1)]);
    }
    cost[e] = c;
  }
  // LEMON's nearest-neighbour and greedy constructions, each improved by 2-opt; the cheaper
  // result. (Its insertion heuristics draw from a global random generator in liblemon, its
  // Christofides does not build as C++20.) One alone was up to 23 % above the
  // optimum on random instances of up to 8 stops (OpenTour tests).
  using CostMap = lemon::FullGraph::EdgeMap<double>;
  std::vector<lemon::FullGraph::Node> best;
  double best_cost = std::numeric_limits<double>::infinity();
  const auto improve = [&](const std::vector<lemon::FullGraph::Node>& start) {
    lemon::Opt2Tsp<CostMap> opt2(graph, cost);
    const double c = opt2.run(start);
    if (c < best_cost) {
      best_cost = c;
      best = opt2.tourNodes();
    }
  };
  lemon::NearestNeighborTsp<CostMap> nearest(graph, cost);
  nearest.run();
  improve(nearest.tourNodes());
  lemon::GreedyTsp<CostMap> greedy(graph, cost);
  greedy.run();
  improve(greedy.tourNodes());
  std::vector<int> closed;
  for (const lemon::FullGraph::Node& v : best) closed.push_back(graph.id(v));
  // Rotate to start at 0; the extra node is then first-after or last: read away from it.
  const auto at = std::find(closed.begin(), closed.end(), 0);
  std::rotate(closed.begin(), at, closed.end());
  if (closed[1] == extra) std::reverse(closed.begin() + 1, closed.end());
  for (std::size_t k = 1; k < closed.size(); ++k) {
    if (closed[k] != extra) tour.order.push_back(closed[k] - 1);
  }
  tour.cost = open_tour_cost(from_start, between, tour.order);
  return tour;
}

}  // namespace burrow::explore
