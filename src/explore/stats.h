#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "burrow/mapping/timing_clock.h"

namespace burrow::explore {

/// Summary of a series of measurements (step times in milliseconds): count, mean, maximum, the
/// last value and nearest-rank percentiles, in bounded memory. The first kExactSamples samples are
/// kept, so the percentiles of a mission of a few thousand clouds are exact; beyond that they are
/// folded into a histogram of logarithmic bins (kBinsPerOctave per power of two), whose
/// percentiles are the upper edge of the bin holding the rank, clamped to [min, max]: at most
/// 1/kBinsPerOctave above the exact value (0.8 %), never below it. A robot that runs for hours
/// keeps about 45 KB per series instead of 8 bytes per sample.
class Stats {
 public:
  static constexpr std::size_t kExactSamples = 8192;
  static constexpr int kBinsPerOctave = 128;

  void add(double value) {
    ++count_;
    sum_ += value;
    last_ = value;
    if (count_ == 1) {
      min_ = max_ = value;
    } else {
      min_ = std::min(min_, value);
      max_ = std::max(max_, value);
    }
    if (bins_.empty()) {
      samples_.push_back(value);
      if (samples_.size() > kExactSamples) fold_into_bins();
    } else {
      ++bins_[bin_of(value)];
    }
  }

  std::size_t count() const { return count_; }
  double total() const { return sum_; }
  double mean() const { return count_ == 0 ? 0.0 : sum_ / static_cast<double>(count_); }
  double max() const { return count_ == 0 ? 0.0 : max_; }
  double min() const { return count_ == 0 ? 0.0 : min_; }
  double last() const { return count_ == 0 ? 0.0 : last_; }
  /// Whether percentiles are exact (every sample is still kept).
  bool exact() const { return bins_.empty(); }
  /// The smallest sample that at least 95 % of the samples do not exceed (0 when empty).
  double p95() const { return percentile(0.95); }
  /// Nearest rank: the ceil(q n)-th smallest sample, q in (0, 1]; past kExactSamples, the upper
  /// edge of its histogram bin (see above).
  double percentile(double q) const {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(count_)));
    const std::size_t k = std::clamp<std::size_t>(rank, 1, count_);
    if (bins_.empty()) {
      std::vector<double> s = samples_;
      std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k - 1), s.end());
      return s[k - 1];
    }
    std::size_t seen = 0;
    for (std::size_t b = 0; b < bins_.size(); ++b) {
      seen += bins_[b];
      if (seen >= k) return std::clamp(upper_edge(b), min_, max_);
    }
    return max_;
  }
  /// Bytes held for the samples or the histogram.
  std::size_t memory_bytes() const {
    return samples_.capacity() * sizeof(double) + bins_.capacity() * sizeof(std::uint64_t);
  }

 private:
  /// Bin 0 holds everything at or below 2^(kMinExponent - 1) (zero and negative values too); the
  /// last bin everything from 2^(kMaxExponent - 1) up. Between them, kBinsPerOctave bins of
  /// equal width per power of two. Milliseconds from 1e-6 to 1e7 fall between.
  static constexpr int kMinExponent = -20;
  static constexpr int kMaxExponent = 24;
  static constexpr std::size_t kBins =
      static_cast<std::size_t>((kMaxExponent - kMinExponent) * kBinsPerOctave) + 2;

  static std::size_t bin_of(double v) {
    if (!(v > 0.0)) return 0;
    if (!std::isfinite(v)) return kBins - 1;
    int e = 0;
    const double m = std::frexp(v, &e);  // v = m 2^e, m in [0.5, 1)
    if (e < kMinExponent) return 0;
    if (e >= kMaxExponent) return kBins - 1;
    const auto sub =
        std::min(static_cast<int>((m - 0.5) * 2.0 * kBinsPerOctave), kBinsPerOctave - 1);
    return 1 + static_cast<std::size_t>((e - kMinExponent) * kBinsPerOctave + sub);
  }
  static double upper_edge(std::size_t b) {
    if (b == 0) return std::ldexp(0.5, kMinExponent);
    if (b == kBins - 1) return std::numeric_limits<double>::infinity();
    const auto k = static_cast<int>(b - 1);
    const int e = kMinExponent + k / kBinsPerOctave;
    const int sub = k % kBinsPerOctave;
    return std::ldexp(0.5 + static_cast<double>(sub + 1) / (2.0 * kBinsPerOctave), e);
  }
  void fold_into_bins() {
    bins_.assign(kBins, 0);
    for (const double v : samples_) ++bins_[bin_of(v)];
    std::vector<double>().swap(samples_);
  }

  std::vector<double> samples_;      ///< while exact
  std::vector<std::uint64_t> bins_;  ///< after kExactSamples
  std::size_t count_ = 0;
  double sum_ = 0.0;
  double min_ = 0.0;
  double max_ = 0.0;
  double last_ = 0.0;
};

using mapping::timing_stamp_ms;
using mapping::TimingClock;

/// Time of every step of the exploration loop (wall time unless ExplorerConfig::timing_clock
/// says otherwise), milliseconds, one sample per run of the step.
/// The per-cloud steps (window update, insert, the terrain processes, memory) get one sample per
/// cloud; planning one per decision that chose a goal or ended the mission.
struct StepTimings {
  Stats window_update;   ///< storage.update_window: the cache / window follows the robot
  Stats insert;          ///< cloud -> measurements (surface filter) + fuse_all into the storage
  Stats traversability;  ///< equation (3)
  Stats growing;         ///< distance transform + growing by the robot radius
  Stats cost_map;
  Stats frontiers;  ///< detection, including the window-border correction
  Stats clustering;
  Stats memory;    ///< global memory: remembered frontiers and route graph
  Stats planning;  ///< goal selection (A* per representative) and route planning

  /// f(name, stats) for every step, in the order of the loop. Names are the report's keys.
  template <class F>
  void for_each(F&& f) const {
    f("window_update", window_update);
    f("insert", insert);
    f("traversability", traversability);
    f("growing", growing);
    f("cost_map", cost_map);
    f("frontiers", frontiers);
    f("clustering", clustering);
    f("memory", memory);
    f("planning", planning);
  }
};

}  // namespace burrow::explore
