// The global memory's pieces: the route graph laid along a driven trajectory, its shortest
// paths against brute force, the remembered frontiers, and the small accumulators.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "burrow/explore/config.h"
#include "burrow/explore/frontier_memory.h"
#include "burrow/explore/layer_queries.h"
#include "burrow/explore/route_graph.h"
#include "burrow/explore/stats.h"

namespace burrow::explore {
namespace {

using map::CellBox;
using map::CellIndex;
using map::Point2;

// Open floor at 0.1 m with untraversable cells where `wall(c)`.
template <class Wall>
terrain::TerrainLayers floor_layers(const CellBox& box, Wall wall) {
  terrain::TerrainLayers L;
  L.box = box;
  L.traversable.assign(L.cells(), terrain::kTraversable);
  L.grown.assign(L.cells(), terrain::kTraversable);
  L.cost.assign(L.cells(), 0.0f);
  L.distance.assign(L.cells(), 1.0f);
  L.frontier.assign(L.cells(), 0);
  for (std::size_t k = 0; k < L.cells(); ++k) {
    if (wall(L.cell_at(k))) L.grown[k] = terrain::kUntraversable;
  }
  return L;
}

double dist(Point2 a, Point2 b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

// Drives from a to b in 5 cm steps, updating the graph at every step.
void drive(RouteGraph& graph, const terrain::TerrainLayers& L, const map::MapGeometry& g, Point2 a,
           Point2 b) {
  const int steps = static_cast<int>(std::ceil(dist(a, b) / 0.05));
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    graph.update({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)}, L, g);
  }
}

TEST(RouteGraph, NodesAlongAStraightDriveAreChained) {
  const map::MapGeometry g(0.1);
  const auto L = floor_layers(CellBox{{-50, -50}, {200, 200}}, [](CellIndex) { return false; });
  RouteGraph graph(RouteGraphConfig{1.5, 3.0});
  drive(graph, L, g, {1.0, 1.0}, {13.0, 1.0});
  const auto& nodes = graph.nodes();
  ASSERT_GE(nodes.size(), 8u);
  EXPECT_LE(nodes.size(), 10u);
  for (std::size_t k = 1; k < nodes.size(); ++k) {
    EXPECT_LE(dist(nodes[k].position, nodes[k - 1].position), 1.5 + 0.05 + 1e-9);
    EXPECT_TRUE(std::count(nodes[k].links.begin(), nodes[k].links.end(), static_cast<int>(k - 1)));
  }
  EXPECT_EQ(graph.attached(), static_cast<int>(nodes.size()) - 1);
}

TEST(RouteGraph, CutLinksNearRemovesExactlyTheSegmentsWithinTheRadius) {
  const map::MapGeometry g(0.1);
  const auto L = floor_layers(CellBox{{-50, -50}, {300, 300}}, [](CellIndex) { return false; });
  RouteGraph graph(RouteGraphConfig{1.5, 3.0});
  drive(graph, L, g, {1.0, 1.0}, {13.0, 1.0});
  drive(graph, L, g, {13.0, 1.0}, {13.0, 12.0});
  const std::vector<RouteEdge> before = graph.edges();
  ASSERT_GE(before.size(), 10u);
  const Point2 p{7.3, 1.2};
  const double radius = 0.25;
  // Brute force: the distance from p to each segment, sampled densely.
  auto near = [&](const RouteEdge& e) {
    const Point2 a = graph.nodes()[e.a].position, b = graph.nodes()[e.b].position;
    for (int k = 0; k <= 20000; ++k) {
      const double t = k / 20000.0;
      if (dist({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)}, p) <= radius) return true;
    }
    return false;
  };
  std::size_t expected_cut = 0;
  for (const RouteEdge& e : before) expected_cut += near(e) ? 1 : 0;
  ASSERT_GE(expected_cut, 1u);
  ASSERT_LT(expected_cut, before.size());
  EXPECT_EQ(graph.cut_links_near(p, radius), expected_cut);
  EXPECT_EQ(graph.edge_count(), before.size() - expected_cut);
  const std::vector<RouteEdge> after = graph.edges();
  for (const RouteEdge& e : before) {
    const bool kept = std::any_of(after.begin(), after.end(),
                                  [&](const RouteEdge& f) { return f.a == e.a && f.b == e.b; });
    EXPECT_EQ(kept, !near(e)) << e.a << "-" << e.b;
  }
  for (std::size_t n = 0; n < graph.nodes().size(); ++n) {  // links stay symmetric and sorted
    const auto& links = graph.nodes()[n].links;
    EXPECT_TRUE(std::is_sorted(links.begin(), links.end()));
    for (const int m : links) {
      const auto& back = graph.nodes()[m].links;
      EXPECT_TRUE(std::binary_search(back.begin(), back.end(), static_cast<int>(n)));
    }
  }
}

