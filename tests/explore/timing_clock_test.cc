// The step timings' clocks: the thread's CPU time counts work and not waiting, wall time both.

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "burrow/explore/stats.h"

namespace burrow::explore {
namespace {

TEST(TimingClock, ThreadCpuTimeLeavesOutTimeSpentWaiting) {
  const double cpu0 = timing_stamp_ms(TimingClock::kThreadCpu);
  const double wall0 = timing_stamp_ms(TimingClock::kWall);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double cpu_sleep = timing_stamp_ms(TimingClock::kThreadCpu) - cpu0;
  const double wall_sleep = timing_stamp_ms(TimingClock::kWall) - wall0;
  EXPECT_GE(wall_sleep, 200.0);
  EXPECT_LT(cpu_sleep, 50.0);  // asleep: next to nothing (a syscall or two)

  // Work counts on both clocks: spin until the thread has used 30 ms of CPU.
  const double cpu1 = timing_stamp_ms(TimingClock::kThreadCpu);
  const double wall1 = timing_stamp_ms(TimingClock::kWall);
  volatile double sink = 0.0;
  while (timing_stamp_ms(TimingClock::kThreadCpu) - cpu1 < 30.0) sink = sink + 1.0;
  const double cpu_work = timing_stamp_ms(TimingClock::kThreadCpu) - cpu1;
  const double wall_work = timing_stamp_ms(TimingClock::kWall) - wall1;
  EXPECT_GE(cpu_work, 30.0);
  EXPECT_GE(wall_work, cpu_work - 1.0);  // CPU time cannot outrun wall time (1 ms for rounding)
}

}  // namespace
}  // namespace burrow::explore
