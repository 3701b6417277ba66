#pragma once

// A hand-made world for the exploration tests: a grid of rock with floor carved out of it
// (corridors, junctions, dead ends), seen by an ideal sensor that returns one point per visible
// cell centre within its range: floor cells at the floor height, and the first rock cell along a
// line of sight as a wall point (rock is 1 m high, far above g_max). Independent of the library:
// line of sight by dense sampling, frontiers and reachability by brute force.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <queue>
#include <vector>

#include "burrow/control/pose2.h"
#include "burrow/map/dense_grid.h"
#include "burrow/map/geometry.h"
#include "burrow/sensor/point_cloud.h"

namespace burrow::explore::testing {

using map::CellBox;
using map::CellIndex;
using map::Point2;

class GridWorld {
 public:
  // Rock everywhere in `box` (cells at `resolution`); carve floor with add_floor().
  GridWorld(double resolution, CellBox box)
      : geometry_(resolution), box_(box), floor_(static_cast<std::size_t>(box.cells()), 0) {}

  // Floor over the rectangle [x0, x1) x [y0, y1) metres (cells whose centre lies inside).
  void add_floor(double x0, double y0, double x1, double y1) {
    for (std::int32_t i = box_.min.i; i < box_.max.i; ++i) {
      for (std::int32_t j = box_.min.j; j < box_.max.j; ++j) {
        const Point2 c = geometry_.centre_of({i, j});
        if (c.x >= x0 && c.x < x1 && c.y >= y0 && c.y < y1) floor_[offset({i, j})] = kFloor;
      }
    }
  }

  // A low wall over the rectangle: 0.3 m high (far above g_max, so untraversable), but the
  // sensor sees over it.
  void add_low_wall(double x0, double y0, double x1, double y1) {
    for (std::int32_t i = box_.min.i; i < box_.max.i; ++i) {
      for (std::int32_t j = box_.min.j; j < box_.max.j; ++j) {
        const Point2 c = geometry_.centre_of({i, j});
        if (c.x >= x0 && c.x < x1 && c.y >= y0 && c.y < y1) floor_[offset({i, j})] = kLowWall;
      }
    }
  }

  const map::MapGeometry& geometry() const { return geometry_; }
  const CellBox& box() const { return box_; }
  bool is_floor(CellIndex c) const { return box_.contains(c) && floor_[offset(c)] == kFloor; }
  // Rock blocks the line of sight; floor and low walls do not.
  bool is_transparent(CellIndex c) const { return box_.contains(c) && floor_[offset(c)] != kRock; }
  bool is_floor_at(Point2 p) const { return is_floor(geometry_.index_of(p)); }
  double height(CellIndex c) const {
    if (is_floor(c)) return kFloorHeight;
    return is_transparent(c) ? kLowWallHeight : kRockHeight;
  }

  // Distance from p to the nearest rock cell's square (brute force over a neighbourhood).
  double clearance(Point2 p, double max_m) const {
    const CellIndex c = geometry_.index_of(p);
    const std::int32_t n = geometry_.cells_for(max_m) + 1;
    double best = max_m;
    for (std::int32_t i = c.i - n; i <= c.i + n; ++i) {
      for (std::int32_t j = c.j - n; j <= c.j + n; ++j) {
        if (is_floor({i, j})) continue;
        const double r = geometry_.resolution();
        const double dx = std::max({i * r - p.x, 0.0, p.x - (i + 1) * r});
        const double dy = std::max({j * r - p.y, 0.0, p.y - (j + 1) * r});
        best = std::min(best, std::hypot(dx, dy));
      }
    }
    return best;
  }

  // The cell a line of sight from p towards c's centre ends in: c itself when only floor (or low
  // wall) lies before it, else the first rock cell on the way (the wall face the ray hits). Sampled
  // every quarter of a cell.
  CellIndex sight(Point2 p, CellIndex c) const {
    const Point2 q = geometry_.centre_of(c);
    const double len = std::hypot(q.x - p.x, q.y - p.y);
    const int samples = static_cast<int>(std::ceil(len / (0.25 * geometry_.resolution())));
    for (int s = 0; s < samples; ++s) {
      const double t = static_cast<double>(s) / samples;
      const CellIndex k = geometry_.index_of(p.x + t * (q.x - p.x), p.y + t * (q.y - p.y));
      if (k == c || !is_transparent(k)) return k;
    }
    return c;
  }