TEST(RouteGraph, LoopClosesAndWallsAreNotCrossed) {
  const map::MapGeometry g(0.1);
  // Two parallel corridors along x separated by a wall at j in [18, 22), joined at x > 9 m.
  const auto L = floor_layers(CellBox{{-50, -50}, {200, 200}},
                              [](CellIndex c) { return c.j >= 18 && c.j < 22 && c.i < 90; });
  RouteGraph graph(RouteGraphConfig{1.5, 3.0});
  drive(graph, L, g, {0.5, 1.0}, {9.5, 1.0});
  drive(graph, L, g, {9.5, 1.0}, {9.5, 3.0});
  drive(graph, L, g, {9.5, 3.0}, {0.5, 3.0});
  drive(graph, L, g, {0.5, 3.0}, {9.5, 3.0});  // back along the second corridor
  // No edge crosses the wall (checked by dense sampling).
  for (const RouteEdge& e : graph.edges()) {
    const Point2 a = graph.nodes()[e.a].position, b = graph.nodes()[e.b].position;
    for (int s = 0; s <= 100; ++s) {
      const double t = s / 100.0;
      const CellIndex c = g.index_of(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
      EXPECT_NE(L.grown[L.offset(c)], terrain::kUntraversable);
    }
  }
  // Driving back over the second corridor reused its nodes instead of laying new ones.
  const std::size_t before = graph.nodes().size();
  drive(graph, L, g, {9.5, 3.0}, {0.5, 3.0});
  EXPECT_EQ(graph.nodes().size(), before);
  // Connected: every node reachable from node 0.
  const std::vector<int> src{0};
  const std::vector<double> cost{0.0};
  const auto sp = graph.shortest_paths(src, cost);
  for (const double d : sp.dist) EXPECT_TRUE(std::isfinite(d));
}

TEST(RouteGraph, ShortestPathsMatchBellmanFord) {
  const map::MapGeometry g(0.1);
  const auto L = floor_layers(CellBox{{-50, -50}, {200, 200}},
                              [](CellIndex c) { return c.i >= 40 && c.i < 44 && c.j < 120; });
  RouteGraph graph(RouteGraphConfig{1.0, 2.5});
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.5, 14.0);
  Point2 p{1.0, 1.0};
  for (int k = 0; k < 12; ++k) {
    Point2 q{u(rng), u(rng)};
    // Stay off the wall: go around its open end when crossing x = 4 m.
    if ((p.x < 4.0) != (q.x < 4.0)) {
      drive(graph, L, g, p, {p.x, 13.0});
      drive(graph, L, g, {p.x, 13.0}, {q.x, 13.0});
      p = {q.x, 13.0};
    }
    drive(graph, L, g, p, q);
    p = q;
  }
  const auto& nodes = graph.nodes();
  ASSERT_GT(nodes.size(), 20u);
  const std::vector<int> src{0, static_cast<int>(nodes.size()) / 2};
  const std::vector<double> cost{0.3, 1.7};
  const auto sp = graph.shortest_paths(src, cost);
  std::vector<double> ref(nodes.size(), std::numeric_limits<double>::infinity());
  ref[src[0]] = cost[0];
  ref[src[1]] = std::min(ref[src[1]], cost[1]);
  for (std::size_t round = 0; round < nodes.size(); ++round) {
    for (const RouteEdge& e : graph.edges()) {
      const double w = dist(nodes[e.a].position, nodes[e.b].position);
      ref[e.b] = std::min(ref[e.b], ref[e.a] + w);
      ref[e.a] = std::min(ref[e.a], ref[e.b] + w);
    }
  }
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    EXPECT_NEAR(sp.dist[n], ref[n], 1e-9) << n;
    // The route's length plus its source cost is the distance.
    const std::vector<int> route = RouteGraph::route_to(sp, static_cast<int>(n));
    ASSERT_FALSE(route.empty());
    EXPECT_EQ(route.back(), static_cast<int>(n));
    double len = route.front() == src[0] ? cost[0] : cost[1];
    ASSERT_TRUE(route.front() == src[0] || route.front() == src[1]);
    for (std::size_t k = 1; k < route.size(); ++k) {
      len += dist(nodes[route[k - 1]].position, nodes[route[k]].position);
    }
    EXPECT_NEAR(len, sp.dist[n], 1e-9);
  }
}

