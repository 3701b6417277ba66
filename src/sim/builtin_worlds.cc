#include "burrow/sim/builtin_worlds.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "burrow/map/checksum.h"
#include "burrow/map/geometry.h"
#include "burrow/sim/procedural_noise.h"
#include "burrow/sim/tunnel_footprint.h"
#include "burrow/sim/tunnel_mesher.h"

namespace burrow::sim {

namespace {

using map::Point2;
using namespace procedural;  // the worlds are made of its parts

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Shared pieces of the worlds.

double bump_height(const Bump& b, double x, double y) {
  const double dx = x - b.x;
  const double dy = y - b.y;
  const double r2 = dx * dx + dy * dy;
  if (r2 >= b.radius * b.radius) return 0.0;
  const double u = std::sqrt(r2) / b.radius;
  if (b.column) return u < 0.75 ? b.height : b.height * (1.0 - u) / 0.25;
  return b.height * std::pow(1.0 - u, b.sharpness);
}

// Bumps bucketed like the segments.
class BumpField {
 public:
  explicit BumpField(std::vector<Bump> bumps) : bumps_(std::move(bumps)) {}
  double operator()(double x, double y) const {
    double h = 0.0;
    for (const Bump& b : bumps_) {
      if (std::abs(x - b.x) < b.radius && std::abs(y - b.y) < b.radius) {
        h = std::max(h, bump_height(b, x, y));
      }
    }
    return h;
  }
  const std::vector<Bump>& bumps() const { return bumps_; }

 private:
  std::vector<Bump> bumps_;
};

// A pile of rubble: a steep cone with a few stones on it.
void add_rubble(std::vector<Bump>& out, Rng& rng, Point2 c, double radius, double height) {
  out.push_back({c.x, c.y, radius, height, 1.1, false});
  const int stones = 2 + static_cast<int>(rng.index(3));
  for (int s = 0; s < stones; ++s) {
    const double a = rng.uniform(0.0, 2.0 * kPi);
    const double r = rng.uniform(0.2, 0.7) * radius;
    const double sr = rng.uniform(0.25, 0.45);
    const double base = height * std::pow(1.0 - r / radius, 1.1);
    out.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a), sr, base + rng.uniform(0.15, 0.35),
                   1.0, false});
  }
}

double platform_rise(const std::vector<Platform>& platforms, double x, double y) {
  double h = 0.0;
  for (const Platform& p : platforms) {
    const double dx = x - p.centre.x;
    const double dy = y - p.centre.y;
    const double a = dx * p.along.x + dy * p.along.y;
    const double l = -dx * p.along.y + dy * p.along.x;
    if (std::abs(a) < p.half_length && std::abs(l) < p.half_width) h += p.rise;
  }
  return h;
}

// A polyline from a to b, about 1 m between points, wandering sideways by a sine that
// vanishes at both ends.
std::vector<Point2> wander(Point2 a, Point2 b, double amplitude, int waves, double phase) {
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  const double len = std::hypot(dx, dy);
  const int n = std::max(2, static_cast<int>(std::ceil(len / 1.0)) + 1);
  const double nx = -dy / len;
  const double ny = dx / len;
  std::vector<Point2> pts;
  pts.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / (n - 1);
    const double off = amplitude * std::sin(kPi * t) * std::sin(kPi * waves * t + phase) +
                       0.3 * amplitude * std::sin(kPi * t) * std::sin(3.7 * kPi * t + 2 * phase);
    pts.push_back({a.x + t * dx + off * nx, a.y + t * dy + off * ny});
  }
  return pts;
}

Tunnel make_tunnel(std::vector<Point2> pts, double half_width, double variation, std::uint64_t seed,
                   double ceiling) {
  Tunnel t;
  t.points = std::move(pts);
  t.ceiling_m = ceiling;
  double s = 0.0;
  for (std::size_t k = 0; k < t.points.size(); ++k) {
    if (k > 0)
      s += std::hypot(t.points[k].x - t.points[k - 1].x, t.points[k].y - t.points[k - 1].y);
    t.half_width.push_back(half_width + variation * value_noise(s / 9.0, 0.5, seed));
  }
  return t;
}

