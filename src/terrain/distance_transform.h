#pragma once

#include <cstdint>
#include <vector>

namespace burrow::terrain {

/// Work done by one transform, for checking that it is linear in the number of cells: every
/// count is at most one per cell and pass, so total() <= 5 * cells.
struct DistanceTransformStats {
  std::int64_t samples = 0;   ///< cells processed, both passes (= 2 * cells)
  std::int64_t pushes = 0;    ///< parabolas added to a lower envelope
  std::int64_t pops = 0;      ///< parabolas removed from a lower envelope
  std::int64_t advances = 0;  ///< envelope segments stepped over while evaluating

  std::int64_t total() const { return samples + pushes + pops + advances; }
};

/// The exact Euclidean distance transform of Felzenszwalb and Huttenlocher ("Distance
/// Transforms of Sampled Functions", the paper's reference [10]): squared distance, in cells^2,
/// from every cell of a rows x cols grid to the nearest source cell, +inf where the grid has no
/// source. O(rows * cols), in two separable passes:
///  1. along each column, the 1-D transform of the 0 / +inf source indicator, which for such a
///     function is the squared distance to the nearest source in the column; computed by a
///     downward and an upward sweep over whole rows (contiguous, vectorisable);
///  2. along each row, the 1-D transform of those values: the lower envelope of the parabolas
///     (j - q)^2 + f(q), built left to right and then evaluated.
/// Intersections of parabolas are compared as integer fractions (64-bit cross products), so
/// the result is exact (and has no divisions); sides up to 10^6 cells (std::length_error
/// beyond). Keeps its buffers between calls; one object per thread.
class DistanceTransform {
 public:
  /// Source cells are those with codes[k] == source_code (row-major, rows * cols codes).
  void compute(const std::uint8_t* codes, std::uint8_t source_code, std::int32_t rows,
               std::int32_t cols, DistanceTransformStats* stats = nullptr);

  /// Row-major squared distances of the last compute() (whole numbers, or +inf).
  const std::vector<double>& squared() const { return squared_; }

 private:
  /// Pass 2 on one row: column distances g[0..n) (kNone = no source in that column) to the
  /// squared 2-D distances d[0..n).
  void transform_row(const std::int32_t* g, std::int32_t n, double* d,
                     DistanceTransformStats& stats);

  std::vector<double> squared_;
  std::vector<std::int32_t> column_distance_;  ///< pass 1, row-major
  std::vector<std::int32_t> vertex_;           ///< envelope parabolas' positions
  std::vector<std::int64_t> height_;           ///< their f values
  std::vector<std::int64_t> boundary_num_;     ///< segment k starts at num / den
  std::vector<std::int64_t> boundary_den_;
};

}  // namespace burrow::terrain
