#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <ctime>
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

// Which clock the step timings read. Wall time is what a robot waits for; the thread's CPU time
// leaves out the time the thread was not running (preempted on a shared machine), so it measures
// the work of a step on one core whatever else the machine does: benchmarks use it.
enum class TimingClock { kWall, kThreadCpu };

// A time stamp in milliseconds on `clock` (differences only: the origin is unspecified).
inline double timing_stamp_ms(TimingClock clock) {
  if (clock == TimingClock::kThreadCpu) {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
  }
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Time of every step of the exploration loop (wall time unless ExplorerConfig::timing_clock
// says otherwise), milliseconds, one sample per run of the step.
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