double polyline_length(const std::vector<Point2>& p) {
  double s = 0.0;
  for (std::size_t k = 1; k < p.size(); ++k)
    s += std::hypot(p[k].x - p[k - 1].x, p[k].y - p[k - 1].y);
  return s;
}

// The arched, rough ceiling: `mid` above the floor in the middle, lower by up to `drop` within
// `reach` of the wall (sdf is minus the distance to the wall).
double arched_ceiling(double floor, double sdf, double mid, double drop, double reach, double x,
                      double y, std::uint64_t seed) {
  const double t = std::max(0.0, 1.0 + sdf / reach);  // 1 at the wall, 0 from `reach` inward
  return floor + mid - drop * t * t + 0.12 * fbm(x, y, 2.5, 2, seed);
}

// Grid bounds around the footprint, on multiples of the spacing.
void fit_grid(Site& site, const FootprintField& field, const std::vector<OpenArea>& open,
              double margin) {
  double x0 = std::numeric_limits<double>::infinity();
  double y0 = x0;
  double x1 = -x0;
  double y1 = -x0;
  for (const Segment& s : field.segments()) {
    const double r = std::max(s.ha, s.hb);
    x0 = std::min({x0, s.a.x - r, s.b.x - r});
    y0 = std::min({y0, s.a.y - r, s.b.y - r});
    x1 = std::max({x1, s.a.x + r, s.b.x + r});
    y1 = std::max({y1, s.a.y + r, s.b.y + r});
  }
  for (const OpenArea& o : open) {
    x0 = std::min(x0, o.x0);
    y0 = std::min(y0, o.y0);
    x1 = std::max(x1, o.x1);
    y1 = std::max(y1, o.y1);
  }
  const double s = site.spacing;
  site.x0 = std::floor((x0 - margin) / s) * s;
  site.y0 = std::floor((y0 - margin) / s) * s;
  site.x1 = std::ceil((x1 + margin) / s) * s;
  site.y1 = std::ceil((y1 + margin) / s) * s;
}

// The unit direction of a polyline at its point k.
Point2 direction_at(const std::vector<Point2>& p, std::size_t k) {
  const std::size_t a = k == 0 ? 0 : k - 1;
  const std::size_t b = std::min(k + 1, p.size() - 1);
  const double dx = p[b].x - p[a].x;
  const double dy = p[b].y - p[a].y;
  const double len = std::hypot(dx, dy);
  return len > 0.0 ? Point2{dx / len, dy / len} : Point2{1.0, 0.0};
}

// Rubble piles along tunnels, each against one wall so that a passage remains; kept away from
// the tunnels' ends (junctions) and from each other.
void scatter_rubble(std::vector<Bump>& out, Rng& rng, const std::vector<Tunnel>& tunnels, int piles,
                    double end_margin) {
  int placed = 0;
  for (int attempt = 0; attempt < piles * 20 && placed < piles; ++attempt) {
    const Tunnel& t = tunnels[rng.index(tunnels.size())];
    const double len = polyline_length(t.points);
    if (len < 2.0 * end_margin + 4.0) continue;
    const auto k = static_cast<std::size_t>(rng.uniform(end_margin, len - end_margin) / len *
                                            static_cast<double>(t.points.size() - 1));
    const Point2 d = direction_at(t.points, k);
    const double hw = t.half_width[k];
    const double radius = rng.uniform(0.7, 1.1);
    const double side = rng.chance(0.5) ? 1.0 : -1.0;
    const double off = side * (hw - 0.3 * radius);
    const Point2 c{t.points[k].x - d.y * off, t.points[k].y + d.x * off};
    bool clear = true;
    for (const Bump& b : out) clear = clear && std::hypot(b.x - c.x, b.y - c.y) > 8.0;
    if (!clear) continue;
    add_rubble(out, rng, c, radius, rng.uniform(1.6, 2.2) * radius);
    ++placed;
  }
}

BuiltinMesh finish(const Site& site, StartPose start, double centreline) {
  Mesher mesher(site);
  BuiltinMesh out;
  out.mesh = mesher.run();
  out.start = start;
  out.centreline_length_m = centreline;
  return out;
}

// ---------------------------------------------------------------------------------------------
// The worlds.

