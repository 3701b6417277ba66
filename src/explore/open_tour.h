#pragma once

// The order in which to visit a set of stops from where the robot stands: an open
// travelling-salesman tour (it starts at the robot and ends at any stop). Up to 12 stops it is
// the optimum (dynamic programming over subsets); beyond, it is solved with LEMON's
// heuristics (nearest neighbour and greedy, each improved by 2-opt) on the closed tour of a graph
// with one more node, tied to the start at no cost and to every stop at one large equal cost, so
// that the closed tour's cheapest form runs start, stops..., extra node.

#include <span>
#include <vector>

namespace burrow::explore {

struct OpenTour {
  std::vector<int> order;  ///< stop indices, first to visit first
  double cost = 0.0;       ///< start -> order[0] -> ... -> order.back()
};

/// from_start[i]: the cost from the start to stop i; between[i * n + j]: from stop i to stop j
/// (n = from_start.size(), symmetric). A cost that is infinite or above 1e7 counts as 1e7 (10 000
/// km) (no way known). Throws std::invalid_argument for a matrix of the wrong size, a negative or
/// NaN cost, or an asymmetric one.
OpenTour open_tour(std::span<const double> from_start, std::span<const double> between);

/// The cost of visiting the stops in `order` from the start, with the same rules.
double open_tour_cost(std::span<const double> from_start, std::span<const double> between,
                      std::span<const int> order);

}  // namespace burrow::explore
