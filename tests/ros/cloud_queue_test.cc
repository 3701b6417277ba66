// The node's cloud queue (ros/cloud_queue.h): within its capacity it loses nothing and keeps the
// order; full, drop_oldest keeps the newest and keep_every keeps every k-th arrival; every drop
// is counted, so pushed = popped + dropped + waiting, also with a producer and a consumer
// thread.
#include "burrow/ros/cloud_queue.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

namespace burrow::ros {
namespace {

std::vector<int> drain(CloudQueue<int>& q) {
  std::vector<int> out;
  while (const auto v = q.pop(std::chrono::milliseconds(0))) out.push_back(*v);
  return out;
}

TEST(CloudQueue, WithinItsCapacityNothingIsDropped) {
  for (const OverflowPolicy p : {OverflowPolicy::kDropOldest, OverflowPolicy::kKeepEvery}) {
    CloudQueue<int> q(10, p, 3);
    for (int k = 0; k < 4; ++k) q.push(k);  // below half: keep_every keeps all too
    EXPECT_EQ(drain(q), (std::vector<int>{0, 1, 2, 3}));
    const QueueCounts c = q.counts();
    EXPECT_EQ(c.pushed, 4);
    EXPECT_EQ(c.dropped_oldest + c.dropped_keep_every, 0);
    EXPECT_EQ(c.max_depth, 4u);
  }
}

TEST(CloudQueue, DropOldestKeepsTheNewest) {
  CloudQueue<int> q(3, OverflowPolicy::kDropOldest);
  for (int k = 0; k < 10; ++k) q.push(k);
  EXPECT_EQ(drain(q), (std::vector<int>{7, 8, 9}));
  EXPECT_EQ(q.counts().dropped_oldest, 7);
  EXPECT_EQ(q.counts().max_depth, 3u);
}

TEST(CloudQueue, KeepEveryKeepsEveryKthFromHalfFull) {
  CloudQueue<int> q(8, OverflowPolicy::kKeepEvery, 3);
  for (int k = 0; k < 16; ++k) q.push(k);
  // 0-3 fill half the queue; from then on every third arrival is kept: 6, 9, 12, 15.
  EXPECT_EQ(drain(q), (std::vector<int>{0, 1, 2, 3, 6, 9, 12, 15}));
  const QueueCounts c = q.counts();
  EXPECT_EQ(c.dropped_keep_every, 8);
  EXPECT_EQ(c.dropped_oldest, 0);
  // Full, the oldest goes for the kept one.
  CloudQueue<int> full(2, OverflowPolicy::kKeepEvery, 1);
  for (int k = 0; k < 5; ++k) full.push(k);
  EXPECT_EQ(drain(full), (std::vector<int>{3, 4}));
  EXPECT_EQ(full.counts().dropped_oldest, 3);
}

TEST(CloudQueue, CountsAddUpAcrossThreads) {
  for (const OverflowPolicy p : {OverflowPolicy::kDropOldest, OverflowPolicy::kKeepEvery}) {
    CloudQueue<int> q(16, p, 2);
    std::vector<int> popped;
    std::thread consumer([&] {
      for (;;) {
        const auto v = q.pop(std::chrono::milliseconds(200));
        if (!v) break;
        popped.push_back(*v);
        if (*v % 7 == 0) std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
    });
    for (int k = 0; k < 20000; ++k) q.push(k);
    consumer.join();
    const QueueCounts c = q.counts();
    EXPECT_EQ(c.pushed, 20000);
    EXPECT_EQ(static_cast<std::int64_t>(popped.size()) + c.dropped_oldest + c.dropped_keep_every +
                  static_cast<std::int64_t>(c.depth),
              20000);
    for (std::size_t k = 1; k < popped.size(); ++k) ASSERT_LT(popped[k - 1], popped[k]);
  }
}

TEST(CloudQueue, BadSettingsAreRefused) {
  EXPECT_THROW(CloudQueue<int>(0, OverflowPolicy::kDropOldest), std::invalid_argument);
  EXPECT_THROW(CloudQueue<int>(4, OverflowPolicy::kKeepEvery, 0), std::invalid_argument);
  EXPECT_EQ(parse_overflow_policy("drop_oldest"), OverflowPolicy::kDropOldest);
  EXPECT_EQ(parse_overflow_policy("keep_every"), OverflowPolicy::kKeepEvery);
  EXPECT_FALSE(parse_overflow_policy("block"));
}

}  // namespace
}  // namespace burrow::ros
