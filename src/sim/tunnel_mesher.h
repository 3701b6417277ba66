#pragma once

// The built-in worlds' meshing: marching squares over a vertex grid of a footprint, floor, walls
// and ceiling, watertight. Internal to the built-in worlds (sim/builtin_worlds.cc); not an API.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "burrow/sim/tunnel_footprint.h"
#include "burrow/sim/world.h"

namespace burrow::sim::procedural {

// Meshing: marching squares over a vertex grid, one row of cells at a time. Inside the footprint
// the floor is a height field on the grid (cells cut by the boundary keep their inside part);
// along the boundary stand vertical walls, up to the ceiling where the cell is roofed and to the
// wall top on open ground; where roofed cells meet open ones a face closes the gap above the
// tunnel mouth (a portal in a cliff). Vertices on shared corners and edges are shared, so the
// mesh is watertight.

struct Site {
  double spacing = 0.25;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // vertex grid bounds
  const FootprintField* field = nullptr;
  std::function<bool(double, double)> roofed;                     // at a cell centre
  std::function<double(double, double, double)> floor;            // (x, y, sdf)
  std::function<double(double, double, double, double)> ceiling;  // (x, y, sdf, floor)
  std::function<double(double, double, double)> wall_top;         // (x, y, floor)
};

class Mesher {
 public:
  explicit Mesher(const Site& site) : site_(site) {
    s_ = site.spacing;
    nx_ = static_cast<std::int64_t>(std::ceil((site.x1 - site.x0) / s_)) + 1;
    ny_ = static_cast<std::int64_t>(std::ceil((site.y1 - site.y0) / s_)) + 1;
    for (auto& r : rows_) r.resize(nx_);
    vedge_.assign(static_cast<std::size_t>(nx_), Ids{});
  }

  TriangleMesh run() {
    compute_row(0, rows_[0]);
    for (std::int64_t j = 0; j + 1 < ny_; ++j) {
      compute_row(j + 1, rows_[1]);
      std::fill(vedge_.begin(), vedge_.end(), Ids{});
      for (std::int64_t i = 0; i + 1 < nx_; ++i) cell(i, j);
      std::swap(rows_[0], rows_[1]);
    }
    return std::move(mesh_);
  }

 private:
  enum Kind { kFloorV = 0, kCeilV = 1, kTopV = 2 };
  struct Ids {
    std::array<std::int32_t, 3> id{-1, -1, -1};
  };
  struct Vertex {
    double sdf = std::numeric_limits<double>::infinity();
    double h = 0, c = 0, top = 0;
    Ids corner, hedge;  // the corner and the edge to (i + 1, j)
  };
  // A point of a cell's inside polygon: a corner (0..3) or the crossing on edge k -> k + 1.
  struct PolyPoint {
    bool crossing;
    int k;
  };

  double x_of(std::int64_t i) const { return site_.x0 + static_cast<double>(i) * s_; }
  double y_of(std::int64_t j) const { return site_.y0 + static_cast<double>(j) * s_; }

  void compute_row(std::int64_t j, std::vector<Vertex>& row) {
    const double y = y_of(j);
    const double band = 3.0 * s_;
    for (std::int64_t i = 0; i < nx_; ++i) {
      Vertex& v = row[static_cast<std::size_t>(i)];
      v = Vertex{};
      const double x = x_of(i);
      v.sdf = site_.field->sdf(x, y);
      if (!(v.sdf < band)) continue;
      v.h = site_.floor(x, y, v.sdf);
      v.c = site_.ceiling(x, y, v.sdf, v.h);
      v.top = site_.wall_top(x, y, v.h);
    }
  }

