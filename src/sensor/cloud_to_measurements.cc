#include "burrow/sensor/cloud_to_measurements.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <sstream>

#include "burrow/map/cpu_dispatch.h"

namespace burrow::sensor {
namespace {

constexpr std::int32_t kNoSlot = -1;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Heights are stored as float; a point beyond that is outside the map like one beyond the index
// range (only a pose millions of kilometres up gets there).
constexpr double kMaxHeight = std::numeric_limits<float>::max();

bool is_gap(double v) {
  return !std::isnan(v) && v >= 0.0;
}

// See measure_dense.
constexpr std::size_t kWalkCellsPerTouchedCell = 32;

// Test (d) takes kLanes columns side by side, a vector lane each (free_space_lane_verdicts), when
// they hold at most kMaxLaneBeams rays: its work per ray grows with the column's rays, and longer
// columns take free_space_columns' binary search. An organised scan whose firings are that short
// takes the test in the binning's first pass (for_each_point_in_lanes), any other cloud before
// it (mark_over_free_space).
constexpr std::size_t kLanes = 8;
constexpr std::uint32_t kMaxLaneBeams = 128;

// The least v >= 0 whose square root (rounded, as std::sqrt has it) is at least m, and the
// greatest whose square root is at most m: sqrt is monotonic, so sqrt(v) >= m exactly when
// v >= sqrt_at_least(m), and sqrt(v) <= m exactly when v <= sqrt_at_most(m). m * m is within a
// few ulps of either; the loops walk the last steps.
double sqrt_at_least(double m) {
  double v = m * m;
  while (v > 0.0 && std::sqrt(v) >= m) v = std::nextafter(v, -kInf);
  while (!(std::sqrt(v) >= m)) v = std::nextafter(v, kInf);
  return v;
}
double sqrt_at_most(double m) {
  double v = m * m;
  while (!(std::sqrt(v) <= m)) v = std::nextafter(v, -kInf);
  while (std::sqrt(std::nextafter(v, kInf)) <= m) v = std::nextafter(v, kInf);
  return v;
}

}  // namespace

std::optional<std::string> SurfaceFilterConfig::validation_error() const {
  std::ostringstream s;
  if (!std::isfinite(sensor_height_m)) {
    s << "surface filter: sensor_height_m must be finite, got " << sensor_height_m;
    return s.str();
  }
  if (!is_gap(clearance_m)) {
    s << "surface filter: clearance_m must be >= 0 (or +inf to disable), got " << clearance_m;
    return s.str();
  }
  if (!is_gap(effective_cell_gap_m())) {
    s << "surface filter: cell_gap_m must be >= 0 (or +inf to disable), got "
      << effective_cell_gap_m();
    return s.str();
  }
  if (!is_gap(effective_map_gap_m())) {
    s << "surface filter: map_gap_m must be >= 0 (or +inf to disable), got "
      << effective_map_gap_m();
    return s.str();
  }
  if (free_space_below) {
    // A column index and a point index each fit 32 bits; more columns than that mean nothing.
    if (!(free_space_below->azimuth_columns >= 1 &&
          free_space_below->azimuth_columns <= (1 << 24))) {
      s << "surface filter: free_space_below.azimuth_columns must lie in [1, 2^24], got "
        << free_space_below->azimuth_columns;
      return s.str();
    }
    if (!is_gap(free_space_below->gap_m)) {
      s << "surface filter: free_space_below.gap_m must be >= 0, got " << free_space_below->gap_m;
      return s.str();
    }
    if (!is_gap(free_space_below->reach_margin_m)) {
      s << "surface filter: free_space_below.reach_margin_m must be >= 0, got "
        << free_space_below->reach_margin_m;
      return s.str();
    }
  }
  return std::nullopt;
}

HeightMeasurementBuilder::HeightMeasurementBuilder(map::MapGeometry geometry, NoiseModel noise,
                                                   SurfaceFilterConfig filter,
                                                   std::int64_t max_scratch_cells,
                                                   std::size_t streaming_points)
    : geometry_(geometry),
      noise_(noise),
      filter_(filter),
      cell_gap_m_(filter.effective_cell_gap_m()),
      map_gap_m_(filter.effective_map_gap_m()),
      max_scratch_cells_(max_scratch_cells),
      streaming_points_(streaming_points) {
  if (auto e = noise_.validation_error()) {
    throw std::invalid_argument("HeightMeasurementBuilder: " + *e);
  }
  if (auto e = filter_.validation_error()) {
    throw std::invalid_argument("HeightMeasurementBuilder: " + *e);
  }
  if (max_scratch_cells_ < 0) {
    throw std::invalid_argument("HeightMeasurementBuilder: max_scratch_cells must be >= 0");
  }
  ray_min_sq_ = sqrt_at_least(noise_.min_range_m());
  ray_max_sq_ = sqrt_at_most(noise_.max_range_m());
}

const MeasurementBatch& HeightMeasurementBuilder::build(PointSpan cloud, const Pose& pose,
                                                        MapHeightLookup map_height,
                                                        ScanLayout layout) {
  if (auto e = pose_error(pose)) throw std::invalid_argument("HeightMeasurementBuilder: " + *e);
  if (layout.organised() && cloud.size() % layout.beams != 0) {
    throw std::invalid_argument("HeightMeasurementBuilder: an organised scan of " +
                                std::to_string(layout.beams) + " beams a firing cannot hold " +
                                std::to_string(cloud.size()) + " points");
  }
  batch_.measurements.clear();
  batch_.stats = {};
  batch_.stats.points_in = cloud.size();
  // Without a finite map gap, test (c) can never drop a point: skip the lookups.
  if (!(map_gap_m_ < kInf)) map_height = {};
  layout_ = layout;
  lanes_pending_ = false;
  if (filter_.free_space_below) {
    if (cloud.size() > std::numeric_limits<std::uint32_t>::max()) {
      throw std::invalid_argument(
          "HeightMeasurementBuilder: free_space_below takes at most 2^32 - 1 points a cloud");
    }
    if (layout.organised() && layout.beams <= kMaxLaneBeams) {
      // The first pass over the points takes the test (for_each_point_in_lanes).
      over_free_space_.assign(cloud.size(), 0);
      lanes_pending_ = true;
    } else {
      mark_over_free_space(cloud, layout);
    }
  } else {
    over_free_space_.clear();
  }

  if (cloud.size() > streaming_points_ && measure_streaming(cloud, pose, map_height)) {
    batch_.stats.cells_measured = batch_.measurements.size();
    return batch_;
  }
  if (measure_around_sensor(cloud, pose, map_height)) {
    batch_.stats.cells_measured = batch_.measurements.size();
    return batch_;
  }
  bin_points(cloud, pose);
  if (!binned_.empty()) {
    // Rows and columns are each below 2^32, their product may not fit in 64 bits: divide.
    const std::int64_t rows = max_i_ - min_i_ + 1;
    const std::int64_t cols = max_j_ - min_j_ + 1;
    if (rows <= max_scratch_cells_ / cols) {
      measure_dense(map_height);
    } else {
      measure_sorted(map_height);
    }
  }
  batch_.stats.cells_measured = batch_.measurements.size();
  return batch_;
}

// One point p (sensor frame) at a time, the tests are:
//   range_sq = |p|^2; dropped unless min_range^2 <= range_sq <= max_range^2 (a non-finite
//     coordinate makes range_sq NaN or +inf, which fails too: the maximum range is finite);
//   q = R p + t (map frame); dropped if q.z > clearance_z;
//   (i, j) = MapGeometry::try_index_of(q.x, q.y); dropped if there is none or |q.z| > kMaxHeight.
// test_point_batch does them for a batch of points, from their coordinates apart (xs, ys, ps: the
// caller takes them from the cloud in the order it likes), with selects instead of branches and
// every parameter in a local (restrict pointers and no loads through `tests` in the loop: otherwise
// the vectoriser has to prove that the stores alias nothing, and gives up).
namespace {

BURROW_ROW_KERNEL
void test_point_batch(std::size_t n, const float* __restrict xs, const float* __restrict ys,
                      const float* __restrict ps, const double* __restrict r,
                      const double* __restrict t, double min_range_sq, double max_range_sq,
                      double clearance_z, double res, std::int32_t* __restrict verdict,
                      std::int32_t* __restrict ci, std::int32_t* __restrict cj,
                      double* __restrict zs, float* __restrict rs) {
  // MapGeometry::try_index_of's range: floor(q) is an int32 exactly when q is in [lo, hi).
  constexpr double lo = -2147483648.0;
  constexpr double hi = 2147483648.0;
  constexpr std::int32_t kOutOfRange = 1, kAboveClearance = 2, kOutsideMap = 3;  // PointVerdict
  const double r0 = r[0], r1 = r[1], r2 = r[2], r3 = r[3], r4 = r[4], r5 = r[5], r6 = r[6],
               r7 = r[7], r8 = r[8], t0 = t[0], t1 = t[1], t2 = t[2];
  for (std::size_t k = 0; k < n; ++k) {
    const double px = xs[k];
    const double py = ys[k];
    const double pz = ps[k];
    const double range_sq = px * px + py * py + pz * pz;
    const double qx = r0 * px + r1 * py + r2 * pz + t0;
    const double qy = r3 * px + r4 * py + r5 * pz + t1;
    // The order of the sums is the one Eigen's R * p + t took (it summed the third row's
    // products from the right), so the maps keep their bits.
    const double qz = (r6 * px + (r7 * py + r8 * pz)) + t2;
    const double qi = qx / res;
    const double qj = qy / res;
    // Bitwise, and the verdict as arithmetic on 0/1 flags: a branch stops the vectoriser.
    const int in_range = (range_sq >= min_range_sq) & (range_sq <= max_range_sq);
    const int above = qz > clearance_z;
    const int in_map =
        (qi >= lo) & (qi < hi) & (qj >= lo) & (qj < hi) & (std::abs(qz) <= kMaxHeight);
    // The first test failed: range, else clearance, else map, else none (0).
    verdict[k] = (1 - in_range) * kOutOfRange +
                 in_range * (above * kAboveClearance + (1 - above) * (1 - in_map) * kOutsideMap);
    // MapGeometry::floor_in_range, in 32 bits (a q in [lo, hi) truncates to an int32). Clamped
    // first, as converting a value out of range is undefined: std::max(lo, NaN) is lo, and a q
    // in [lo, hi) has the floor of its clamped value.
    const double si = std::min(hi - 1.0, std::max(lo, qi));
    const double sj = std::min(hi - 1.0, std::max(lo, qj));
    const auto ti = static_cast<std::int32_t>(si);
    const auto tj = static_cast<std::int32_t>(sj);
    ci[k] = ti - static_cast<std::int32_t>(static_cast<double>(ti) > si);
    cj[k] = tj - static_cast<std::int32_t>(static_cast<double>(tj) > sj);
    zs[k] = qz;
    rs[k] = static_cast<float>(range_sq);
  }
}

}  // namespace

void HeightMeasurementBuilder::test_points(const Eigen::Vector3f* points, std::size_t n,
                                           const PointTests& tests) {
  static_assert(static_cast<int>(PointVerdict::kPass) == 0 &&
                static_cast<int>(PointVerdict::kOutOfRange) == 1 &&
                static_cast<int>(PointVerdict::kAboveClearance) == 2 &&
                static_cast<int>(PointVerdict::kOutsideMap) == 3);
  // The coordinates apart first: the vectoriser takes no 12-byte stride into doubles.
  for (std::size_t k = 0; k < n; ++k) {
    x_[k] = points[k].x();
    y_[k] = points[k].y();
    pz_[k] = points[k].z();
  }
  test_point_batch(n, x_.data(), y_.data(), pz_.data(), tests.r, tests.t, tests.min_range_sq,
                   tests.max_range_sq, tests.clearance_z, geometry_.resolution(), verdict_.data(),
                   cell_i_.data(), cell_j_.data(), z_.data(), range_sq_.data());
}

// Test (d) as defined in FreeSpaceBelowTest: for a point e of column c,
//   min_slope = min { ray.slope : ray of column c, double(ray.reach) > double(e.reach) + margin },
// and e is dropped when e.reach * (e.slope - min_slope) > gap. In the sensor frame, so the pose
// plays no part. The column is floor(atan2(y, x) * columns / 2 pi + 0.5) mod columns, and reach
// and slope are rounded to float, as the definition's verdicts (and so the maps) depend on them.
namespace {

constexpr float kInfF = std::numeric_limits<float>::infinity();
constexpr std::int32_t kRay = 1, kCandidate = 2, kColumnUnsure = 4;

// atan2(y, x) within 1e-6 rad for finite float (x, y) != (0, 0), in float arithmetic from a
// series instead of libm's atan2 (a call per point, which the vectoriser cannot take): the
// octant reduces the ratio to [0, 1], atan(a) = pi/4 + atan((a - 1) / (a + 1)) to
// |t| <= tan(pi/8), where the Taylor series up to t^15 is within 0.4143^17 / 17 < 2e-8; the
// float roundings of the ratio, the series and the octant's pi/4, pi/2 and pi add less than 1e-6.
// Every point whose column this could misplace (its angle within kUnsureRad of a column
// boundary) is flagged, and its column computed with atan2 as the definition has it
// (HeightMeasurementBuilder.FreeSpaceColumnsAtTheirBoundariesAreTheDefinition).
inline float series_atan2(float y, float x) {
  constexpr float kPi = std::numbers::pi_v<float>;
  constexpr float kTanPi8 = 0.41421356f;
  const float ax = std::abs(x);
  const float ay = std::abs(y);
  const float mx = std::max(ax, ay);
  const float mn = std::min(ax, ay);
  const float a = mn / mx;
  const bool big = a > kTanPi8;
  const float t = big ? (a - 1.0f) / (a + 1.0f) : a;
  const float t2 = t * t;
  float p = -1.0f / 15.0f;
  p = p * t2 + 1.0f / 13.0f;
  p = p * t2 - 1.0f / 11.0f;
  p = p * t2 + 1.0f / 9.0f;
  p = p * t2 - 1.0f / 7.0f;
  p = p * t2 + 1.0f / 5.0f;
  p = p * t2 - 1.0f / 3.0f;
  float angle = t + t * t2 * p;
  angle = big ? angle + 0.25f * kPi : angle;
  angle = ay > ax ? 0.5f * kPi - angle : angle;
  angle = x < 0.0f ? kPi - angle : angle;
  return y < 0.0f ? -angle : angle;
}

// The column of the definition, from libm's atan2.
std::int32_t exact_column(double x, double y, double per_rad, std::int64_t columns) {
  std::int64_t c = static_cast<std::int64_t>(std::floor(std::atan2(y, x) * per_rad + 0.5));
  c %= columns;
  if (c < 0) c += columns;
  return static_cast<std::int32_t>(c);
}

// series_atan2's error bound (1e-6 rad), four times over.
constexpr double kUnsureRad = 4e-6;

// Test (d)'s rays for a batch of points, in loops without branches (so they vectorise):
// flags[k] has kRay for a point with finite coordinates at least min_range out and off the
// sensor's vertical axis, kCandidate for one of those within max_range, kColumnUnsure where
// column[k] may be off by one; reach[k] and slope[k] as the definition has them. The ranges are
// tested as squares against ray_min_sq and ray_max_sq (sqrt_at_least, sqrt_at_most: the same
// test), so only a ray beyond the maximum range, whose reach is cut back to it, takes the square
// root of its range.
// The horizontal reach of a ray beyond the maximum range: where it ends, cut at that range.
inline float reach_at_max_range(double x, double y, double z, double max_range) {
  const double h = std::sqrt(x * x + y * y);
  return static_cast<float>(h * (max_range / std::sqrt(h * h + z * z)));
}

BURROW_ROW_KERNEL
void free_space_ray_batch(const Eigen::Vector3f* __restrict points, std::size_t n,
                          double ray_min_sq, double ray_max_sq, double max_range, double per_rad,
                          std::int32_t columns, float* __restrict xs, float* __restrict ys,
                          float* __restrict zs, std::int32_t* __restrict flags,
                          std::int32_t* __restrict column, float* __restrict reach,
                          float* __restrict slope) {
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  const double unsure = kUnsureRad * per_rad;
  for (std::size_t k = 0; k < n; ++k) {
    xs[k] = points[k].x();
    ys[k] = points[k].y();
    zs[k] = points[k].z();
  }
  std::int32_t far = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double x = xs[k];
    const double y = ys[k];
    const double z = zs[k];
    const int finite = static_cast<int>(std::abs(x) <= kFloatMax) &
                       static_cast<int>(std::abs(y) <= kFloatMax) &
                       static_cast<int>(std::abs(z) <= kFloatMax);
    const double h = std::sqrt(x * x + y * y);
    const double r_sq = h * h + z * z;
    const int ray = finite & static_cast<int>(r_sq >= ray_min_sq) & static_cast<int>(h > 0.0);
    const int candidate = r_sq <= ray_max_sq;
    far += ray & (1 - candidate);
    reach[k] = static_cast<float>(h);
    slope[k] = static_cast<float>(z / h);
    // floor(u) mod columns, u clamped first (a NaN or huge u converts to no int32 defined):
    // std::max(lo, NaN) is lo.
    const double angle = series_atan2(ys[k], xs[k]);
    const double u = std::min(1e9, std::max(-1e9, angle * per_rad + 0.5));
    const auto tu = static_cast<std::int32_t>(u);
    const std::int32_t f = tu - static_cast<std::int32_t>(static_cast<double>(tu) > u);
    const double frac = u - static_cast<double>(f);
    const int near_boundary = (frac < unsure) | (frac > 1.0 - unsure);
    std::int32_t c = f + (f < 0 ? columns : 0);
    c -= c >= columns ? columns : 0;
    column[k] = c;
    flags[k] = ray * (kRay + candidate * kCandidate + near_boundary * kColumnUnsure);
  }
  if (far > 0) {
    for (std::size_t k = 0; k < n; ++k) {
      if ((flags[k] & (kRay | kCandidate)) != kRay) continue;
      reach[k] = reach_at_max_range(xs[k], ys[k], zs[k], max_range);
    }
  }
}

// The verdicts of test (d) for every column, the rays in column order (column c's are
// [start[c], start[c + 1])). A candidate that even the column's least slope of all would not
// pass more than the gap below cannot be dropped (the least slope of the rays reaching farther
// is no lower); the others, `hopeful`, get least[i], the least slope of the rays that reach
// farther than their limit, taken ray by ray over all of them at once: the inner loop is a select
// per candidate, which vectorises (a min reduction per candidate would not without -ffast-math).
// The order in which the rays come cannot change the least value, and a least of -0 where
// another order gives +0 changes no verdict: reach * (slope -/+ 0) > gap either way. The
// comparison double(ray.reach) > L = reach + margin is done in floats: with F the largest float
// not above L (L >= 0), a float reach exceeds L exactly when it exceeds F. bound, least and
// hopeful hold up to the widest column's rays.
BURROW_ROW_KERNEL
void free_space_columns(const std::uint32_t* __restrict start, std::int32_t columns,
                        const float* __restrict reach, const float* __restrict slope,
                        const std::uint32_t* __restrict point, double gap, double margin,
                        float* __restrict bound, float* __restrict least,
                        std::uint32_t* __restrict hopeful, std::uint8_t* __restrict over) {
  for (std::int32_t c = 0; c < columns; ++c) {
    const std::uint32_t first = start[c];
    const std::uint32_t m = start[c + 1] - first;
    if (m < 2) continue;
    const float* __restrict r = reach + first;
    const float* __restrict s = slope + first;
    const std::uint32_t* __restrict p = point + first;
    float lowest = s[0];
    for (std::uint32_t i = 1; i < m; ++i) lowest = s[i] < lowest ? s[i] : lowest;
    std::uint32_t h = 0;
    for (std::uint32_t i = 0; i < m; ++i) {
      if ((p[i] & 0x80000000u) == 0) continue;
      const double ri = static_cast<double>(r[i]);
      if (!(ri * (static_cast<double>(s[i]) - static_cast<double>(lowest)) > gap)) continue;
      const double limit = ri + margin;
      const auto f = static_cast<float>(limit);
      // One float down where the conversion rounded up: the bits of a float >= 0 (or +inf,
      // whose predecessor is the largest float) count in its order.
      const std::uint32_t bits = std::bit_cast<std::uint32_t>(f) -
                                 static_cast<std::uint32_t>(static_cast<double>(f) > limit);
      bound[h] = std::bit_cast<float>(bits);
      hopeful[h] = i;
      ++h;
    }
    if (h == 0) continue;
    // A firing's beams in order of elevation (the order most drivers and the simulated lidar
    // deliver them; the counting order keeps it): its rays' slopes are sorted, and the first ray
    // in rising slope that reaches farther than the limit has the least slope. That ray is the
    // first whose running maximum of reach (in rising slope) exceeds the limit: a binary search
    // in that maximum, which only rises.
    int order = 0;  // 1: rising, -1: falling, 0: neither
    {
      int rising = 1, falling = 1;
      for (std::uint32_t j = 1; j < m; ++j) {
        rising &= s[j - 1] <= s[j];
        falling &= s[j - 1] >= s[j];
      }
      order = rising != 0 ? 1 : falling != 0 ? -1 : 0;
    }
    if (order != 0) {
      // least[] holds the running maximum of reach, in rising slope.
      float running = -kInfF;
      for (std::uint32_t t = 0; t < m; ++t) {
        const float rt = r[order > 0 ? t : m - 1 - t];
        running = rt > running ? rt : running;
        least[t] = running;
      }
      for (std::uint32_t k = 0; k < h; ++k) {
        // The first t with least[t] > bound, by halving without branches (a branch per step is
        // a misprediction per step here): [lo, lo + len) holds it, or it is m.
        const float b = bound[k];
        std::uint32_t lo = 0;
        std::uint32_t len = m;
        while (len > 1) {
          const std::uint32_t half = len / 2;
          lo = least[lo + half - 1] > b ? lo : lo + half;
          len -= half;
        }
        const std::uint32_t t = least[lo] > b ? lo : m;
        if (t == m) continue;
        const std::uint32_t j = order > 0 ? t : m - 1 - t;
        const std::uint32_t i = hopeful[k];
        const double below =
            static_cast<double>(r[i]) * (static_cast<double>(s[i]) - static_cast<double>(s[j]));
        if (below > gap) over[p[i] & 0x7fffffffu] = 1;
      }
      continue;
    }
    for (std::uint32_t k = 0; k < h; ++k) least[k] = kInfF;
    for (std::uint32_t j = 0; j < m; ++j) {
      const float rj = r[j];
      const float sj = s[j];
      for (std::uint32_t i = 0; i < h; ++i) {
        const int lower = static_cast<int>(rj > bound[i]) & static_cast<int>(sj < least[i]);
        least[i] = lower != 0 ? sj : least[i];
      }
    }
    for (std::uint32_t k = 0; k < h; ++k) {
      if (!(least[k] < kInfF)) continue;
      const std::uint32_t i = hopeful[k];
      // How far below the point the lowest of those rays passes, at the point's distance.
      const double below =
          static_cast<double>(r[i]) * (static_cast<double>(s[i]) - static_cast<double>(least[k]));
      if (below > gap) over[p[i] & 0x7fffffffu] = 1;
    }
  }
}

// Test (d) in lanes: kLanes columns of up to m rays side by side, one column a lane (a firing of
// an organised scan, or an azimuth column in counting order), in rows of a ray each (element
// t * kLanes + l is ray t of lane l's column; a lane's rows past its rays hold no ray), so that
// every step is a vector operation over the lanes: GCC's and clang's vector types, which compile
// to AVX2 in the x86-64-v3 copy, to SSE2 in the baseline and to NEON on arm64, each lane in IEEE
// arithmetic as a scalar would be, so every copy gives the same bits. Per lane:
// - the rays as the definition has them; sqrt(h^2 + z^2) against the ranges is the same test as
//   h^2 + z^2 against ray_min_sq and ray_max_sq (sqrt_at_least, sqrt_at_most), so only a ray
//   beyond the maximum range, whose reach is cut back to it, needs the range itself;
// - the order of the rays' slopes: a firing's beams come in order of elevation from the
//   simulated lidar and most drivers, rising or falling (then the rows are taken upside down);
// - in a firing whose slopes rise, the least slope of the rays reaching farther than a
//   candidate's bound is the slope of the first ray whose running maximum of reach exceeds it:
//   a select per row below the candidate's (a ray above it has no lower slope, so cannot pass
//   below it). In any other order, the least slope of those rays, a select per row.
// Only candidates whose `tested` is 0 get a verdict (in an organised scan: those that passed the
// per-point tests, whose verdicts it holds), and rows without one are left out. over[] gets -1
// (all bits) for a point the test drops, 0 otherwise.
using F32x8 = float __attribute__((vector_size(32)));
using I32x8 = std::int32_t __attribute__((vector_size(32)));
using F32x4 = float __attribute__((vector_size(16)));
using I32x4 = std::int32_t __attribute__((vector_size(16)));
using F64x4 = double __attribute__((vector_size(32)));
static_assert(kLanes == 8, "the lanes are an 8-float vector");
// Unaligned, aliasing views of the rows (the element arrays), for plain loads and stores: no
// function takes or returns a vector, whose passing would differ between the two x86-64 copies.
using F32x8u = float __attribute__((vector_size(32), aligned(4), __may_alias__));
using I32x8u = std::int32_t __attribute__((vector_size(32), aligned(4), __may_alias__));
#define BURROW_ROW_F(p) (*reinterpret_cast<const F32x8u*>(p))
#define BURROW_ROW_I(p) (*reinterpret_cast<const I32x8u*>(p))
#define BURROW_SELECT(m, a, b) ((F32x8)(((m) & (I32x8)(a)) | (~(m) & (I32x8)(b))))
#define BURROW_LOW_HALF(v) \
  __builtin_convertvector(__builtin_shufflevector((v), (v), 0, 1, 2, 3), F64x4)
#define BURROW_HIGH_HALF(v) \
  __builtin_convertvector(__builtin_shufflevector((v), (v), 4, 5, 6, 7), F64x4)
#define BURROW_JOIN(lo, hi)                                     \
  __builtin_shufflevector(__builtin_convertvector((lo), I32x4), \
                          __builtin_convertvector((hi), I32x4), 0, 1, 2, 3, 4, 5, 6, 7)

// free_space_lane_rays: the rays of the rows (flags 0: no ray, 1: a ray beyond the maximum
// range, 2: a candidate; the reach of no ray -inf). free_space_lane_verdicts: the verdicts from
// them.
BURROW_ROW_KERNEL
void free_space_lane_rays(std::uint32_t m, const float* __restrict xs, const float* __restrict ys,
                          const float* __restrict zs, double ray_min_sq, double ray_max_sq,
                          double max_range, std::int32_t* __restrict flags, float* __restrict reach,
                          float* __restrict slope) {
  constexpr float kFloatMax = std::numeric_limits<float>::max();
  const std::size_t n = std::size_t{m} * kLanes;
  // Element by element (the vectoriser takes this loop).
  std::int32_t far = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const int finite = static_cast<int>(std::abs(xs[k]) <= kFloatMax) &
                       static_cast<int>(std::abs(ys[k]) <= kFloatMax) &
                       static_cast<int>(std::abs(zs[k]) <= kFloatMax);
    const double x = xs[k];
    const double y = ys[k];
    const double z = zs[k];
    const double h_sq = x * x + y * y;
    const double h = std::sqrt(h_sq);
    const double r_sq = h * h + z * z;
    const int ray = finite & static_cast<int>(r_sq >= ray_min_sq) & static_cast<int>(h_sq > 0.0);
    const int candidate = ray & static_cast<int>(r_sq <= ray_max_sq);
    reach[k] = ray != 0 ? static_cast<float>(h) : -kInfF;
    slope[k] = static_cast<float>(z / h);
    flags[k] = ray + candidate;
    far += ray - candidate;
  }
  if (far > 0) {
    for (std::size_t k = 0; k < n; ++k) {
      if (flags[k] != 1) continue;
      reach[k] = reach_at_max_range(xs[k], ys[k], zs[k], max_range);
    }
  }
}