terrain::FrontierCluster cluster_at(CellIndex c) {
  terrain::FrontierCluster f;
  f.representative = c;
  f.cells = {c};
  return f;
}

TEST(FrontierMemory, ReplacesInsideTheWindowKeepsOutside) {
  const map::MapGeometry g(0.1);
  FrontierMemory memory(1.0);
  const std::vector<Point2> nodes{{0.0, 0.0}, {5.0, 5.0}, {5.5, 5.0}};
  const CellBox window_a{{-20, -20}, {80, 80}};
  std::vector<terrain::FrontierCluster> clusters{cluster_at({10, 10}), cluster_at({50, 50})};
  memory.update(window_a, clusters, g, 0, nodes, 1.0);
  ASSERT_EQ(memory.frontiers().size(), 2u);
  EXPECT_TRUE(memory.frontiers()[0].live);
  EXPECT_EQ(memory.frontiers()[1].anchor, 0);

  // The window moves: (10, 10) is left behind; (50, 50) is seen again 0.3 m away from node 1.
  const CellBox window_b{{30, 30}, {130, 130}};
  clusters = {cluster_at({53, 50}), cluster_at({100, 100})};
  memory.update(window_b, clusters, g, 1, nodes, 2.0);
  ASSERT_EQ(memory.frontiers().size(), 3u);
  const RememberedFrontier* left = memory.find(0);
  ASSERT_NE(left, nullptr);
  EXPECT_FALSE(left->live);
  EXPECT_EQ(left->cell, (CellIndex{10, 10}));
  const RememberedFrontier* again = memory.find(1);
  ASSERT_NE(again, nullptr);
  EXPECT_EQ(again->cell, (CellIndex{53, 50}));
  EXPECT_EQ(again->anchor, 1);  // node 1 is nearer than node 0
  EXPECT_EQ(again->first_seen_s, 1.0);
  EXPECT_EQ(again->last_seen_s, 2.0);
  EXPECT_EQ(memory.find(2)->anchor, 1);

  // Seen from a node farther away: the nearer anchor stays.
  clusters = {cluster_at({53, 50})};
  memory.update(window_b, clusters, g, 0, nodes, 3.0);
  EXPECT_EQ(memory.find(1)->anchor, 1);
  // Explored: gone from the window, gone from the memory; the one outside stays.
  memory.update(window_b, {}, g, 2, nodes, 4.0);
  ASSERT_EQ(memory.frontiers().size(), 1u);
  EXPECT_EQ(memory.frontiers()[0].id, 0);
  EXPECT_TRUE(memory.remove(0));
  EXPECT_FALSE(memory.remove(0));
  EXPECT_TRUE(memory.frontiers().empty());
}

TEST(SpotList, CountsVisitsWithinTheRadius) {
  SpotList spots(0.5);
  EXPECT_EQ(spots.add({0.0, 0.0}), 1);
  EXPECT_EQ(spots.add({0.3, 0.0}), 2);
  EXPECT_EQ(spots.add({2.0, 0.0}), 1);
  EXPECT_EQ(spots.count_near({0.1, 0.1}), 2);
  EXPECT_EQ(spots.count_near({1.2, 0.0}), 0);
  EXPECT_EQ(spots.spots().size(), 2u);
}