  // The cloud the ideal sensor at `sensor` (metres, map frame; identity orientation) takes:
  // one point at the centre of every cell a line of sight within `range_m` ends in, in the
  // sensor frame.
  sensor::PointCloud cloud(const Eigen::Vector3d& sensor, double range_m) const {
    sensor::PointCloud cloud;
    const Point2 p{sensor.x(), sensor.y()};
    const CellIndex c = geometry_.index_of(p);
    const std::int32_t n = geometry_.cells_for(range_m);
    const CellBox square = CellBox::around(c, n);
    std::vector<std::uint8_t> seen(static_cast<std::size_t>(square.cells()), 0);
    const auto slot = [&](CellIndex k) {
      return static_cast<std::size_t>((std::int64_t{k.i} - square.min.i) * square.cols() +
                                      (k.j - square.min.j));
    };
    for (std::int32_t i = square.min.i; i < square.max.i; ++i) {
      for (std::int32_t j = square.min.j; j < square.max.j; ++j) {
        const Point2 q = geometry_.centre_of({i, j});
        if (std::hypot(q.x - p.x, q.y - p.y) > range_m) continue;
        const CellIndex k = sight(p, {i, j});
        if (square.contains(k)) seen[slot(k)] = 1;
      }
    }
    for (std::int32_t i = square.min.i; i < square.max.i; ++i) {
      for (std::int32_t j = square.min.j; j < square.max.j; ++j) {
        if (!seen[slot({i, j})]) continue;
        const Point2 q = geometry_.centre_of({i, j});
        cloud.points.emplace_back(static_cast<float>(q.x - p.x), static_cast<float>(q.y - p.y),
                                  static_cast<float>(height({i, j}) - sensor.z()));
      }
    }
    return cloud;
  }

  static constexpr double kFloorHeight = 0.0;
  static constexpr double kRockHeight = 1.0;
  static constexpr double kLowWallHeight = 0.3;
  static constexpr std::uint8_t kRock = 0;
  static constexpr std::uint8_t kFloor = 1;
  static constexpr std::uint8_t kLowWall = 2;

 private:
  std::size_t offset(CellIndex c) const {
    return static_cast<std::size_t>((std::int64_t{c.i} - box_.min.i) * box_.cols() +
                                    (c.j - box_.min.j));
  }
  map::MapGeometry geometry_;
  CellBox box_;
  std::vector<std::uint8_t> floor_;
};

// Planning nodes and frontier cells of a whole map by brute force: a cell is a node when it is
// known, its largest height difference to a known 4-neighbour is at most g_max, and no
// untraversable cell centre lies within the robot radius; a frontier is a node with an unknown
// 4-neighbour. Reachability: 8-connected over nodes without corner cutting.
struct MapFrontiers {
  CellBox box;                     // the known bounds plus one cell
  std::vector<std::uint8_t> node;  // over box
  std::vector<CellIndex> frontiers;
  std::size_t reachable = 0;  // frontier cells reachable from the start