BURROW_ROW_KERNEL
void free_space_lane_verdicts(std::uint32_t m, const std::int32_t* __restrict tested, double gap,
                              double margin, std::int32_t* __restrict flags,
                              float* __restrict reach, float* __restrict slope,
                              float* __restrict running, float* __restrict bound,
                              std::int32_t* __restrict over) {
  const F32x8 inf = F32x8{} + kInfF;
  const I32x8 zero = I32x8{};
  // The order of each lane's rays (those that are none do not count).
  int order = 0;  // 1: every lane rising, -1: every lane falling, 0: otherwise
  {
    F32x8 last_up = -inf;
    F32x8 last_down = inf;
    I32x8 rising = zero - 1;
    I32x8 falling = zero - 1;
    for (std::uint32_t t = 0; t < m; ++t) {
      const F32x8 s = BURROW_ROW_F(slope + t * kLanes);
      const I32x8 ray = BURROW_ROW_I(flags + t * kLanes) != zero;
      rising &= ~ray | (last_up <= s);
      falling &= ~ray | (last_down >= s);
      last_up = BURROW_SELECT(ray, s, last_up);
      last_down = BURROW_SELECT(ray, s, last_down);
    }
    std::int32_t all_rising = -1;
    std::int32_t all_falling = -1;
    for (std::size_t l = 0; l < kLanes; ++l) {
      all_rising &= rising[l];
      all_falling &= falling[l];
    }
    order = all_rising != 0 ? 1 : all_falling != 0 ? -1 : 0;
  }
  // Falling: the rows upside down, so that they rise (and back at the end).
  const auto flip = [&] {
    for (std::uint32_t t = 0; t < m / 2; ++t) {
      const std::size_t a = t * kLanes;
      const std::size_t b = (m - 1 - t) * kLanes;
      for (std::size_t l = 0; l < kLanes; ++l) {
        std::swap(reach[a + l], reach[b + l]);
        std::swap(slope[a + l], slope[b + l]);
        std::swap(flags[a + l], flags[b + l]);
        std::swap(over[a + l], over[b + l]);
      }
    }
  };
  if (order < 0) {
    for (std::uint32_t t = 0; t < m; ++t) {
      for (std::size_t l = 0; l < kLanes; ++l) over[t * kLanes + l] = tested[t * kLanes + l];
    }
    flip();
  }
  // The running maximum of reach, and each candidate's bound: the largest float not above
  // reach + margin, as a float reach exceeds reach + margin exactly when it exceeds that float
  // (free_space_columns). +inf for the points whose verdict is not needed. While falling, over[]
  // holds `tested` in the flipped order.
  const std::int32_t* need_pass = order < 0 ? over : tested;
  const F64x4 margin4 = F64x4{} + margin;
  const F64x4 gap4 = F64x4{} + gap;
  {
    F32x8 run = -inf;
    for (std::uint32_t t = 0; t < m; ++t) {
      const F32x8 r = BURROW_ROW_F(reach + t * kLanes);
      run = BURROW_SELECT(r > run, r, run);
      *reinterpret_cast<F32x8u*>(running + t * kLanes) = run;
      const F64x4 lo = BURROW_LOW_HALF(r) + margin4;
      const F64x4 hi = BURROW_HIGH_HALF(r) + margin4;
      const F32x4 lo_f = __builtin_convertvector(lo, F32x4);
      const F32x4 hi_f = __builtin_convertvector(hi, F32x4);
      const F32x8 f = __builtin_shufflevector(lo_f, hi_f, 0, 1, 2, 3, 4, 5, 6, 7);
      // -1 where the conversion rounded up: one float down.
      const I32x8 up = BURROW_JOIN(__builtin_convertvector(lo_f, F64x4) > lo,
                                   __builtin_convertvector(hi_f, F64x4) > hi);
      const I32x8 need = (BURROW_ROW_I(flags + t * kLanes) == zero + 2) &
                         (BURROW_ROW_I(need_pass + t * kLanes) == zero);
      *reinterpret_cast<F32x8u*>(bound + t * kLanes) =
          BURROW_SELECT(need, (F32x8)((I32x8)f + up), inf);
    }
  }
  for (std::uint32_t i = 0; i < m; ++i) {
    const F32x8 b = BURROW_ROW_F(bound + i * kLanes);
    I32x8u* out = reinterpret_cast<I32x8u*>(over + i * kLanes);
    std::uint64_t any_bits[4];
    const I32x8 needed = b != inf;
    std::memcpy(any_bits, &needed, sizeof any_bits);
    if ((any_bits[0] | any_bits[1] | any_bits[2] | any_bits[3]) == 0) {
      *out = zero;
      continue;
    }
    F32x8 least = inf;
    if (order != 0) {
      for (std::uint32_t t = i; t-- > 0;) {
        least = BURROW_SELECT(BURROW_ROW_F(running + t * kLanes) > b,
                              BURROW_ROW_F(slope + t * kLanes), least);
      }
    } else {
      for (std::uint32_t t = 0; t < m; ++t) {
        const F32x8 s = BURROW_ROW_F(slope + t * kLanes);
        least = BURROW_SELECT((BURROW_ROW_F(reach + t * kLanes) > b) & (s < least), s, least);
      }
    }
    // How far below the point the lowest of those rays passes, at the point's distance.
    const F32x8 r = BURROW_ROW_F(reach + i * kLanes);
    const F32x8 s = BURROW_ROW_F(slope + i * kLanes);
    *out =
        BURROW_JOIN(BURROW_LOW_HALF(r) * (BURROW_LOW_HALF(s) - BURROW_LOW_HALF(least)) > gap4,
                    BURROW_HIGH_HALF(r) * (BURROW_HIGH_HALF(s) - BURROW_HIGH_HALF(least)) > gap4);
  }
  if (order < 0) flip();
}

