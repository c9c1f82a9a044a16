// A bounded multi-producer/single-consumer queue between the recorder's DDS
// reader thread and its file writer thread. Never blocks the producer: when
// full, TryPush refuses the item and counts it as dropped (the recorder must
// not stall DDS delivery; a drop is made visible instead of hidden in a
// reader history overwrite).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace rockex::recorder {

template <class T>
class BoundedQueue {
 public:
  // Throws std::invalid_argument when capacity is 0.
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {
    if (capacity == 0) throw std::invalid_argument("BoundedQueue: capacity must be > 0");
  }

  // False (and dropped() + 1) when full or closed.
  bool TryPush(T item) {
    {
      std::lock_guard lock(mutex_);
      if (closed_ || items_.size() >= capacity_) {
        ++dropped_;
        return false;
      }
      items_.push_back(std::move(item));
      if (items_.size() > high_water_) high_water_ = items_.size();
    }
    ready_.notify_one();
    return true;
  }

  // Moves up to `max` items into `out` (appended), waiting up to `timeout`
  // for the first one. Returns how many were moved; 0 on timeout, or when
  // closed and empty.
  std::size_t PopBatch(std::vector<T>& out, std::size_t max, std::chrono::nanoseconds timeout) {
    std::unique_lock lock(mutex_);
    if (items_.empty() && !closed_) ready_.wait_for(lock, timeout, [&] { return !items_.empty() || closed_; });
    std::size_t n = 0;
    while (!items_.empty() && n < max) {
      out.push_back(std::move(items_.front()));
      items_.pop_front();
      ++n;
    }
    return n;
  }

  // No more pushes; PopBatch drains what is left, then returns 0 at once.
  void Close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
  }

  bool closed() const {
    std::lock_guard lock(mutex_);
    return closed_;
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }
  std::size_t capacity() const { return capacity_; }
  uint64_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }
  // Largest size reached so far.
  std::size_t high_water() const {
    std::lock_guard lock(mutex_);
    return high_water_;
  }

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<T> items_;
  bool closed_ = false;
  uint64_t dropped_ = 0;
  std::size_t high_water_ = 0;
};

}  // namespace rockex::recorder
