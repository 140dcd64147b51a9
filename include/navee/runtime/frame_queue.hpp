#pragma once
// The bounded input queue of the realtime runtime: frames wait here while one runs. It never grows past
// its capacity; when a frame arrives at a full queue the oldest waiting frame is displaced (returned to
// the caller, who records it as dropped): the newest frame wins, because a car acts on the latest view.

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

namespace navee::runtime {

template <typename T>
class LatestFrameQueue {
 public:
  explicit LatestFrameQueue(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  // Adds a frame; returns the one it displaced, if the queue was full. Refused (returned) after close().
  std::optional<T> push(T item) {
    std::optional<T> displaced;
    {
      std::lock_guard lock(mutex_);
      if (closed_) return item;
      if (items_.size() == capacity_) {
        displaced = std::move(items_.front());
        items_.pop_front();
      }
      items_.push_back(std::move(item));
      max_size_ = std::max(max_size_, items_.size());
    }
    ready_.notify_one();
    return displaced;
  }

  // Waits for a frame; nullopt once closed and empty.
  std::optional<T> pop() {
    std::unique_lock lock(mutex_);
    ready_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    return item;
  }

  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
  }

  size_t capacity() const { return capacity_; }
  size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }
  size_t max_size_seen() const {
    std::lock_guard lock(mutex_);
    return max_size_;
  }

 private:
  const size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<T> items_;
  size_t max_size_ = 0;
  bool closed_ = false;
};

}  // namespace navee::runtime