#undef BURROW_ROW_F
#undef BURROW_ROW_I
#undef BURROW_SELECT
#undef BURROW_LOW_HALF
#undef BURROW_HIGH_HALF
#undef BURROW_JOIN

}  // namespace

// Test (d) without atan2 or sorting: the rays of a batch at a time (free_space_ray_batch), in
// counting order by column, then each column's candidates against its rays, kLanes columns at
// a time (free_space_lane_verdicts) or, in a longer column, by free_space_columns. In an
// organised scan a point's column is its firing, from its index.
void HeightMeasurementBuilder::mark_over_free_space(PointSpan cloud, ScanLayout layout) {
  const FreeSpaceBelowTest& test = *filter_.free_space_below;
  const std::size_t n = cloud.size();
  over_free_space_.assign(n, 0);
  const double max_range = noise_.max_range_m();
  // Only firings longer than kMaxLaneBeams come here, so fewer than 2^25 of them (build() takes
  // fewer than 2^32 points).
  const std::size_t firings = layout.organised() ? n / layout.beams : 0;
  const std::int32_t columns =
      layout.organised() ? static_cast<std::int32_t>(firings) : test.azimuth_columns;
  const double per_rad = static_cast<double>(columns) / (2.0 * std::numbers::pi);
  ray_flags_.resize(n);
  ray_column_.resize(n);
  ray_reach_.resize(n);
  ray_slope_.resize(n);
  if (x_.size() < kPointBatch) {
    x_.resize(kPointBatch);
    y_.resize(kPointBatch);
    pz_.resize(kPointBatch);
  }
  for (std::size_t b = 0; b < n; b += kPointBatch) {
    const std::size_t m = std::min(kPointBatch, n - b);
    free_space_ray_batch(cloud.data() + b, m, ray_min_sq_, ray_max_sq_, max_range, per_rad, columns,
                         x_.data(), y_.data(), pz_.data(), ray_flags_.data() + b,
                         ray_column_.data() + b, ray_reach_.data() + b, ray_slope_.data() + b);
  }
  if (layout.organised()) {
    const bool firing_major = layout.order == ScanLayout::Order::kFiringMajor;
    for (std::size_t k = 0; k < n; ++k) {
      ray_column_[k] = static_cast<std::int32_t>(firing_major ? k / layout.beams : k % firings);
      ray_flags_[k] &= ~kColumnUnsure;
    }
  }
  // Counting order by column. A firing's points come one after another in most clouds, so runs
  // of one column are counted in a register: an increment in memory per point waits for the
  // previous one to the same counter.
  column_start_.assign(static_cast<std::size_t>(columns) + 1, 0);
  std::int32_t run_column = -1;
  std::uint32_t run = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t flags = ray_flags_[k];
    if (flags == 0) continue;
    if ((flags & kColumnUnsure) != 0) {
      const Eigen::Vector3f& p = cloud[k];
      ray_column_[k] = exact_column(p.x(), p.y(), per_rad, columns);
    }
    if (ray_column_[k] != run_column) {
      if (run > 0) column_start_[static_cast<std::size_t>(run_column) + 1] += run;
      run_column = ray_column_[k];
      run = 0;
    }
    ++run;
  }
  if (run > 0) column_start_[static_cast<std::size_t>(run_column) + 1] += run;
  for (std::size_t c = 0; c < static_cast<std::size_t>(columns); ++c) {
    column_start_[c + 1] += column_start_[c];
  }
  const std::size_t rays = column_start_.back();
  column_cursor_.assign(column_start_.begin(), column_start_.end() - 1);
  sorted_reach_.resize(rays);
  sorted_slope_.resize(rays);
  sorted_point_.resize(rays);
  run_column = -1;
  std::uint32_t e = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (ray_flags_[k] == 0) continue;
    if (ray_column_[k] != run_column) {
      if (run_column >= 0) column_cursor_[static_cast<std::size_t>(run_column)] = e;
      run_column = ray_column_[k];
      e = column_cursor_[static_cast<std::size_t>(run_column)];
    }
    sorted_reach_[e] = ray_reach_[k];
    sorted_slope_[e] = ray_slope_[k];
    // The point's index with the candidate flag in the top bit (a cloud of 2^31 points would
    // not fit memory as Vector3f).
    sorted_point_[e] =
        static_cast<std::uint32_t>(k) | ((ray_flags_[k] & kCandidate) != 0 ? 0x80000000u : 0u);
    ++e;
  }
  // kLanes columns at a time in lanes (free_space_lane_verdicts), every candidate wanted; a
  // block with a column of more than kMaxLaneBeams rays by free_space_columns.
  resize_lanes(std::size_t{kMaxLaneBeams} * kLanes);
  std::fill(lane_tested_.begin(), lane_tested_.end(), 0);
  for (std::size_t c0 = 0; c0 < static_cast<std::size_t>(columns); c0 += kLanes) {
    const std::size_t lanes = std::min(kLanes, static_cast<std::size_t>(columns) - c0);
    std::uint32_t m = 0;
    for (std::size_t l = 0; l < lanes; ++l) {
      m = std::max(m, column_start_[c0 + l + 1] - column_start_[c0 + l]);
    }
    if (m < 2) continue;  // a ray alone in its column passes below no other
    if (m > kMaxLaneBeams) {
      column_bound_.resize(std::max<std::size_t>(column_bound_.size(), m));
      column_least_.resize(std::max<std::size_t>(column_least_.size(), m));
      column_hopeful_.resize(std::max<std::size_t>(column_hopeful_.size(), m));
      free_space_columns(column_start_.data() + c0, static_cast<std::int32_t>(lanes),
                         sorted_reach_.data(), sorted_slope_.data(), sorted_point_.data(),
                         test.gap_m, test.reach_margin_m, column_bound_.data(),
                         column_least_.data(), column_hopeful_.data(), over_free_space_.data());
      continue;
    }
    for (std::size_t l = 0; l < kLanes; ++l) {
      const std::uint32_t first = l < lanes ? column_start_[c0 + l] : 0;
      const std::uint32_t size = l < lanes ? column_start_[c0 + l + 1] - first : 0;
      for (std::uint32_t t = 0; t < m; ++t) {
        const std::size_t q = t * kLanes + l;
        if (t < size) {
          lane_reach_[q] = sorted_reach_[first + t];
          lane_slope_[q] = sorted_slope_[first + t];
          lane_flags_[q] = (sorted_point_[first + t] & 0x80000000u) != 0 ? 2 : 1;
        } else {
          lane_reach_[q] = -kInfF;
          lane_slope_[q] = 0.0f;
          lane_flags_[q] = 0;
        }
      }
    }
    free_space_lane_verdicts(m, lane_tested_.data(), test.gap_m, test.reach_margin_m,
                             lane_flags_.data(), lane_reach_.data(), lane_slope_.data(),
                             lane_running_.data(), lane_bound_.data(), lane_over_.data());
    for (std::size_t l = 0; l < lanes; ++l) {
      const std::uint32_t first = column_start_[c0 + l];
      const std::uint32_t size = column_start_[c0 + l + 1] - first;
      for (std::uint32_t t = 0; t < size; ++t) {
        if (lane_over_[t * kLanes + l] != 0) {
          over_free_space_[sorted_point_[first + t] & 0x7fffffffu] = 1;
        }
      }
    }
  }
}