BuiltinMesh demo_tunnel(std::uint64_t seed) {
  Rng rng(seed);
  const std::uint64_t ns = rng.next();
  std::vector<Tunnel> tunnels;
  const double bend = rng.uniform(-3.0, 3.0);
  tunnels.push_back(make_tunnel(wander({0.0, 0.0}, {55.0, bend}, 2.0, 1, rng.uniform(0, kPi)), 2.0,
                                0.2, ns + 1, 3.0));
  // The branch leaves the main tunnel at about half its length.
  const Point2 root = tunnels[0].points[tunnels[0].points.size() / 2];
  const double side = rng.chance(0.5) ? 1.0 : -1.0;
  tunnels.push_back(make_tunnel(
      wander(root, {root.x + rng.uniform(-5.0, 5.0), root.y + side * 30.0}, 1.5, 1, 0.5), 1.9, 0.15,
      ns + 2, 2.9));
  std::vector<Bump> bumps;
  scatter_rubble(bumps, rng, tunnels, 1, 12.0);
  const BumpField rubble(std::move(bumps));
  const FootprintField field(tunnels, {}, 1.0);
  Site site;
  site.spacing = 0.2;
  site.field = &field;
  fit_grid(site, field, {}, 1.0);
  site.roofed = [](double, double) { return true; };
  site.floor = [&](double x, double y, double) {
    return 0.01 * x + 0.04 * fbm(x, y, 1.6, 2, ns + 3) + rubble(x, y);
  };
  site.ceiling = [&](double x, double y, double sdf, double h) {
    return arched_ceiling(h - rubble(x, y), sdf, 3.0, 0.6, 1.4, x, y, ns + 4);
  };
  site.wall_top = [](double, double, double h) { return h + 3.0; };
  double len = 0.0;
  for (const Tunnel& t : tunnels) len += polyline_length(t.points);
  return finish(site, StartPose{2.5, 0.0, 0.0, std::nullopt}, len);
}

BuiltinMesh entrance(std::uint64_t seed) {
  Rng rng(seed);
  const std::uint64_t ns = rng.next();
  // Open ground before the cliff (x < 0), the portal at x = 0, the tunnel running 130 m into
  // the hill and descending gently.
  const std::vector<OpenArea> apron{{-26.0, -13.0, 0.0, 13.0, 3.0}};
  std::vector<Tunnel> tunnels;
  std::vector<Point2> main;
  const double phase = rng.uniform(0.0, 2.0 * kPi);
  for (int k = 0; k <= 132; ++k) {
    const double x = -2.0 + k;
    const double t = std::max(0.0, x) / 130.0;
    main.push_back({x, 4.0 * std::sin(kPi * t) * std::sin(1.5 * kPi * t + phase) * t});
  }
  tunnels.push_back(make_tunnel(main, 2.3, 0.2, ns + 1, 3.1));
  // A side niche (a refuge) two thirds in.
  const std::size_t kn = 88;
  const Point2 d = direction_at(main, kn);
  const double side = rng.chance(0.5) ? 1.0 : -1.0;
  const Point2 n0 = main[kn];
  const Point2 n1{n0.x - side * d.y * 12.0 + d.x * 3.0, n0.y + side * d.x * 12.0 + d.y * 3.0};
  tunnels.push_back(make_tunnel(wander(n0, n1, 0.5, 1, 0.0), 1.7, 0.1, ns + 2, 2.8));
  std::vector<Bump> bumps;
  {
    // Rubble in the tunnel (not before 15 m in), boulders on the open ground.
    Rng r2(ns + 7);
    std::vector<Tunnel> inner{
        make_tunnel(std::vector<Point2>(main.begin() + 17, main.end()), 2.3, 0.0, ns + 1, 3.1)};
    scatter_rubble(bumps, r2, inner, 3, 4.0);
    for (int b = 0; b < 4; ++b) {
      const Point2 c{rng.uniform(-22.0, -8.0), rng.uniform(-9.0, 9.0)};
      if (std::abs(c.y) < 2.5 && c.x < -15.0) continue;  // keep the start clear
      bumps.push_back({c.x, c.y, rng.uniform(0.5, 0.9), rng.uniform(0.7, 1.2), 1.0, false});
    }
  }
  const BumpField rocks(std::move(bumps));
  const FootprintField field(tunnels, apron, 1.0);
  Site site;
  site.spacing = 0.2;
  site.field = &field;
  fit_grid(site, field, apron, 1.0);
  site.roofed = [](double x, double) { return x > 0.0; };
  auto ground = [ns](double x, double y) {
    // Outside: gentle rough ground; inside: a 3 % descent, uneven floor.
    const double outside = 0.12 * fbm(x, y, 5.0, 3, ns + 3) - 0.01 * std::min(x, 0.0);
    return outside - 0.03 * std::max(0.0, x) + 0.03 * fbm(x, y, 1.5, 2, ns + 4);
  };
  site.floor = [&, ground](double x, double y, double) { return ground(x, y) + rocks(x, y); };
  site.ceiling = [&, ground](double x, double y, double sdf, double) {
    return arched_ceiling(ground(x, y), sdf, 3.1, 0.6, 1.5, x, y, ns + 5);
  };
  // The cliff above the portal, berms around the rest of the open ground.
  site.wall_top = [](double x, double, double h) { return h + (x > -4.0 ? 9.0 : 2.5); };
  double len = 0.0;
  for (const Tunnel& t : tunnels) len += polyline_length(t.points);
  return finish(site, StartPose{-18.0, 0.0, 0.0, std::nullopt}, len);
}

