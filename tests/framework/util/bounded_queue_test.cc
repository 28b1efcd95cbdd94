// framework/util/bounded_queue.h: order, the wait while full and until half empty, the producer's
// error after its items, and abandonment releasing a waiting producer.

#include "framework/util/bounded_queue.h"

#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace hemiface {
namespace {

using namespace std::chrono_literals;

// A thread that pushes 0, 1, ..., n - 1 into `queue`, counting each in `pushed`, then finishes it.
std::thread CountingProducer(BoundedQueue<int>* queue, int n, std::atomic<int>* pushed) {
  return std::thread([=] {
    for (int i = 0; i < n; ++i) {
      queue->Push(i);
      ++*pushed;
    }
    queue->Finish();
  });
}

TEST_CASE("bounded queue: items arrive in order across threads, then the end") {
  BoundedQueue<int> queue(3);
  std::thread producer([&] {
    for (int i = 0; i < 1000; ++i) REQUIRE(queue.Push(i));
    queue.Finish();
  });
  std::vector<int> got;
  int item = -1;
  while (queue.Pop(&item)) got.push_back(item);
  producer.join();
  REQUIRE(got.size() == 1000);
  for (int i = 0; i < 1000; ++i) CHECK(got[static_cast<size_t>(i)] == i);
  CHECK_FALSE(queue.Pop(&item));  // the end stays the end
}

TEST_CASE("bounded queue: the producer waits while it is full") {
  BoundedQueue<int> queue(2);
  std::atomic<int> pushed{0};
  std::thread producer = CountingProducer(&queue, 5, &pushed);
  std::this_thread::sleep_for(100ms);
  CHECK(pushed == 2);  // the third waits for room
  int item = -1;
  REQUIRE(queue.Pop(&item));
  CHECK(item == 0);
  while (queue.Pop(&item)) {
  }
  producer.join();
  CHECK(pushed == 5);
}

TEST_CASE("bounded queue: a producer that found it full goes on once it is down to half") {
  BoundedQueue<int> queue(4);
  std::atomic<int> pushed{0};
  std::thread producer = CountingProducer(&queue, 8, &pushed);
  for (int waited = 0; pushed < 4 && waited < 500; ++waited) std::this_thread::sleep_for(10ms);
  std::this_thread::sleep_for(100ms);
  REQUIRE(pushed == 4);
  int item = -1;
  REQUIRE(queue.Pop(&item));
  std::this_thread::sleep_for(100ms);
  CHECK(pushed == 4);  // three left: above half, the producer sleeps on
  REQUIRE(queue.Pop(&item));
  // Two left: it wakes and fills the queue again (waited for up to 5 s on a busy machine).
  for (int waited = 0; pushed < 6 && waited < 500; ++waited) std::this_thread::sleep_for(10ms);
  CHECK(pushed == 6);
  std::vector<int> got = {0, 1};
  while (queue.Pop(&item)) got.push_back(item);
  producer.join();
  CHECK(got == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7});
}

TEST_CASE("bounded queue: the producer's error comes after its items") {
  BoundedQueue<std::string> queue(4);
  REQUIRE(queue.Push("a"));
  REQUIRE(queue.Push("b"));
  queue.Finish(std::make_exception_ptr(std::runtime_error("decoder failed")));
  std::string item;
  REQUIRE(queue.Pop(&item));
  CHECK(item == "a");
  REQUIRE(queue.Pop(&item));
  CHECK(item == "b");
  CHECK_THROWS_WITH_AS(queue.Pop(&item), "decoder failed", std::runtime_error);
}

TEST_CASE("bounded queue: abandoning it releases a waiting producer, and later pushes are refused") {
  BoundedQueue<int> queue(1);
  REQUIRE(queue.Push(1));
  std::atomic<int> result{-1};
  std::thread producer([&] { result = queue.Push(2) ? 1 : 0; });  // waits: the queue is full
  std::this_thread::sleep_for(50ms);
  CHECK(result == -1);
  queue.Abandon();
  producer.join();
  CHECK(result == 0);
  CHECK_FALSE(queue.Push(3));
}

}  // namespace
}  // namespace hemiface