void HeightMeasurementBuilder::resize_lanes(std::size_t rows) {
  if (lane_flags_.size() >= rows) return;
  lane_flags_.resize(rows);
  lane_reach_.resize(rows);
  lane_slope_.resize(rows);
  lane_running_.resize(rows);
  lane_bound_.resize(rows);
  lane_over_.resize(rows);
  lane_tested_.resize(rows);
}

template <class F>
void HeightMeasurementBuilder::for_each_point(PointSpan cloud, const Pose& pose, bool count,
                                              F&& f) {
  PointTests tests{};
  const Eigen::Matrix3d rotation = pose.linear();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) tests.r[3 * a + b] = rotation(a, b);
    tests.t[a] = pose.translation()(a);
  }
  tests.min_range_sq = noise_.min_range_m() * noise_.min_range_m();
  tests.max_range_sq = noise_.max_range_m() * noise_.max_range_m();
  tests.clearance_z = tests.t[2] - filter_.sensor_height_m + filter_.clearance_m;
  if (verdict_.size() < kPointBatch) {
    verdict_.resize(kPointBatch);
    x_.resize(kPointBatch);
    y_.resize(kPointBatch);
    pz_.resize(kPointBatch);
    cell_i_.resize(kPointBatch);
    cell_j_.resize(kPointBatch);
    z_.resize(kPointBatch);
    range_sq_.resize(kPointBatch);
  }
  if (lanes_pending_) {
    lanes_pending_ = false;
    for_each_point_in_lanes(cloud, tests, count, f);
    return;
  }
  const std::size_t size = cloud.size();
  for (std::size_t b = 0; b < size; b += kPointBatch) {
    const std::size_t n = std::min(kPointBatch, size - b);
    test_points(cloud.data() + b, n, tests);
    for (std::size_t k = 0; k < n; ++k) take_point(cloud, b + k, k, count, f);
  }
}