  bool is_node(CellIndex c) const {
    return box.contains(c) &&
           node[static_cast<std::size_t>((std::int64_t{c.i} - box.min.i) * box.cols() +
                                         (c.j - box.min.j))] != 0;
  }
  bool is_frontier(CellIndex c) const {
    for (const CellIndex f : frontiers) {
      if (f == c) return true;
    }
    return false;
  }
};

inline MapFrontiers brute_force_frontiers(const map::DenseGrid& g, double g_max, double radius_m,
                                          CellIndex start_near, double start_radius_m) {
  MapFrontiers out;
  const auto bounds = g.known_bounds();
  if (!bounds) return out;
  const CellBox box{{bounds->min.i - 1, bounds->min.j - 1}, {bounds->max.i + 1, bounds->max.j + 1}};
  out.box = box;
  const auto idx = [&](CellIndex c) {
    return static_cast<std::size_t>((std::int64_t{c.i} - box.min.i) * box.cols() +
                                    (c.j - box.min.j));
  };
  const CellIndex nb4[4] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
  std::vector<std::uint8_t> untrav(static_cast<std::size_t>(box.cells()), 0);
  for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
    for (std::int32_t j = box.min.j; j < box.max.j; ++j) {
      const auto h = g.find({i, j});
      if (!h) continue;
      double gh = 0.0;
      for (const CellIndex d : nb4) {
        if (const auto n = g.find({i + d.i, j + d.j})) {
          gh = std::max(gh, std::fabs(double{h->height} - double{n->height}));
        }
      }
      untrav[idx({i, j})] = gh > g_max ? 1 : 0;
    }
  }
  const double r_cells = radius_m / g.geometry().resolution();
  const auto limit = static_cast<std::int64_t>(r_cells * r_cells + 1e-6);
  const std::int32_t reach = static_cast<std::int32_t>(std::ceil(r_cells));
  std::vector<std::uint8_t>& node = out.node;
  node.assign(static_cast<std::size_t>(box.cells()), 0);
  for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
    for (std::int32_t j = box.min.j; j < box.max.j; ++j) {
      if (!g.is_known({i, j}) || untrav[idx({i, j})]) continue;
      bool near = false;
      for (std::int32_t a = -reach; a <= reach && !near; ++a) {
        for (std::int32_t b = -reach; b <= reach && !near; ++b) {
          const CellIndex n{i + a, j + b};
          if (std::int64_t{a} * a + std::int64_t{b} * b <= limit && box.contains(n) &&
              untrav[idx(n)]) {
            near = true;
          }
        }
      }
      node[idx({i, j})] = near ? 0 : 1;
    }
  }
  for (std::int32_t i = box.min.i; i < box.max.i; ++i) {
    for (std::int32_t j = box.min.j; j < box.max.j; ++j) {
      if (!node[idx({i, j})]) continue;
      for (const CellIndex d : nb4) {
        if (!g.is_known({i + d.i, j + d.j})) {
          out.frontiers.push_back({i, j});
          break;
        }
      }
    }
  }
  // The robot's start: the nearest node within the start radius.
  const auto is_node = [&](CellIndex c) { return out.is_node(c); };
  const std::int32_t sr = g.geometry().cells_for(start_radius_m);
  std::int64_t best = -1;
  CellIndex start{};
  for (std::int32_t a = -sr; a <= sr; ++a) {
    for (std::int32_t b = -sr; b <= sr; ++b) {
      const CellIndex c{start_near.i + a, start_near.j + b};
      const std::int64_t d2 = std::int64_t{a} * a + std::int64_t{b} * b;
      if (d2 > std::int64_t{sr} * sr || !is_node(c)) continue;
      if (best < 0 || d2 < best) {
        best = d2;
        start = c;
      }
    }
  }
  if (best < 0) return out;
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(box.cells()), 0);
  std::queue<CellIndex> q;
  q.push(start);
  seen[idx(start)] = 1;
  while (!q.empty()) {
    const CellIndex c = q.front();
    q.pop();
    for (std::int32_t a = -1; a <= 1; ++a) {
      for (std::int32_t b = -1; b <= 1; ++b) {
        const CellIndex n{c.i + a, c.j + b};
        if ((a == 0 && b == 0) || !is_node(n) || seen[idx(n)]) continue;
        if (a != 0 && b != 0 && !(is_node({c.i + a, c.j}) && is_node({c.i, c.j + b}))) continue;
        seen[idx(n)] = 1;
        q.push(n);
      }
    }
  }
  for (const CellIndex f : out.frontiers) out.reachable += seen[idx(f)];
  return out;
}

}  // namespace burrow::explore::testing
