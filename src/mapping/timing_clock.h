#pragma once

// The clock the library's step timings read (the mapper's, the explorer's).

#include <chrono>
#include <ctime>

namespace burrow::mapping {

/// Wall time is what a robot waits for; the thread's CPU time leaves out the time the thread was
/// not running (preempted on a shared machine), so it measures the work of a step on one core
/// whatever else the machine does: benchmarks use it.
enum class TimingClock { kWall, kThreadCpu };

/// A time stamp in milliseconds on `clock` (differences only: the origin is unspecified).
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

}  // namespace burrow::mapping