template <class F>
void HeightMeasurementBuilder::take_point(PointSpan cloud, std::size_t k, std::size_t q, bool count,
                                          F& f) {
  MeasurementStats& st = batch_.stats;
  switch (static_cast<PointVerdict>(verdict_[q])) {
    case PointVerdict::kPass:
      if (!over_free_space_.empty() && over_free_space_[k] != 0) {
        if (count) ++st.over_free_space;
        break;
      }
      f(cell_i_[q], cell_j_[q], z_[q], range_sq_[q]);
      break;
    case PointVerdict::kOutOfRange:
      if (count) {
        if (cloud[k].allFinite()) {
          ++st.out_of_range;
        } else {
          ++st.non_finite;
        }
      }
      break;
    case PointVerdict::kAboveClearance:
      if (count) ++st.above_clearance;
      break;
    case PointVerdict::kOutsideMap:
      if (count) ++st.outside_map;
      break;
  }
}

// kLanes firings at a time, in rows of one beam (free_space_lanes): the coordinates apart and
// into rows (lanes past the last firing get NaN points, which are no rays and pass no test), the
// per-point tests and test (d) over the rows, then each point as for_each_point takes it, its
// test (d) verdict kept in over_free_space_ for the passes after this one.
template <class F>
void HeightMeasurementBuilder::for_each_point_in_lanes(PointSpan cloud, const PointTests& tests,
                                                       bool count, F&& f) {
  const FreeSpaceBelowTest& test = *filter_.free_space_below;
  const std::uint32_t m = layout_.beams;
  const std::size_t rows = std::size_t{m} * kLanes;
  if (verdict_.size() < rows) {
    verdict_.resize(rows);
    x_.resize(rows);
    y_.resize(rows);
    pz_.resize(rows);
    cell_i_.resize(rows);
    cell_j_.resize(rows);
    z_.resize(rows);
    range_sq_.resize(rows);
  }
  resize_lanes(rows);
  const std::size_t firings = cloud.size() / m;
  const bool firing_major = layout_.order == ScanLayout::Order::kFiringMajor;
  // Beam t of lane l's firing is point first[l] + t * stride.
  const std::size_t stride = firing_major ? m : 1;
  const std::size_t beam_stride = firing_major ? 1 : firings;
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  std::size_t first[kLanes];
  for (std::size_t f0 = 0; f0 < firings; f0 += kLanes) {
    const std::size_t lanes = std::min(kLanes, firings - f0);
    for (std::size_t l = 0; l < kLanes; ++l) first[l] = (f0 + std::min(l, lanes - 1)) * stride;
    for (std::size_t t = 0; t < m; ++t) {
      for (std::size_t l = 0; l < kLanes; ++l) {
        const std::size_t q = t * kLanes + l;
        if (l < lanes) {
          const Eigen::Vector3f& p = cloud[first[l] + t * beam_stride];
          x_[q] = p.x();
          y_[q] = p.y();
          pz_[q] = p.z();
        } else {
          x_[q] = kNan;
          y_[q] = kNan;
          pz_[q] = kNan;
        }
      }
    }
    test_point_batch(rows, x_.data(), y_.data(), pz_.data(), tests.r, tests.t, tests.min_range_sq,
                     tests.max_range_sq, tests.clearance_z, geometry_.resolution(), verdict_.data(),
                     cell_i_.data(), cell_j_.data(), z_.data(), range_sq_.data());
    free_space_lane_rays(m, x_.data(), y_.data(), pz_.data(), ray_min_sq_, ray_max_sq_,
                         noise_.max_range_m(), lane_flags_.data(), lane_reach_.data(),
                         lane_slope_.data());
    free_space_lane_verdicts(m, verdict_.data(), test.gap_m, test.reach_margin_m,
                             lane_flags_.data(), lane_reach_.data(), lane_slope_.data(),
                             lane_running_.data(), lane_bound_.data(), lane_over_.data());
    for (std::size_t t = 0; t < m; ++t) {
      for (std::size_t l = 0; l < lanes; ++l) {
        const std::size_t q = t * kLanes + l;
        const std::size_t k = first[l] + t * beam_stride;
        // A verdict of (d) counts for a point that passed the per-point tests only.
        over_free_space_[k] = static_cast<std::uint8_t>(lane_over_[q] & 1);
        take_point(cloud, k, q, count, f);
      }
    }
  }
}

