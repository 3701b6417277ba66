#include "burrow/map/polyline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

namespace burrow::map {
namespace {

TEST(PolylineSimplification, DistanceToASegmentIsTheNearestPointsDistance) {
  EXPECT_DOUBLE_EQ(distance_to_segment({1, 1}, {0, 0}, {2, 0}), 1.0);
  EXPECT_DOUBLE_EQ(distance_to_segment({3, 0}, {0, 0}, {2, 0}), 1.0);   // beyond the end
  EXPECT_DOUBLE_EQ(distance_to_segment({-3, 4}, {0, 0}, {2, 0}), 5.0);  // before the start
  EXPECT_DOUBLE_EQ(distance_to_segment({3, 4}, {0, 0}, {0, 0}), 5.0);   // a point
}

TEST(PolylineSimplification, AStraightRunKeepsItsEndsAndACornerKeepsTheCorner) {
  std::vector<Point2> line;
  for (int k = 0; k <= 10; ++k) line.push_back({0.1 * k, 0.0});
  const auto all = [](std::size_t, std::size_t) { return true; };
  std::vector<char> keep = douglas_peucker(line, 0.01, all);
  EXPECT_EQ(std::count(keep.begin(), keep.end(), 1), 2);
  EXPECT_TRUE(keep.front() && keep.back());
  std::vector<Point2> corner = line;
  for (int k = 1; k <= 10; ++k) corner.push_back({1.0, 0.1 * k});
  keep = douglas_peucker(corner, 0.01, all);
  EXPECT_EQ(std::count(keep.begin(), keep.end(), 1), 3);
  EXPECT_TRUE(keep[10]);
  // A line test that refuses every segment longer than one step keeps every point.
  keep = douglas_peucker(line, 0.01, [](std::size_t a, std::size_t b) { return b == a + 1; });
  EXPECT_EQ(std::count(keep.begin(), keep.end(), 1), 11);
  EXPECT_TRUE(douglas_peucker(std::vector<Point2>{}, 0.1, all).empty());
}

// On random walks with a random line test: every dropped point lies within the tolerance of
// the kept segment over it, and every kept segment that replaced points passes the test.
TEST(PolylineSimplification, EveryDroppedPointIsWithinToleranceOfAnAcceptedSegment) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> step(-0.2, 0.2);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Point2> p{{0.0, 0.0}};
    const int n = 2 + static_cast<int>(rng() % 40);
    for (int k = 1; k < n; ++k) p.push_back({p.back().x + 0.1, p.back().y + step(rng)});
    const double tolerance = 0.05 * static_cast<double>(rng() % 5);
    const std::size_t blocked = rng() % p.size();  // no accepted segment may pass over it
    const auto line_ok = [&](std::size_t a, std::size_t b) {
      return !(a < blocked && blocked < b);
    };
    const std::vector<char> keep = douglas_peucker(p, tolerance, line_ok);
    ASSERT_TRUE(keep.front() && keep.back());
    std::size_t a = 0;
    for (std::size_t b = 1; b < p.size(); ++b) {
      if (!keep[b]) continue;
      if (b > a + 1) {
        EXPECT_TRUE(line_ok(a, b)) << trial;
        for (std::size_t k = a + 1; k < b; ++k) {
          EXPECT_LE(distance_to_segment(p[k], p[a], p[b]), tolerance + 1e-12) << trial;
        }
      }
      a = b;
    }
  }
}

}  // namespace
}  // namespace burrow::map
