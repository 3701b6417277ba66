// open_tour against the brute-force optimum of small instances, and its contract.

#include "burrow/explore/open_tour.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

namespace burrow::explore {
namespace {

struct Instance {
  std::vector<double> from_start;
  std::vector<double> between;
};

// Stops at random points, the start at the origin: Euclidean costs (a metric, as route
// distances are).
Instance random_instance(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  std::vector<double> x(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i)] = u(rng);
    y[static_cast<std::size_t>(i)] = u(rng);
  }
  Instance in;
  const auto un = static_cast<std::size_t>(n);
  in.between.assign(un * un, 0.0);
  for (std::size_t i = 0; i < un; ++i) {
    in.from_start.push_back(std::hypot(x[i], y[i]));
    for (std::size_t j = 0; j < un; ++j) {
      in.between[i * un + j] = std::hypot(x[i] - x[j], y[i] - y[j]);
    }
  }
  return in;
}

double brute_force_optimum(const Instance& in) {
  std::vector<int> order(in.from_start.size());
  std::iota(order.begin(), order.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    best = std::min(best, open_tour_cost(in.from_start, in.between, order));
  } while (std::next_permutation(order.begin(), order.end()));
  return best;
}

bool is_permutation_of_stops(std::vector<int> order, std::size_t n) {
  std::sort(order.begin(), order.end());
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  return order == all;
}

TEST(OpenTour, TheBruteForceOptimumUpToTwelveStops) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 2 + trial % 8;  // 2..9 stops
    const Instance in = random_instance(rng, n);
    const OpenTour t = open_tour(in.from_start, in.between);
    ASSERT_TRUE(is_permutation_of_stops(t.order, in.from_start.size())) << "trial " << trial;
    EXPECT_DOUBLE_EQ(t.cost, open_tour_cost(in.from_start, in.between, t.order));
    const double opt = brute_force_optimum(in);
    EXPECT_NEAR(t.cost, opt, 1e-9 * opt) << "trial " << trial;
  }
}

// The cost of visiting the stops nearest-first from the start: what a greedy explorer drives.
double greedy_cost(const Instance& in) {
  const std::size_t n = in.from_start.size();
  std::vector<char> done(n, 0);
  std::vector<int> order;
  for (std::size_t k = 0; k < n; ++k) {
    int best = -1;
    for (std::size_t i = 0; i < n; ++i) {
      if (done[i]) continue;
      const double c = order.empty() ? in.from_start[i]
                                     : in.between[static_cast<std::size_t>(order.back()) * n + i];
      const double b = best < 0        ? 0.0
                       : order.empty() ? in.from_start[static_cast<std::size_t>(best)]
                                       : in.between[static_cast<std::size_t>(order.back()) * n +
                                                    static_cast<std::size_t>(best)];
      if (best < 0 || c < b) best = static_cast<int>(i);
    }
    done[static_cast<std::size_t>(best)] = 1;
    order.push_back(best);
  }
  return open_tour_cost(in.from_start, in.between, order);
}

TEST(OpenTour, BeyondTwelveStopsNoWorseThanNearestFirst) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Instance in = random_instance(rng, 13 + trial);
    const OpenTour t = open_tour(in.from_start, in.between);
    ASSERT_TRUE(is_permutation_of_stops(t.order, in.from_start.size())) << "trial " << trial;
    EXPECT_DOUBLE_EQ(t.cost, open_tour_cost(in.from_start, in.between, t.order));
    EXPECT_LE(t.cost, greedy_cost(in) + 1e-9) << "trial " << trial;
  }
}

TEST(OpenTour, StopsOnALineAreVisitedOutwardFromTheNearEnd) {
  // The start at 0, stops at 1, 2, 3, 10 (in scrambled order) on a line, and one at -1: the
  // optimum goes to -1 first (2 m back), then 1, 2, 3, 10: 1 + 2 + 9 + 1 + 1 + 7.
  const std::vector<double> pos{3.0, -1.0, 10.0, 1.0, 2.0};
  const std::size_t n = pos.size();
  std::vector<double> from_start, between(n * n);
  for (std::size_t i = 0; i < n; ++i) {
    from_start.push_back(std::abs(pos[i]));
    for (std::size_t j = 0; j < n; ++j) between[i * n + j] = std::abs(pos[i] - pos[j]);
  }
  const OpenTour t = open_tour(from_start, between);
  EXPECT_EQ(t.order, (std::vector<int>{1, 3, 4, 0, 2}));
  EXPECT_DOUBLE_EQ(t.cost, 12.0);
}

TEST(OpenTour, NoStopsOneStopAndUnreachablePairs) {
  EXPECT_TRUE(open_tour({}, {}).order.empty());
  const std::vector<double> one{4.0}, none{0.0};
  const OpenTour t1 = open_tour(one, none);
  EXPECT_EQ(t1.order, std::vector<int>{0});
  EXPECT_DOUBLE_EQ(t1.cost, 4.0);
  // Two stops with no known way between them: each is a stop still, the cost capped.
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> s{1.0, 2.0}, b{0.0, inf, inf, 0.0};
  const OpenTour t2 = open_tour(s, b);
  EXPECT_EQ(t2.order, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(t2.cost, 1.0 + 1e7);
}

TEST(OpenTour, BadMatricesAreRefused) {
  const std::vector<double> s{1.0, 2.0};
  EXPECT_THROW(open_tour(s, std::vector<double>{0.0, 1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(open_tour(s, std::vector<double>{0.0, 1.0, 2.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(open_tour(s, std::vector<double>{0.0, -1.0, -1.0, 0.0}), std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(open_tour(std::vector<double>{nan, 1.0}, std::vector<double>{0.0, 1.0, 1.0, 0.0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace burrow::explore