// The common case in one pass over the cloud: every point within the sensor's range lies in the
// square of cells within max_range of the sensor, which is known before the first point, so a
// point finds (or opens) its cell's scratch record as it is binned, and is offered to the cell
// there and then against test (c), whose limit is known when the cell opens. Test (b) needs the
// cell's final floor; a cell whose highest point turns out to be within the cell gap of its
// floor lost no point to (b), so the offers stand. Only the other cells (none in most clouds:
// the gap is the robot's clearance) are measured again from their points, in a second pass over
// the cloud. The square must fit the scratch grid; false (nothing measured, stats reset) when it
// does not, and build() takes the two-pass path that first finds the cells' bounding box.
bool HeightMeasurementBuilder::measure_around_sensor(PointSpan cloud, const Pose& pose,
                                                     const MapHeightLookup& map_height) {
  const double reach = noise_.max_range_m();
  const Eigen::Vector3d t = pose.translation();
  const double res = geometry_.resolution();
  // One cell of margin on each side covers the rounding of the transform.
  const double qi0 = std::floor((t.x() - reach) / res) - 1.0;
  const double qi1 = std::floor((t.x() + reach) / res) + 1.0;
  const double qj0 = std::floor((t.y() - reach) / res) - 1.0;
  const double qj1 = std::floor((t.y() + reach) / res) + 1.0;
  const double side_i = qi1 - qi0 + 1.0;
  const double side_j = qj1 - qj0 + 1.0;
  if (!(side_i * side_j <= static_cast<double>(max_scratch_cells_)) ||
      !(qi0 >= -2147483648.0 && qi1 <= 2147483647.0 && qj0 >= -2147483648.0 &&
        qj1 <= 2147483647.0)) {
    return false;
  }
  const auto i0 = static_cast<std::int64_t>(qi0);
  const auto j0 = static_cast<std::int64_t>(qj0);
  const auto rows = static_cast<std::int64_t>(side_i);
  const auto cols = static_cast<std::int64_t>(side_j);
  const auto grid_cells = static_cast<std::size_t>(rows * cols);
  if (slot_.size() < grid_cells) slot_.resize(grid_cells, kNoSlot);
  cells_.clear();

  // A point goes to its cell's record (floor, highest point, best) by a load, an update and a
  // store; consecutive points mostly share a cell and would each wait for the previous one's
  // store. So points are gathered in batches and each batch is taken from its four quarters in
  // turn, whose points lie in other cells: four independent chains (two measured slower). The
  // outcome per cell does not depend on the order of its points.
  if (pending_.size() < kBatch) pending_.resize(kBatch);
  std::size_t pending = 0;
  // The cells that (b) makes take their points again get them from a record of the points taken
  // (a store a point) when the last cloud had such cells, otherwise from a second pass over the
  // cloud (its per-point tests again): a scan mostly has such cells when the one before had.
  // Either way the cells get the same points. Clouds that could be streamed keep no record.
  const bool record = record_taken_ && cloud.size() <= streaming_points_;
  if (record && taken_.size() < cloud.size()) taken_.resize(cloud.size());
  std::size_t taken = 0;
  const auto take = [&](const PendingPoint& p) {
    std::int32_t& slot = slot_[static_cast<std::size_t>(p.offset)];
    if (slot == kNoSlot) {
      slot = static_cast<std::int32_t>(cells_.size());
      CellScratch opened;
      opened.index = p.cell;
      opened.offset = p.offset;
      opened.floor_z = p.z;
      opened.max_z = p.z;
      opened.map_limit = map_limit(opened.index, map_height);
      cells_.push_back(opened);
    }
    if (record) taken_[taken++] = {static_cast<std::uint32_t>(slot), p.range_sq, p.z};
    CellScratch& cell = cells_[static_cast<std::size_t>(slot)];
    cell.floor_z = std::min(cell.floor_z, p.z);
    cell.max_z = std::max(cell.max_z, p.z);
    if (p.z > cell.map_limit) {
      ++cell.above_map;
      return;
    }
    take_if_best(cell, p.z, p.range_sq);
  };
  const auto take_pending = [&] {
    const std::size_t quarter = pending / 4;
    for (std::size_t k = 0; k < quarter; ++k) {
      take(pending_[k]);
      take(pending_[quarter + k]);
      take(pending_[2 * quarter + k]);
      take(pending_[3 * quarter + k]);
    }
    for (std::size_t k = 4 * quarter; k < pending; ++k) take(pending_[k]);
    pending = 0;
  };
  bool escaped = false;  // a point outside the square: cannot happen, but stays correct if it does
  for_each_point(cloud, pose, true,
                 [&](std::int32_t ci, std::int32_t cj, double z, float range_sq) {
                   const std::int64_t r = ci - i0;
                   const std::int64_t c = cj - j0;
                   if (static_cast<std::uint64_t>(r) >= static_cast<std::uint64_t>(rows) ||
                       static_cast<std::uint64_t>(c) >= static_cast<std::uint64_t>(cols)) {
                     escaped = true;
                     return;
                   }
                   pending_[pending++] = {r * cols + c, z, range_sq, {ci, cj}};
                   if (pending == kBatch) take_pending();
                 });
  take_pending();
  if (escaped) {
    for (const CellScratch& c : cells_) slot_[static_cast<std::size_t>(c.offset)] = kNoSlot;
    cells_.clear();
    const std::size_t points_in = batch_.stats.points_in;
    batch_.stats = {};
    batch_.stats.points_in = points_in;
    return false;
  }
  MeasurementStats& st = batch_.stats;
  // Every point that passed the per-point tests was offered to its cell.
  std::size_t offered = st.points_in - st.non_finite - st.out_of_range - st.above_clearance -
                        st.outside_map - st.over_free_space;
  bool again = false;
  std::int64_t min_i = i0 + rows, max_i = i0 - 1, min_j = j0 + cols, max_j = j0 - 1;
  for (CellScratch& c : cells_) {
    min_i = std::min<std::int64_t>(min_i, c.index.i);
    max_i = std::max<std::int64_t>(max_i, c.index.i);
    min_j = std::min<std::int64_t>(min_j, c.index.j);
    max_j = std::max<std::int64_t>(max_j, c.index.j);
    c.floor_limit = c.floor_z + cell_gap_m_;
    if (c.max_z > c.floor_limit) {
      // (b) drops some of the cell's points: offer them all again, against both limits.
      c.best_z = -kInf;
      c.best_range_sq = std::numeric_limits<float>::infinity();
      c.again = true;
      again = true;
    } else {
      st.above_map_surface += c.above_map;
      offered -= c.above_map;
    }
  }
  if (again && record) {
    for (std::size_t k = 0; k < taken; ++k) {
      const TakenPoint& p = taken_[k];
      CellScratch& c = cells_[p.slot];
      if (c.again) {
        --offered;  // counted by offer() instead
        offer(c, {c.index, p.z, p.range_sq, 0});
      }
    }
  } else if (again) {
    for_each_point(cloud, pose, false,
                   [&](std::int32_t ci, std::int32_t cj, double z, float range_sq) {
                     const std::int64_t offset = (ci - i0) * cols + (cj - j0);
                     CellScratch& c =
                         cells_[static_cast<std::size_t>(slot_[static_cast<std::size_t>(offset)])];
                     if (c.again) {
                       --offered;  // counted by offer() instead
                       offer(c, {c.index, z, range_sq, 0});
                     }
                   });
  }
  record_taken_ = again;
  st.points_used += offered;
  if (!cells_.empty()) {
    emit_dense(min_i - i0, max_i - min_i + 1, min_j - j0, max_j - min_j + 1, cols);
  }
  return true;
}

