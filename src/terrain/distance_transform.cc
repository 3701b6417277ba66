#include "burrow/terrain/distance_transform.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "burrow/map/cpu_dispatch.h"

namespace burrow::terrain {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// "No source in this column": larger than any real distance (rows < 2^30), small enough that
// adding 1 cannot overflow.
constexpr std::int32_t kNone = std::int32_t{1} << 30;
// Cross products of intersections stay below 2^63 up to this side: |num| <= rows^2 + cols^2,
// den <= 2 cols.
constexpr std::int32_t kMaxSide = 1'000'000;

}  // namespace

BURROW_ROW_KERNEL
void DistanceTransform::transform_row(const std::int32_t* g, std::int32_t n, double* d,
                                      DistanceTransformStats& stats) {
  std::int32_t* v = vertex_.data();
  std::int64_t* f = height_.data();
  std::int64_t* znum = boundary_num_.data();
  std::int64_t* zden = boundary_den_.data();
  // The envelope's parabola k is lowest from z[k] = znum[k] / zden[k] (zden > 0) to z[k + 1];
  // z[0] = -inf and z[last + 1] = +inf are implicit.
  std::int32_t k = -1;
  for (std::int32_t q = 0; q < n; ++q) {
    if (g[q] >= kNone) continue;  // f(q) = +inf: no parabola
    const std::int64_t fq = std::int64_t{g[q]} * g[q];
    const std::int64_t hq = fq + std::int64_t{q} * q;
    std::int64_t num = 0, den = 1;
    while (k >= 0) {
      // The new parabola meets parabola k at s = num / den; k is hidden when s <= z[k].
      const std::int32_t p = v[k];
      num = hq - (f[k] + std::int64_t{p} * p);
      den = 2 * std::int64_t{q - p};
      if (k == 0 || num * zden[k] > znum[k] * den) break;
      --k;
      ++stats.pops;
    }
    ++k;
    v[k] = q;
    f[k] = fq;
    znum[k] = num;  // unused for k == 0 (z[0] = -inf)
    zden[k] = den;
    ++stats.pushes;
  }
  stats.samples += n;
  if (k < 0) {
    std::fill_n(d, n, kInf);
    return;
  }
  const std::int32_t last = k;
  // Segment k holds the q with z[k] < q <= z[k + 1] (the boundaries increase strictly), so it
  // ends at floor(z[k + 1]): one division a segment instead of a test a cell, and the cells of a
  // segment fill in a loop that vectorises. The values are whole numbers below 2^53 (sides up to
  // 10^6), so computing them in double is exact.
  std::int32_t q = 0;
  for (k = 0; q < n; ++k) {
    std::int64_t end = n - 1;
    if (k < last) {
      const std::int64_t num = znum[k + 1], den = zden[k + 1];
      const std::int64_t fl = num / den - (num % den != 0 && num < 0);  // floor, den > 0
      end = std::min(end, fl);
    }
    const double vk = v[k];
    const auto fk = static_cast<double>(f[k]);
    for (; q <= end; ++q) {
      const double dq = static_cast<double>(q) - vk;
      d[q] = dq * dq + fk;
    }
  }
  stats.advances += k - 1;  // the segment holding the last cell was k - 1
}

BURROW_ROW_KERNEL
void DistanceTransform::compute(const std::uint8_t* codes, std::uint8_t source_code,
                                std::int32_t rows, std::int32_t cols,
                                DistanceTransformStats* stats) {
  DistanceTransformStats local;
  DistanceTransformStats& st = stats ? *stats : local;
  st = {};
  // kNone and the 64-bit cross products need sides well below 2^30 (see the header).
  if (rows > kMaxSide || cols > kMaxSide) {
    throw std::length_error("DistanceTransform: grid sides are limited to 10^6 cells");
  }
  const std::size_t n = static_cast<std::size_t>(std::max(cols, 0));
  const std::size_t cells = static_cast<std::size_t>(std::max(rows, 0)) * n;
  squared_.resize(cells);
  if (cells == 0) return;
  column_distance_.resize(cells);
  vertex_.resize(n);
  height_.resize(n);
  boundary_num_.resize(n);
  boundary_den_.resize(n);

  // Pass 1: distance along the column to the nearest source, down then up, a row at a time.
  std::int32_t* g = column_distance_.data();
  for (std::int32_t i = 0; i < rows; ++i) {
    const std::uint8_t* c = codes + i * n;
    std::int32_t* row = g + i * n;
    const std::int32_t* above = i > 0 ? row - n : nullptr;
    for (std::size_t j = 0; j < n; ++j) {
      const std::int32_t from_above = above ? std::min(above[j] + 1, kNone) : kNone;
      row[j] = c[j] == source_code ? 0 : from_above;
    }
  }
  for (std::int32_t i = rows - 2; i >= 0; --i) {
    std::int32_t* row = g + i * n;
    const std::int32_t* below = row + n;
    for (std::size_t j = 0; j < n; ++j) row[j] = std::min(row[j], std::min(below[j] + 1, kNone));
  }
  st.samples += static_cast<std::int64_t>(cells);

  // Pass 2: the lower envelope along each row.
  for (std::int32_t i = 0; i < rows; ++i) {
    transform_row(g + i * n, cols, squared_.data() + i * n, st);
  }
}

}  // namespace burrow::terrain