BuiltinMesh outdoor(std::uint64_t seed) {
  Rng rng(seed);
  const std::uint64_t ns = rng.next();
  const std::vector<OpenArea> field_area{{-20.0, -20.0, 20.0, 20.0, 2.0}};
  const StartPose start{-15.0, -15.0, kPi / 4.0, std::nullopt};
  std::vector<Bump> bumps;
  auto clear_of = [&](double x, double y, double r) {
    if (std::hypot(x - start.x, y - start.y) < 4.0 + r) return false;
    for (const Bump& b : bumps) {
      if (std::hypot(b.x - x, b.y - y) < b.radius + r + 1.5) return false;
    }
    return true;
  };
  for (int attempt = 0, rocks = 0; attempt < 200 && rocks < 9; ++attempt) {
    const double r = rng.uniform(0.5, 1.1);
    const double x = rng.uniform(-17.0, 17.0);
    const double y = rng.uniform(-17.0, 17.0);
    if (!clear_of(x, y, r)) continue;
    bumps.push_back({x, y, r, rng.uniform(1.2, 1.8) * r, 1.2, false});
    ++rocks;
  }
  for (int attempt = 0, trees = 0; attempt < 200 && trees < 7; ++attempt) {
    const double r = rng.uniform(0.25, 0.4);
    const double x = rng.uniform(-17.0, 17.0);
    const double y = rng.uniform(-17.0, 17.0);
    if (!clear_of(x, y, r)) continue;
    bumps.push_back({x, y, r, rng.uniform(3.0, 5.0), 1.0, true});
    ++trees;
  }
  const BumpField obstacles(std::move(bumps));
  const FootprintField field({}, field_area, 1.0);
  Site site;
  site.spacing = 0.2;
  site.field = &field;
  fit_grid(site, field, field_area, 1.0);
  site.roofed = [](double, double) { return false; };
  site.floor = [&, ns](double x, double y, double) {
    // Rolling ground, tussocks, grass.
    return 0.25 * fbm(x, y, 7.0, 3, ns + 1) + 0.04 * fbm(x, y, 0.9, 2, ns + 2) +
           0.01 * value_noise(x * 4.1, y * 4.1, ns + 3) + obstacles(x, y);
  };
  site.ceiling = [](double, double, double, double h) { return h; };
  site.wall_top = [](double, double, double h) { return h + 2.0; };
  return finish(site, start, 0.0);
}