void HeightMeasurementBuilder::bin_points(PointSpan cloud, const Pose& pose) {
  binned_.clear();
  // Streamed clouds never get here unless their box is too large for the grid; then the copy
  // is the price of sorting.
  binned_.reserve(std::min(cloud.size(), streaming_points_));
  constexpr std::int64_t kLowest = std::numeric_limits<std::int64_t>::min();
  constexpr std::int64_t kHighest = std::numeric_limits<std::int64_t>::max();
  std::int64_t min_i = kHighest, max_i = kLowest, min_j = kHighest, max_j = kLowest;
  for_each_point(cloud, pose, true, [&](std::int32_t i, std::int32_t j, double z, float range_sq) {
    binned_.push_back({{i, j}, z, range_sq, 0});
    min_i = std::min<std::int64_t>(min_i, i);
    max_i = std::max<std::int64_t>(max_i, i);
    min_j = std::min<std::int64_t>(min_j, j);
    max_j = std::max<std::int64_t>(max_j, j);
  });
  min_i_ = min_i;
  max_i_ = max_i;
  min_j_ = min_j;
  max_j_ = max_j;
}

// Huge clouds: see kDefaultStreamingPoints. False (nothing measured, stats reset) when the
// cells' box is too large for the dense grid; build() then sorts copies as for any cloud.
bool HeightMeasurementBuilder::measure_streaming(PointSpan cloud, const Pose& pose,
                                                 const MapHeightLookup& map_height) {
  constexpr std::int64_t kLowest = std::numeric_limits<std::int64_t>::min();
  constexpr std::int64_t kHighest = std::numeric_limits<std::int64_t>::max();
  std::int64_t min_i = kHighest, max_i = kLowest, min_j = kHighest, max_j = kLowest;
  bool any = false;
  for_each_point(cloud, pose, true, [&](std::int32_t i, std::int32_t j, double, float) {
    any = true;
    min_i = std::min<std::int64_t>(min_i, i);
    max_i = std::max<std::int64_t>(max_i, i);
    min_j = std::min<std::int64_t>(min_j, j);
    max_j = std::max<std::int64_t>(max_j, j);
  });
  if (!any) return true;
  const std::int64_t cols = max_j - min_j + 1;
  if (!(max_i - min_i + 1 <= max_scratch_cells_ / cols)) {
    const std::size_t points_in = batch_.stats.points_in;
    batch_.stats = {};
    batch_.stats.points_in = points_in;
    return false;
  }
  min_i_ = min_i;
  max_i_ = max_i;
  min_j_ = min_j;
  max_j_ = max_j;
  const auto grid_cells = static_cast<std::size_t>((max_i_ - min_i_ + 1) * cols);
  if (slot_.size() < grid_cells) slot_.resize(grid_cells, kNoSlot);
  cells_.clear();
  for_each_point(cloud, pose, false, [&](std::int32_t i, std::int32_t j, double z, float) {
    dense_cell(i, j, (i - min_i_) * cols + (j - min_j_), z);
  });
  for (CellScratch& c : cells_) set_limits(c, map_height);
  for_each_point(cloud, pose, false, [&](std::int32_t i, std::int32_t j, double z, float range_sq) {
    const std::int64_t offset = (i - min_i_) * cols + (j - min_j_);
    const std::int32_t slot = slot_[static_cast<std::size_t>(offset)];
    offer(cells_[static_cast<std::size_t>(slot)], {{i, j}, z, range_sq, 0});
  });
  emit_dense(0, max_i_ - min_i_ + 1, 0, cols, cols);
  return true;
}