TEST(Stats, MeanMaxAndNearestRankPercentile) {
  Stats s;
  EXPECT_EQ(s.count(), 0u);
  EXPECT_EQ(s.mean(), 0.0);
  EXPECT_EQ(s.p95(), 0.0);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  std::vector<double> v;
  for (int k = 0; k < 137; ++k) {
    v.push_back(u(rng));
    s.add(v.back());
  }
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0.0;
  for (const double x : v) sum += x;
  EXPECT_EQ(s.count(), 137u);
  EXPECT_NEAR(s.mean(), sum / 137.0, 1e-12);
  EXPECT_EQ(s.max(), sorted.back());
  EXPECT_EQ(s.p95(), sorted[static_cast<std::size_t>(std::ceil(0.95 * 137)) - 1]);
  EXPECT_EQ(s.percentile(1.0), sorted.back());
  Stats one;
  one.add(-2.0);
  EXPECT_EQ(one.max(), -2.0);
  EXPECT_EQ(one.p95(), -2.0);
}

TEST(ExplorerConfig, ValidationNamesTheField) {
  ExplorerConfig c;
  EXPECT_NO_THROW(validate(c));
  c.exploration_period_s = 0.0;
  try {
    validate(c);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("exploration_period_s"), std::string::npos);
  }
  c = {};
  c.memory.route_node_spacing_m = -1.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.follower.waypoint_tolerance_m = 0.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.terrain.max_expansions = -1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.max_goal_visits = 0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.memory.given_up_retries = -1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.memory.given_up_retries = 0;
  EXPECT_NO_THROW(validate(c));
  c = {};
  c.fusion.conflict_sigmas = -0.5;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.fusion.conflict_sigmas = 3.0;
  EXPECT_NO_THROW(validate(c));
}

}  // namespace
}  // namespace burrow::explore

