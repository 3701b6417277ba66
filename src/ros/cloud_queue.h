#pragma once

// The node's queue between the thread that receives clouds and the one that maps them, bounded,
// with what happens when it is full chosen by the user (~overflow) and every cloud it drops
// counted. Plain C++17, header-only: the node's ROS side holds ROS messages in it.
//
// Policies, once `capacity` clouds wait:
//   kDropOldest  the oldest waiting cloud is dropped for the new one (the map follows the newest
//                data; a live sensor's default);
//   kKeepEvery   from half the capacity on, only every k-th arriving cloud is queued, the others
//                are dropped; when full, the oldest goes as with kDropOldest. Under a sustained
//                overload the map gets every k-th cloud, spread over the whole stretch, instead
//                of bursts.
// Nothing is dropped while the mapping keeps up. A replay that must lose nothing is paced by the
// node instead (rosbag play --rate-control-topic on ~mapped, docs/ros.md).

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace burrow::ros {

enum class OverflowPolicy { kDropOldest, kKeepEvery };

/// "drop_oldest" or "keep_every"; nothing for another name.
inline std::optional<OverflowPolicy> parse_overflow_policy(const std::string& name) {
  if (name == "drop_oldest") return OverflowPolicy::kDropOldest;
  if (name == "keep_every") return OverflowPolicy::kKeepEvery;
  return std::nullopt;
}

struct QueueCounts {
  std::int64_t pushed = 0;              ///< every cloud offered
  std::int64_t dropped_oldest = 0;      ///< dropped because the queue was full
  std::int64_t dropped_keep_every = 0;  ///< not kept by kKeepEvery
  std::size_t depth = 0;                ///< waiting now
  std::size_t max_depth = 0;            ///< the most that ever waited
  std::size_t capacity = 0;
};

template <class T>
class CloudQueue {
 public:
  /// Throws std::invalid_argument for a capacity below 1 or keep_every below 1.
  CloudQueue(std::size_t capacity, OverflowPolicy policy, int keep_every = 2)
      : capacity_(capacity), policy_(policy), keep_every_(keep_every) {
    if (capacity < 1) throw std::invalid_argument("CloudQueue: capacity must be >= 1");
    if (keep_every < 1) throw std::invalid_argument("CloudQueue: keep_every must be >= 1");
  }

  void push(T item) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      ++counts_.pushed;
      if (policy_ == OverflowPolicy::kKeepEvery && 2 * items_.size() >= capacity_) {
        if (++since_kept_ < keep_every_) {
          ++counts_.dropped_keep_every;
          return;
        }
      }
      since_kept_ = 0;
      if (items_.size() >= capacity_) {
        items_.pop_front();
        ++counts_.dropped_oldest;
      }
      items_.push_back(std::move(item));
      if (items_.size() > counts_.max_depth) counts_.max_depth = items_.size();
    }
    ready_.notify_one();
  }

  /// The oldest waiting cloud, waiting up to `timeout` for one; nothing if none came.
  std::optional<T> pop(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!ready_.wait_for(lock, timeout, [this] { return !items_.empty(); })) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    return item;
  }

  QueueCounts counts() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    QueueCounts c = counts_;
    c.depth = items_.size();
    c.capacity = capacity_;
    return c;
  }

 private:
  const std::size_t capacity_;
  const OverflowPolicy policy_;
  const int keep_every_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<T> items_;
  QueueCounts counts_;
  int since_kept_ = 0;
};

}  // namespace burrow::ros