  // Corner k of cell (i, j), counter-clockwise from (i, j).
  Vertex& corner(std::int64_t i, int k) {
    const std::int64_t di = (k == 1 || k == 2) ? 1 : 0;
    const int r = (k >= 2) ? 1 : 0;
    return rows_[r][static_cast<std::size_t>(i + di)];
  }
  Point2 corner_xy(std::int64_t i, std::int64_t j, int k) const {
    const std::int64_t di = (k == 1 || k == 2) ? 1 : 0;
    const std::int64_t dj = (k >= 2) ? 1 : 0;
    return {x_of(i + di), y_of(j + dj)};
  }
  // The ids of edge k of cell (i, j): bottom and top are horizontal edges of the two vertex
  // rows, left and right are this row of cells' vertical edges.
  Ids& edge_ids(std::int64_t i, int k) {
    switch (k) {
      case 0:
        return rows_[0][static_cast<std::size_t>(i)].hedge;
      case 1:
        return vedge_[static_cast<std::size_t>(i + 1)];
      case 2:
        return rows_[1][static_cast<std::size_t>(i)].hedge;
      default:
        return vedge_[static_cast<std::size_t>(i)];
    }
  }

  double value(const Vertex& v, Kind kind) const {
    return kind == kFloorV ? v.h : kind == kCeilV ? v.c : v.top;
  }