namespace burrow::explore {
namespace {

bool connected(const RouteGraph& graph) {
  const auto sp = graph.shortest_paths(std::vector<int>{0}, std::vector<double>{0.0});
  return std::all_of(sp.dist.begin(), sp.dist.end(), [](double d) { return std::isfinite(d); });
}

// A corridor 3 m wide driven down its middle; the robot is blocked at a spot on the way. The
// links through the spot are cut, and repaired beside it once the layers show it.
TEST(RouteGraph, CutAtABlockedSpotIsRepairedBesideItWhereThereIsRoom) {
  const map::MapGeometry g(0.1);
  const auto open = floor_layers(CellBox{{-10, -20}, {150, 20}},
                                 [](CellIndex c) { return c.j < -15 || c.j >= 15; });
  RouteGraph graph(RouteGraphConfig{1.5, 3.0});
  drive(graph, open, g, {0.5, 0.05}, {12.5, 0.05});
  ASSERT_TRUE(connected(graph));
  const Point2 mark{6.05, 0.05};
  const double r = 0.25;
  ASSERT_GT(graph.cut_links_near(mark, r), 0u);
  EXPECT_FALSE(connected(graph));  // the chain is split at the spot
  EXPECT_GT(graph.pending_repairs(), 0u);

  // The layers with the spot untraversable (as apply_blocked_marks makes it).
  auto marked = [&](double radius) {
    return floor_layers(CellBox{{-10, -20}, {150, 20}}, [&](CellIndex c) {
      const Point2 p = g.centre_of(c);
      return c.j < -15 || c.j >= 15 || std::hypot(p.x - mark.x, p.y - mark.y) <= radius;
    });
  };
  const auto L = marked(r);
  EXPECT_GT(graph.repair_links(L, g), 0u);
  EXPECT_EQ(graph.pending_repairs(), 0u);
  EXPECT_TRUE(connected(graph));
  // No link passes over the spot (dense sampling against the marked layers).
  for (const RouteEdge& e : graph.edges()) {
    const Point2 a = graph.nodes()[e.a].position, b = graph.nodes()[e.b].position;
    for (int s = 0; s <= 200; ++s) {
      const double t = s / 200.0;
      const CellIndex c = g.index_of(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
      ASSERT_EQ(L.grown[L.offset(c)], terrain::kTraversable);
    }
  }

  // A spot that closes the whole corridor leaves it split.
  RouteGraph closed(RouteGraphConfig{1.5, 3.0});
  drive(closed, open, g, {0.5, 0.05}, {12.5, 0.05});
  closed.cut_links_near(mark, 1.6);
  closed.repair_links(marked(1.6), g);
  EXPECT_FALSE(connected(closed));
}

}  // namespace
}  // namespace burrow::explore

namespace burrow::explore {
namespace {

// A corridor re-driven 30 times, each pass a little beside the last as under localization drift,
// along a band the map shows as a wall (by equation (3): drift smears a wall onto the floor the
// robot drives on), so that no line to the robot passes. Nodes are laid along the drive no closer
// than the minimum separation to the one before; without it (min_separation_m = 0) the same
// drive lays a node almost every step.
TEST(RouteGraph, DrivingOnAMappedWallLaysNodesTheSeparationApart) {
  const map::MapGeometry g(0.1);
  auto L = floor_layers(CellBox{{-10, -30}, {290, 30}}, [&](CellIndex c) {
    return c.j >= -8 && c.j < 8;  // |y| < 0.8 m
  });
  for (std::size_t k = 0; k < L.cells(); ++k) {  // a wall by equation (3), not by growing
    if (L.grown[k] == terrain::kUntraversable) L.traversable[k] = terrain::kUntraversable;
  }
  double driven = 0.0;
  auto run = [&](double min_separation) {
    RouteGraph graph(RouteGraphConfig{1.5, 3.0, min_separation});
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> offset(-0.6, 0.6);
    double y = 0.0;
    driven = 0.0;
    for (int pass = 0; pass < 30; ++pass) {
      const double next_y = offset(rng);
      const Point2 from{pass % 2 == 0 ? 0.5 : 25.0, y}, to{pass % 2 == 0 ? 25.0 : 0.5, next_y};
      drive(graph, L, g, from, to);
      driven += dist(from, to);
      y = next_y;
    }
    return graph;
  };
  const RouteGraph spaced = run(0.75);
  const auto& nodes = spaced.nodes();
  for (std::size_t k = 1; k < nodes.size(); ++k) {
    EXPECT_GE(dist(nodes[k].position, nodes[k - 1].position), 0.75) << k;
  }
  EXPECT_LE(static_cast<double>(nodes.size()), driven / 0.75 + 1.0);
  EXPECT_TRUE(connected(spaced));
  const RouteGraph dense = run(0.0);
  EXPECT_GT(dense.nodes().size(), 3 * spaced.nodes().size());
}

// nearest_within against a scan of every node, on a graph whose nodes span many buckets
// (negative coordinates too), at radii below, at and above the bucket size.
TEST(RouteGraph, NearestWithinMatchesAScanOfEveryNode) {
  const map::MapGeometry g(0.1);
  const auto L = floor_layers(CellBox{{-300, -300}, {600, 600}}, [](CellIndex) { return false; });
  RouteGraph graph(RouteGraphConfig{1.0, 2.0, 0.5});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-28.0, 28.0);
  Point2 p{0.0, 0.0};
  for (int k = 0; k < 25; ++k) {
    const Point2 q{u(rng), u(rng)};
    drive(graph, L, g, p, q);
    p = q;
  }
  const auto& nodes = graph.nodes();
  ASSERT_GT(nodes.size(), 200u);
  ASSERT_EQ(graph.positions().size(), nodes.size());
  for (int k = 0; k < 2000; ++k) {
    const Point2 q{u(rng) * 1.1, u(rng) * 1.1};
    const double radius = std::vector<double>{0.0, 0.3, 1.0, 2.0, 2.5, 7.0}[k % 6];
    int expected = -1;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      EXPECT_EQ(graph.positions()[n].x, nodes[n].position.x);
      const double dx = nodes[n].position.x - q.x, dy = nodes[n].position.y - q.y;
      const double d2 = dx * dx + dy * dy;
      if (d2 < best) {
        best = d2;
        expected = static_cast<int>(n);
      }
    }
    EXPECT_EQ(graph.nearest(q), expected);
    EXPECT_EQ(graph.nearest_within(q, radius), best <= radius * radius ? expected : -1)
        << q.x << "," << q.y << " r " << radius;
  }
}

TEST(RouteGraph, RejectsAnInconsistentConfiguration) {
  EXPECT_THROW(RouteGraph(RouteGraphConfig{0.0, 3.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(RouteGraph(RouteGraphConfig{1.5, 3.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(RouteGraph(RouteGraphConfig{1.5, -1.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(RouteGraph(RouteGraphConfig{1.5, 3.0, std::nan("")}), std::invalid_argument);
  EXPECT_NO_THROW(RouteGraph(RouteGraphConfig{1.5, 0.0, 1.5}));
  ExplorerConfig c;
  c.memory.route_min_node_separation_m = 2.0;  // more than the spacing
  EXPECT_THROW(validate(c), std::invalid_argument);
}

// Past Stats::kExactSamples the samples are folded into the histogram: count, sum, min, max and
// last stay exact, every percentile lies at or above the exact one by at most 1/128 of it, and
// the memory stops growing.
TEST(Stats, PercentilesPastTheExactSamplesAreWithinOneBinAbove) {
  Stats s;
  std::vector<double> v;
  std::mt19937_64 rng(3);
  std::lognormal_distribution<double> latency(0.0, 1.5);  // decades of milliseconds
  const std::size_t n = 3 * Stats::kExactSamples + 17;
  for (std::size_t k = 0; k < n; ++k) {
    double x = latency(rng);
    if (k % 997 == 0) x = 0.0;    // a step that took no time
    if (k % 1499 == 0) x = 0.25;  // a bin edge exactly
    if (k == n / 2) x = 3e9;      // past the last bin
    v.push_back(x);
    s.add(x);
    if (k + 1 == Stats::kExactSamples) {
      EXPECT_TRUE(s.exact());
    }
  }
  EXPECT_FALSE(s.exact());
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0.0;
  for (const double x : v) sum += x;
  EXPECT_EQ(s.count(), n);
  EXPECT_NEAR(s.total(), sum, 1e-6 * sum);
  EXPECT_EQ(s.max(), sorted.back());
  EXPECT_EQ(s.min(), 0.0);
  EXPECT_EQ(s.last(), v.back());
  for (const double q : {0.001, 0.01, 0.1, 0.5, 0.9, 0.95, 0.99, 0.999, 1.0}) {
    const std::size_t rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n)));
    const double exact = sorted[std::clamp<std::size_t>(rank, 1, n) - 1];
    const double got = s.percentile(q);
    EXPECT_GE(got, exact) << q;
    EXPECT_LE(got, exact * (1.0 + 1.0 / Stats::kBinsPerOctave)) << q;
  }
  const std::size_t bytes = s.memory_bytes();
  EXPECT_LT(bytes, 64u * 1024u);
  for (std::size_t k = 0; k < 100000; ++k) s.add(latency(rng));
  EXPECT_EQ(s.memory_bytes(), bytes);
}

}  // namespace
}  // namespace burrow::explore

namespace burrow::explore {
namespace {

TEST(RouteGraph, CutLinksAreALastResortWithAPenaltyUntilCutMaxTimes) {
  // A straight chain of nodes; a blocked spot in its middle splits it in two.
  const map::MapGeometry g(0.1);
  const auto L = floor_layers(CellBox{{-50, -50}, {300, 300}}, [](CellIndex) { return false; });
  RouteGraph graph(RouteGraphConfig{1.5, 0.0});  // no junction links: a chain
  drive(graph, L, g, {1.0, 1.0}, {13.0, 1.0});
  const int last = static_cast<int>(graph.nodes().size()) - 1;
  const std::vector<int> source{0};
  const std::vector<double> zero{0.0};
  double length = 0.0;  // along the chain
  for (int k = 1; k <= last; ++k) {
    length += dist(graph.nodes()[k - 1].position, graph.nodes()[k].position);
  }
  ASSERT_NEAR(graph.shortest_paths(source, zero).dist[last], length, 1e-9);
  // The middle of a link halfway along, and of one near the start: each cuts that link alone.
  auto middle = [&](int k) {
    const Point2 a = graph.nodes()[k].position, b = graph.nodes()[k + 1].position;
    return Point2{(a.x + b.x) / 2, (a.y + b.y) / 2};
  };
  const Point2 spot = middle(last / 2);
  ASSERT_EQ(graph.cut_links_near(spot, 0.25), 1u);
  ASSERT_EQ(graph.cut_links().size(), 1u);
  const RouteGraph::CutRecord cut = graph.cut_links()[0];
  EXPECT_LT(cut.a, cut.b);
  EXPECT_EQ(cut.times, 1);
  EXPECT_FALSE(graph.linked(cut.a, cut.b));
  // Over the links alone the far end is cut off; with the cut links it is reached through the
  // cut one, at its length plus the penalty per cut.
  EXPECT_FALSE(std::isfinite(graph.shortest_paths(source, zero).dist[last]));
  const RouteGraph::ShortestPaths with = graph.shortest_paths_with_cut_links(source, zero, 50.0, 3);
  EXPECT_NEAR(with.dist[last], length + 50.0, 1e-9);
  const std::vector<int> route = RouteGraph::route_to(with, last);
  EXPECT_EQ(route.size(), static_cast<std::size_t>(last) + 1);  // node after node, as laid
  // Blocked there again: the cut link is cut once more; at max_cuts it is no longer tried.
  EXPECT_EQ(graph.cut_links_near(spot, 0.25), 0u);  // no link left there to remove
  EXPECT_EQ(graph.cut_links()[0].times, 2);
  EXPECT_NEAR(graph.shortest_paths_with_cut_links(source, zero, 50.0, 3).dist[last], length + 100.0,
              1e-9);
  EXPECT_FALSE(
      std::isfinite(graph.shortest_paths_with_cut_links(source, zero, 50.0, 2).dist[last]));
  // A blocked spot elsewhere does not count against it.
  ASSERT_EQ(graph.cut_links_near(middle(1), 0.25), 1u);
  EXPECT_EQ(graph.cut_links()[0].times, 2);
  EXPECT_EQ(graph.cut_links().size(), 2u);
  // With both cut links allowed, the route takes both penalties.
  EXPECT_NEAR(graph.shortest_paths_with_cut_links(source, zero, 50.0, 3).dist[last], length + 150.0,
              1e-9);
  // Forgiven, each counts as cut once: tried again at max_cuts 2, one penalty each, still cut.
  RouteGraph forgiven = graph;
  forgiven.forgive_cuts();
  EXPECT_EQ(forgiven.cut_links()[0].times, 1);
  EXPECT_EQ(forgiven.cut_links()[1].times, 1);
  EXPECT_FALSE(forgiven.linked(cut.a, cut.b));
  EXPECT_NEAR(forgiven.shortest_paths_with_cut_links(source, zero, 50.0, 2).dist[last],
              length + 100.0, 1e-9);
  // The records survive a save and restore; an invalid record is refused.
  RouteGraph copy(RouteGraphConfig{1.5, 0.0});
  copy.restore(graph.state());
  EXPECT_EQ(copy.cut_links(), graph.cut_links());
  RouteGraph::State bad = graph.state();
  bad.cut_links.push_back(bad.cut_links[0]);
  EXPECT_THROW(copy.restore(bad), std::invalid_argument);
  bad = graph.state();
  bad.cut_links[0].times = 0;
  EXPECT_THROW(copy.restore(bad), std::invalid_argument);
  bad = graph.state();
  std::swap(bad.cut_links[0].a, bad.cut_links[0].b);
  EXPECT_THROW(copy.restore(bad), std::invalid_argument);
  EXPECT_EQ(copy.cut_links(), graph.cut_links());  // a refused state changes nothing
}

}  // namespace
}  // namespace burrow::explore