// The slot of the cell's scratch record at `offset` in the dense grid (created on first touch),
// its floor lowered to z.
std::uint32_t HeightMeasurementBuilder::dense_cell(std::int32_t i, std::int32_t j,
                                                   std::int64_t offset, double z) {
  std::int32_t& slot = slot_[static_cast<std::size_t>(offset)];
  if (slot == kNoSlot) {
    slot = static_cast<std::int32_t>(cells_.size());
    CellScratch c;
    c.index = {i, j};
    c.offset = offset;
    c.floor_z = z;
    cells_.push_back(c);
  } else {
    double& floor_z = cells_[static_cast<std::size_t>(slot)].floor_z;
    floor_z = std::min(floor_z, z);
  }
  return static_cast<std::uint32_t>(slot);
}

double HeightMeasurementBuilder::map_limit(map::CellIndex cell,
                                           const MapHeightLookup& map_height) const {
  if (map_height) {
    // An unknown cell, or a non-finite height, leaves test (c) open.
    if (const std::optional<float> h = map_height(cell); h && std::isfinite(*h)) {
      return static_cast<double>(*h) + map_gap_m_;
    }
  }
  return kInf;
}

void HeightMeasurementBuilder::set_limits(CellScratch& cell,
                                          const MapHeightLookup& map_height) const {
  cell.floor_limit = cell.floor_z + cell_gap_m_;
  cell.map_limit = map_limit(cell.index, map_height);
}

void HeightMeasurementBuilder::offer(CellScratch& cell, const BinnedPoint& p) {
  MeasurementStats& st = batch_.stats;
  if (p.z > cell.floor_limit) {
    ++st.above_cell_floor;
    return;
  }
  if (p.z > cell.map_limit) {
    ++st.above_map_surface;
    return;
  }
  ++st.points_used;
  take_if_best(cell, p.z, p.range_sq);
}

void HeightMeasurementBuilder::take_if_best(CellScratch& cell, double z, float range_sq) {
  // The tie-break on range makes the winner independent of the point order. Heights are finite,
  // so the first point always beats the initial -inf.
  if (z > cell.best_z || (z == cell.best_z && range_sq < cell.best_range_sq)) {
    cell.best_z = z;
    cell.best_range_sq = range_sq;
  }
}

void HeightMeasurementBuilder::emit(const CellScratch& cell) {
  if (!(cell.best_z > -kInf)) return;  // every point was dropped
  const double range = std::sqrt(static_cast<double>(cell.best_range_sq));
  batch_.measurements.push_back(
      {cell.index, {static_cast<float>(cell.best_z), static_cast<float>(noise_.variance(range))}});
}

// Dense path: a scratch grid over the bounding box maps each cell to its slot in cells_. The
// grid is all kNoSlot between calls (only touched entries are reset), so a call costs the
// number of points and touched cells, not the size of the box.
void HeightMeasurementBuilder::measure_dense(const MapHeightLookup& map_height) {
  const std::int64_t cols = max_j_ - min_j_ + 1;
  const auto cells = static_cast<std::size_t>((max_i_ - min_i_ + 1) * cols);
  if (slot_.size() < cells) slot_.resize(cells, kNoSlot);
  cells_.clear();

  for (BinnedPoint& p : binned_) {
    p.slot = dense_cell(p.cell.i, p.cell.j, (p.cell.i - min_i_) * cols + (p.cell.j - min_j_), p.z);
  }
  for (CellScratch& c : cells_) set_limits(c, map_height);
  for (const BinnedPoint& p : binned_) offer(cells_[p.slot], p);
  emit_dense(0, max_i_ - min_i_ + 1, 0, cols, cols);
}

// Emits the touched cells of the dense grid in index order and resets their grid entries. They
// all lie in rows [row0, row0 + rows) and columns [col0, col0 + cols) of the grid, whose rows
// are `stride` entries apart.
void HeightMeasurementBuilder::emit_dense(std::int64_t row0, std::int64_t rows, std::int64_t col0,
                                          std::int64_t cols, std::int64_t stride) {
  // Cells were met in point order; the output order is by index, which is the grid's row-major
  // order. Walking the grid costs a few cycles a cell, sorting some tens a touched cell, so walk
  // unless the cloud is very sparse in its box.
  if (static_cast<std::size_t>(rows * cols) <= kWalkCellsPerTouchedCell * cells_.size()) {
    for (std::int64_t r = row0; r < row0 + rows; ++r) {
      std::int32_t* row = slot_.data() + r * stride;
      for (std::int64_t c = col0; c < col0 + cols; ++c) {
        if (row[c] != kNoSlot) {
          emit(cells_[static_cast<std::size_t>(row[c])]);
          row[c] = kNoSlot;
        }
      }
    }
  } else {
    for (const CellScratch& c : cells_) {
      slot_[static_cast<std::size_t>(c.offset)] = kNoSlot;
      emit(c);
    }
    std::sort(batch_.measurements.begin(), batch_.measurements.end(),
              [](const map::CellMeasurement& a, const map::CellMeasurement& b) {
                return a.index < b.index;
              });
  }
}

// Sparse path, for clouds spread over too large a box: sort the points by cell and walk the
// runs. Gives exactly the dense path's result (the per-cell outcome does not depend on the
// order of its points).
void HeightMeasurementBuilder::measure_sorted(const MapHeightLookup& map_height) {
  std::sort(binned_.begin(), binned_.end(),
            [](const BinnedPoint& a, const BinnedPoint& b) { return a.cell < b.cell; });
  for (std::size_t begin = 0; begin < binned_.size();) {
    std::size_t end = begin;
    CellScratch c;
    c.index = binned_[begin].cell;
    c.floor_z = binned_[begin].z;
    while (end < binned_.size() && binned_[end].cell == c.index) {
      c.floor_z = std::min(c.floor_z, binned_[end].z);
      ++end;
    }
    set_limits(c, map_height);
    for (std::size_t k = begin; k < end; ++k) offer(c, binned_[k]);
    emit(c);
    begin = end;
  }
}

}  // namespace burrow::sensor