BuiltinMesh network(std::uint64_t seed) {
  Rng rng(seed);
  const std::uint64_t ns = rng.next();
  // Nodes on a jittered 5 x 5 grid, 130 m apart; the entrance node at the origin.
  constexpr int kGridSide = 5;
  constexpr double kSpacing = 130.0;
  std::vector<Point2> nodes;
  for (int j = 0; j < kGridSide; ++j) {
    for (int i = 0; i < kGridSide; ++i) {
      const bool origin = i == 0 && j == 0;
      nodes.push_back({i * kSpacing + (origin ? 0.0 : rng.uniform(-20.0, 20.0)),
                       j * kSpacing + (origin ? 0.0 : rng.uniform(-20.0, 20.0))});
    }
  }
  struct Edge {
    int a, b;
  };
  std::vector<Edge> candidates;
  for (int j = 0; j < kGridSide; ++j) {
    for (int i = 0; i < kGridSide; ++i) {
      if (i + 1 < kGridSide) candidates.push_back({j * kGridSide + i, j * kGridSide + i + 1});
      if (j + 1 < kGridSide) candidates.push_back({j * kGridSide + i, (j + 1) * kGridSide + i});
    }
  }
  for (std::size_t k = candidates.size(); k > 1; --k) {  // Fisher-Yates
    std::swap(candidates[k - 1], candidates[rng.index(k)]);
  }
  // A random spanning tree (Kruskal on the shuffled edges)...
  std::vector<int> parent(nodes.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> root = [&](int v) {
    return parent[v] == v ? v : parent[v] = root(parent[v]);
  };
  std::vector<Edge> edges;
  std::vector<Edge> spare;
  for (const Edge& e : candidates) {
    const int ra = root(e.a);
    const int rb = root(e.b);
    if (ra != rb) {
      parent[ra] = rb;
      edges.push_back(e);
    } else {
      spare.push_back(e);
    }
  }
  // ...pruned of some leaves (never the entrance)...
  std::vector<bool> alive(nodes.size(), true);
  for (int removed = 0, attempt = 0; removed < 7 && attempt < 200; ++attempt) {
    std::vector<int> degree(nodes.size(), 0);
    for (const Edge& e : edges) ++degree[e.a], ++degree[e.b];
    const std::size_t k = rng.index(edges.size());
    const Edge e = edges[k];
    const int leaf = degree[e.a] == 1 ? e.a : degree[e.b] == 1 ? e.b : -1;
    if (leaf <= 0) continue;
    alive[leaf] = false;
    edges.erase(edges.begin() + static_cast<std::ptrdiff_t>(k));
    ++removed;
  }
  // ...with three loops closed.
  for (int added = 0; added < 3 && !spare.empty();) {
    const std::size_t k = rng.index(spare.size());
    const Edge e = spare[k];
    spare.erase(spare.begin() + static_cast<std::ptrdiff_t>(k));
    if (!alive[e.a] || !alive[e.b]) continue;
    edges.push_back(e);
    ++added;
  }
  std::vector<Tunnel> tunnels;
  for (const Edge& e : edges) {
    const int waves = 1 + static_cast<int>(rng.index(2));
    tunnels.push_back(make_tunnel(
        wander(nodes[e.a], nodes[e.b], rng.uniform(3.0, 10.0), waves, rng.uniform(0.0, kPi)),
        rng.uniform(2.1, 2.45), 0.2, rng.next(), rng.uniform(3.3, 3.9)));
  }
  // Side galleries: short dead ends off the middle parts of tunnels.
  const std::size_t main_tunnels = tunnels.size();
  for (int g = 0; g < 8; ++g) {
    const Tunnel& host = tunnels[rng.index(main_tunnels)];
    const auto k = static_cast<std::size_t>(rng.uniform(0.25, 0.75) *
                                            static_cast<double>(host.points.size() - 1));
    const Point2 d = direction_at(host.points, k);
    const double side = rng.chance(0.5) ? 1.0 : -1.0;
    const double len = rng.uniform(12.0, 28.0);
    const double skew = rng.uniform(-0.4, 0.4);
    const Point2 a = host.points[k];
    const Point2 b{a.x + len * (-side * d.y + skew * d.x), a.y + len * (side * d.x + skew * d.y)};
    tunnels.push_back(make_tunnel(wander(a, b, 1.0, 1, 0.0), rng.uniform(1.6, 2.0), 0.1, rng.next(),
                                  rng.uniform(2.9, 3.3)));
  }
  double centreline = 0.0;
  for (const Tunnel& t : tunnels) centreline += polyline_length(t.points);

  // Rubble piles, and raised stretches (a step up and a step down) away from junctions and
  // galleries.
  std::vector<Bump> bumps;
  const std::vector<Tunnel> mains(tunnels.begin(),
                                  tunnels.begin() + static_cast<std::ptrdiff_t>(main_tunnels));
  scatter_rubble(bumps, rng, mains, 30, 15.0);
  std::vector<Platform> platforms;
  const FootprintField field(tunnels, {}, 1.0);
  for (int attempt = 0; attempt < 100 && platforms.size() < 5; ++attempt) {
    const std::size_t ti = rng.index(main_tunnels);
    const Tunnel& t = tunnels[ti];
    const auto k =
        static_cast<std::size_t>(rng.uniform(0.2, 0.8) * static_cast<double>(t.points.size() - 1));
    const Point2 c = t.points[k];
    const Platform p{c, direction_at(t.points, k), rng.uniform(3.0, 8.0), 6.0,
                     rng.uniform(0.08, 0.14)};
    bool clear = true;
    for (const Segment& s : field.segments()) {  // no other tunnel within reach
      if (s.tunnel != static_cast<int>(ti) && segment_sdf(s, c.x, c.y) < p.half_length + 14.0) {
        clear = false;
      }
    }
    for (const Bump& b : bumps)
      clear = clear && std::hypot(b.x - c.x, b.y - c.y) > p.half_length + 4.0;
    if (clear) platforms.push_back(p);
  }
  const BumpField rubble(std::move(bumps));
  Site site;
  site.spacing = 0.25;
  site.field = &field;
  fit_grid(site, field, {}, 1.0);
  site.roofed = [](double, double) { return true; };
  auto ground = [ns, &platforms](double x, double y) {
    // Ramps: the network climbs and dips by a few metres over hundreds (slopes up to ~8 %).
    const double terrain = 4.0 * std::sin(x / 70.0 + 0.3 * std::sin(y / 50.0)) +
                           3.0 * std::sin(y / 55.0 + 1.3) + 6.0 * fbm(x, y, 160.0, 2, ns + 1);
    return terrain + 0.05 * fbm(x, y, 1.8, 3, ns + 2) + platform_rise(platforms, x, y);
  };
  site.floor = [&, ground](double x, double y, double) { return ground(x, y) + rubble(x, y); };
  site.ceiling = [ns, ground](double x, double y, double sdf, double) {
    const double mid = 3.6 + 0.3 * fbm(x, y, 60.0, 2, ns + 5);
    return arched_ceiling(ground(x, y), sdf, mid, 0.9, 1.6, x, y, ns + 6);
  };
  site.wall_top = [](double, double, double h) { return h + 3.0; };
  // Start at the entrance node, facing along a tunnel that leaves it (node 0 is always the first
  // end of its edges).
  double yaw = 0.0;
  for (const Tunnel& t : tunnels) {
    if (std::hypot(t.points.front().x, t.points.front().y) < 1e-9) {
      const Point2 dd = direction_at(t.points, 3);
      yaw = std::atan2(dd.y, dd.x);
      break;
    }
  }
  return finish(site, StartPose{0.0, 0.0, yaw, std::nullopt}, centreline);
}

}  // namespace

std::vector<std::string> builtin_world_names() {
  return {"demo_tunnel", "entrance", "network", "outdoor"};
}

bool is_builtin_world(const std::string& name) {
  const auto names = builtin_world_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

BuiltinMesh make_builtin_mesh(const std::string& name, std::uint64_t seed) {
  if (name == "demo_tunnel") return demo_tunnel(seed);
  if (name == "entrance") return entrance(seed);
  if (name == "network") return network(seed);
  if (name == "outdoor") return outdoor(seed);
  std::string choices;
  for (const std::string& n : builtin_world_names()) choices += (choices.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown built-in world '" + name + "' (choose " + choices + ")");
}

World make_builtin_world(const std::string& name, std::uint64_t seed) {
  BuiltinMesh built = make_builtin_mesh(name, seed);
  return World(name, std::move(built.mesh), built.start);
}

}  // namespace burrow::sim
