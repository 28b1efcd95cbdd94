#pragma once
// A bounded first-in, first-out queue between one producer thread and one consumer thread:
// the hand-over of the video source's prefetching thread, of the pipeline's tracking stage
// and of its measure lanes (framework/video_source.cc, framework/pipeline.cc).

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <utility>

namespace hemiface {

template <typename T>
class BoundedQueue {
 public:
  // requires: capacity >= 1.
  explicit BoundedQueue(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}
  BoundedQueue(const BoundedQueue&) = delete;
  BoundedQueue& operator=(const BoundedQueue&) = delete;

  // Producer: appends `item`, waiting while the queue is full. Returns false, without
  // appending it, once the consumer has abandoned the queue.
  bool Push(T item) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return items_.size() < capacity_ || abandoned_; });
      if (abandoned_) return false;
      items_.push_back(std::move(item));
    }
    changed_.notify_all();
    return true;
  }

  // Producer: there are no more items. A non-null `error` is rethrown by Pop once the items
  // before it have been taken.
  void Finish(std::exception_ptr error = nullptr) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_ = true;
      error_ = std::move(error);
    }
    changed_.notify_all();
  }

  // Consumer: takes the oldest item into *out, waiting for one; false when the producer has
  // finished and every item is taken (after rethrowing its error, if it gave one). What the
  // producer wrote before Finish is visible to the consumer once Pop returns false.
  bool Pop(T* out) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !items_.empty() || finished_; });
    if (items_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return false;
    }
    *out = std::move(items_.front());
    items_.pop_front();
    lock.unlock();
    changed_.notify_all();
    return true;
  }

  // Consumer: takes nothing more; a waiting or later Push returns false.
  void Abandon() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      abandoned_ = true;
    }
    changed_.notify_all();
  }

 private:
  const size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<T> items_;
  bool finished_ = false, abandoned_ = false;
  std::exception_ptr error_;
};

}  // namespace hemiface