  std::int32_t push(double x, double y, double z) {
    mesh_.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y),
                                static_cast<float>(z));
    return static_cast<std::int32_t>(mesh_.vertices.size() - 1);
  }

  std::int32_t point_id(std::int64_t i, std::int64_t j, const PolyPoint& p, Kind kind) {
    if (!p.crossing) {
      Vertex& v = corner(i, p.k);
      std::int32_t& id = v.corner.id[kind];
      if (id < 0) {
        const Point2 xy = corner_xy(i, j, p.k);
        id = push(xy.x, xy.y, value(v, kind));
      }
      return id;
    }
    // Edge k runs from corner k to corner k + 1; the edge's own direction (increasing i or j)
    // fixes the interpolation, so both cells sharing the edge get the same point.
    const int ka = p.k;
    const int kb = (p.k + 1) % 4;
    const bool forward = (ka == 0 || ka == 1);  // bottom: 0 -> 1, right: 1 -> 2
    const int lo = forward ? ka : kb;
    const int hi = forward ? kb : ka;
    std::int32_t& id = edge_ids(i, p.k).id[kind];
    if (id < 0) {
      const Vertex& a = corner(i, lo);
      const Vertex& b = corner(i, hi);
      // Clamped away from the corners, so no triangle degenerates.
      const double t = std::clamp(a.sdf / (a.sdf - b.sdf), 0.02, 0.98);
      const Point2 pa = corner_xy(i, j, lo);
      const Point2 pb = corner_xy(i, j, hi);
      const double za = value(a, kind);
      const double zb = value(b, kind);
      id = push(pa.x + t * (pb.x - pa.x), pa.y + t * (pb.y - pa.y), za + t * (zb - za));
    }
    return id;
  }

  void tri(std::int32_t a, std::int32_t b, std::int32_t c) {
    mesh_.triangles.emplace_back(a, b, c);
  }

  // A vertical quad along p -> q, facing left of p -> q (into the cell) when `inward`.
  void quad(std::int32_t pb, std::int32_t qb, std::int32_t pt, std::int32_t qt, bool inward) {
    if (inward) {
      tri(pb, pt, qt);
      tri(pb, qt, qb);
    } else {
      tri(pb, qb, qt);
      tri(pb, qt, pt);
    }
  }

  void cell(std::int64_t i, std::int64_t j) {
    std::array<bool, 4> in{};
    int count = 0;
    for (int k = 0; k < 4; ++k) {
      in[static_cast<std::size_t>(k)] = corner(i, k).sdf < 0.0;
      count += in[static_cast<std::size_t>(k)] ? 1 : 0;
    }
    if (count == 0) return;
    const Point2 centre{x_of(i) + 0.5 * s_, y_of(j) + 0.5 * s_};
    const bool roofed = site_.roofed(centre.x, centre.y);

    // Inside polygons, counter-clockwise. A saddle (diagonal corners inside) is one hexagon
    // when the centre is inside, else two triangles.
    std::vector<std::vector<PolyPoint>> polys;
    const bool saddle = count == 2 && in[0] == in[2];
    if (saddle && site_.field->sdf(centre.x, centre.y) >= 0.0) {
      const int a = in[0] ? 0 : 1;
      const int b = a + 2;
      polys.push_back({{false, a}, {true, a}, {true, (a + 3) % 4}});
      polys.push_back({{false, b}, {true, b}, {true, (b + 3) % 4}});
      // Counter-clockwise: corner, the crossing after it, the crossing before it.
    } else {
      std::vector<PolyPoint> poly;
      for (int k = 0; k < 4; ++k) {
        if (in[static_cast<std::size_t>(k)]) poly.push_back({false, k});
        if (in[static_cast<std::size_t>(k)] != in[static_cast<std::size_t>((k + 1) % 4)]) {
          poly.push_back({true, k});
        }
      }
      polys.push_back(std::move(poly));
    }

    for (const auto& poly : polys) {
      const std::size_t n = poly.size();
      std::vector<std::int32_t> f(n);
      for (std::size_t k = 0; k < n; ++k) f[k] = point_id(i, j, poly[k], kFloorV);
      for (std::size_t k = 1; k + 1 < n; ++k) tri(f[0], f[k], f[k + 1]);
      const Kind top_kind = roofed ? kCeilV : kTopV;
      std::vector<std::int32_t> c(n);
      for (std::size_t k = 0; k < n; ++k) {
        c[k] = roofed ? point_id(i, j, poly[k], kCeilV) : -1;
      }
      if (roofed) {
        for (std::size_t k = 1; k + 1 < n; ++k) tri(c[0], c[k + 1], c[k]);
      }
      // Walls: the polygon edges from an exit crossing (inside corner before it) to the next
      // point, an entry crossing.
      for (std::size_t k = 0; k < n; ++k) {
        const PolyPoint& p = poly[k];
        const PolyPoint& q = poly[(k + 1) % n];
        if (!p.crossing || !q.crossing) continue;
        if (!in[static_cast<std::size_t>(p.k)]) continue;  // p must be an exit
        const std::int32_t pt = roofed ? c[k] : point_id(i, j, p, top_kind);
        const std::int32_t qt = roofed ? c[(k + 1) % n] : point_id(i, j, q, top_kind);
        quad(f[k], f[(k + 1) % n], pt, qt, true);
      }
    }

    if (!roofed) return;
    // Faces above a tunnel mouth: along each edge to an open neighbour, from the ceiling up to
    // the neighbour's wall top, facing the open side.
    for (int k = 0; k < 4; ++k) {
      const Point2 nb{centre.x + (k == 1   ? s_
                                  : k == 3 ? -s_
                                           : 0.0),
                      centre.y + (k == 2   ? s_
                                  : k == 0 ? -s_
                                           : 0.0)};
      if (site_.roofed(nb.x, nb.y)) continue;
      const int kb = (k + 1) % 4;
      const bool ia = in[static_cast<std::size_t>(k)];
      const bool ib = in[static_cast<std::size_t>(kb)];
      if (!ia && !ib) continue;
      const PolyPoint a = ia ? PolyPoint{false, k} : PolyPoint{true, k};
      const PolyPoint b = ib ? PolyPoint{false, kb} : PolyPoint{true, k};
      quad(point_id(i, j, a, kCeilV), point_id(i, j, b, kCeilV), point_id(i, j, a, kTopV),
           point_id(i, j, b, kTopV), false);
    }
  }

  const Site& site_;
  double s_ = 0.25;
  std::int64_t nx_ = 0;
  std::int64_t ny_ = 0;
  std::array<std::vector<Vertex>, 2> rows_;  // vertex rows j and j + 1
  std::vector<Ids> vedge_;                   // vertical edges of the current row of cells
  TriangleMesh mesh_;
};

}  // namespace burrow::sim::procedural
