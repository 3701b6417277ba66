#pragma once

// The built-in worlds' footprints: tunnels, open areas, bumps and platforms as a signed distance
// field. Internal to the built-in worlds (sim/builtin_worlds.cc); not an API.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "burrow/map/geometry.h"

namespace burrow::sim::procedural {

using map::Point2;

// Tunnel footprints as a signed distance field: the union of capsules around the centreline
// segments (radius = the tunnel's half width there) and of rounded boxes for open ground.

struct Tunnel {
  std::vector<Point2> points;
  std::vector<double> half_width;  // per point
  double ceiling_m = 3.2;          // free height at the middle, before the arch and roughness
};

struct OpenArea {  // a rounded box of open ground
  double x0, y0, x1, y1, corner;
};

// A steep mound in the floor (rubble, rocks) or a column (trees): height * profile(r / radius).
struct Bump {
  double x, y, radius, height;
  double sharpness;  // exponent of the cone profile (1 = straight cone)
  bool column;       // flat-topped column with steep sides
};

// A raised stretch of a tunnel floor: a step up, a plateau, a step down.
struct Platform {
  Point2 centre;
  Point2 along;  // unit, along the tunnel
  double half_length, half_width, rise;
};

struct Segment {
  Point2 a, b;
  double ha, hb;  // half widths
  int tunnel;
};

inline double segment_sdf(const Segment& s, double x, double y) {
  const double dx = s.b.x - s.a.x;
  const double dy = s.b.y - s.a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((x - s.a.x) * dx + (y - s.a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double px = s.a.x + t * dx - x;
  const double py = s.a.y + t * dy - y;
  return std::sqrt(px * px + py * py) - (s.ha + t * (s.hb - s.ha));
}

inline double box_sdf(const OpenArea& o, double x, double y) {
  const double cx = 0.5 * (o.x0 + o.x1);
  const double cy = 0.5 * (o.y0 + o.y1);
  const double hx = 0.5 * (o.x1 - o.x0) - o.corner;
  const double hy = 0.5 * (o.y1 - o.y0) - o.corner;
  const double qx = std::abs(x - cx) - hx;
  const double qy = std::abs(y - cy) - hy;
  const double ox = std::max(qx, 0.0);
  const double oy = std::max(qy, 0.0);
  return std::sqrt(ox * ox + oy * oy) + std::min(std::max(qx, qy), 0.0) - o.corner;
}

// Buckets of segments, so a vertex looks only at the few segments near it.
class FootprintField {
 public:
  FootprintField(const std::vector<Tunnel>& tunnels, std::vector<OpenArea> open, double reach)
      : open_(std::move(open)) {
    for (std::size_t t = 0; t < tunnels.size(); ++t) {
      const Tunnel& tn = tunnels[t];
      for (std::size_t k = 0; k + 1 < tn.points.size(); ++k) {
        segments_.push_back({tn.points[k], tn.points[k + 1], tn.half_width[k], tn.half_width[k + 1],
                             static_cast<int>(t)});
      }
      if (tn.points.size() == 1) {
        segments_.push_back(
            {tn.points[0], tn.points[0], tn.half_width[0], tn.half_width[0], static_cast<int>(t)});
      }
    }
    double x0 = std::numeric_limits<double>::infinity();
    double y0 = x0;
    double x1 = -x0;
    double y1 = -x0;
    for (const Segment& s : segments_) {
      const double r = std::max(s.ha, s.hb) + reach;
      x0 = std::min({x0, s.a.x - r, s.b.x - r});
      y0 = std::min({y0, s.a.y - r, s.b.y - r});
      x1 = std::max({x1, s.a.x + r, s.b.x + r});
      y1 = std::max({y1, s.a.y + r, s.b.y + r});
    }
    if (segments_.empty()) x0 = y0 = x1 = y1 = 0.0;
    bx0_ = x0;
    by0_ = y0;
    nbx_ = static_cast<std::int64_t>((x1 - x0) / kBucket) + 1;
    nby_ = static_cast<std::int64_t>((y1 - y0) / kBucket) + 1;
    buckets_.assign(static_cast<std::size_t>(nbx_ * nby_), {});
    for (std::size_t k = 0; k < segments_.size(); ++k) {
      const Segment& s = segments_[k];
      const double r = std::max(s.ha, s.hb) + reach;
      const auto i0 = bucket_x(std::min(s.a.x, s.b.x) - r);
      const auto i1 = bucket_x(std::max(s.a.x, s.b.x) + r);
      const auto j0 = bucket_y(std::min(s.a.y, s.b.y) - r);
      const auto j1 = bucket_y(std::max(s.a.y, s.b.y) + r);
      for (auto i = i0; i <= i1; ++i) {
        for (auto j = j0; j <= j1; ++j) {
          buckets_[static_cast<std::size_t>(i * nby_ + j)].push_back(static_cast<int>(k));
        }
      }
    }
  }

  // Signed distance to the footprint's boundary (negative inside); +inf far from everything.
  double sdf(double x, double y) const {
    double d = std::numeric_limits<double>::infinity();
    for (const OpenArea& o : open_) d = std::min(d, box_sdf(o, x, y));
    if (segments_.empty()) return d;
    const auto i = static_cast<std::int64_t>(std::floor((x - bx0_) / kBucket));
    const auto j = static_cast<std::int64_t>(std::floor((y - by0_) / kBucket));
    if (i < 0 || j < 0 || i >= nbx_ || j >= nby_) return d;
    for (const int k : buckets_[static_cast<std::size_t>(i * nby_ + j)]) {
      d = std::min(d, segment_sdf(segments_[static_cast<std::size_t>(k)], x, y));
    }
    return d;
  }

  const std::vector<Segment>& segments() const { return segments_; }

 private:
  static constexpr double kBucket = 8.0;
  std::int64_t bucket_x(double x) const {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>((x - bx0_) / kBucket), 0, nbx_ - 1);
  }
  std::int64_t bucket_y(double y) const {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>((y - by0_) / kBucket), 0, nby_ - 1);
  }

  std::vector<Segment> segments_;
  std::vector<OpenArea> open_;
  std::vector<std::vector<int>> buckets_;
  double bx0_ = 0.0;
  double by0_ = 0.0;
  std::int64_t nbx_ = 0;
  std::int64_t nby_ = 0;
};

}  // namespace burrow::sim::procedural
