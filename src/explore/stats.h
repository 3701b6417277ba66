#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace burrow::explore {

// Summary of a series of measurements (step times in milliseconds): count, mean, nearest-rank
// 95th percentile and maximum. Keeps every sample, so the percentile is exact; a mission has a
// few thousand clouds, so that is a few tens of kilobytes.
class Stats {
 public:
  void add(double value) {
    samples_.push_back(value);
    sum_ += value;
    max_ = samples_.size() == 1 ? value : std::max(max_, value);
  }

  std::size_t count() const { return samples_.size(); }
  double total() const { return sum_; }
  double mean() const { return samples_.empty() ? 0.0 : sum_ / static_cast<double>(count()); }
  double max() const { return samples_.empty() ? 0.0 : max_; }
  // The smallest sample that at least 95 % of the samples do not exceed (0 when empty).
  double p95() const { return percentile(0.95); }
  // Nearest rank: the ceil(q n)-th smallest sample, q in (0, 1].
  double percentile(double q) const {
    if (samples_.empty()) return 0.0;
    std::vector<double> s = samples_;
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(s.size())));
    const std::size_t k = std::clamp<std::size_t>(rank, 1, s.size()) - 1;
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k), s.end());
    return s[k];
  }
  const std::vector<double>& samples() const { return samples_; }

 private:
  std::vector<double> samples_;
  double sum_ = 0.0;
  double max_ = 0.0;
};

// Wall time of every step of the exploration loop, milliseconds, one sample per run of the step.
// The per-cloud steps (window update, insert, the terrain processes, memory) get one sample per
// cloud; planning one per decision that chose a goal or ended the mission.
struct StepTimings {
  Stats window_update;   // storage.update_window: the cache / window follows the robot
  Stats insert;          // cloud -> measurements (surface filter) + fuse_all into the storage
  Stats traversability;  // equation (3)
  Stats growing;         // distance transform + growing by the robot radius
  Stats cost_map;
  Stats frontiers;  // detection, including the window-border correction
  Stats clustering;
  Stats memory;    // global memory: remembered frontiers and route graph
  Stats planning;  // goal selection (A* per representative) and route planning

  // f(name, stats) for every step, in the order of the loop. Names are the report's keys.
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
