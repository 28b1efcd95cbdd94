#pragma once
// A bounded first-in, first-out queue between one producer thread and one consumer thread:
// the hand-over of the video source's prefetching thread, of the pipeline's tracking stage
// and of its measure lanes (framework/io/video_source.cc, framework/pipeline/pipeline.cc).
//
// A producer that found the queue full sleeps until the consumer has taken it down to half
// (capacity / 2), not until the first free place: it then fills several places at a time,
// and the consumer, usually the busier thread, wakes it once every few items instead of at
// every one (each wake-up is a system call in the consumer's thread). Each side is woken
// only when the other is waiting.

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

  // Producer: appends `item`; when the queue is full, first waits until it is down to half
  // (above). Returns false, without appending it, once the consumer has abandoned the queue.
  bool Push(T item) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (items_.size() >= capacity_ && !abandoned_) {
      producer_waiting_ = true;
      not_full_.wait(lock, [this] { return items_.size() <= capacity_ / 2 || abandoned_; });
      producer_waiting_ = false;
    }
    if (abandoned_) return false;
    items_.push_back(std::move(item));
    const bool wake = consumer_waiting_;
    lock.unlock();
    if (wake) not_empty_.notify_one();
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
    not_empty_.notify_all();
  }

  // Consumer: takes the oldest item into *out, waiting for one; false when the producer has
  // finished and every item is taken (after rethrowing its error, if it gave one). What the
  // producer wrote before Finish is visible to the consumer once Pop returns false.
  bool Pop(T* out) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (items_.empty() && !finished_) {
      consumer_waiting_ = true;
      not_empty_.wait(lock, [this] { return !items_.empty() || finished_; });
      consumer_waiting_ = false;
    }
    if (items_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return false;
    }
    *out = std::move(items_.front());
    items_.pop_front();
    const bool wake = producer_waiting_ && items_.size() <= capacity_ / 2;
    lock.unlock();
    if (wake) not_full_.notify_one();
    return true;
  }

  // Consumer: takes nothing more; a waiting or later Push returns false.
  void Abandon() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      abandoned_ = true;
    }
    not_full_.notify_all();
  }

 private:
  const size_t capacity_;
  std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> items_;
  bool finished_ = false, abandoned_ = false;
  bool consumer_waiting_ = false, producer_waiting_ = false;  // in Pop's, Push's wait
  std::exception_ptr error_;
};

}  // namespace hemiface
