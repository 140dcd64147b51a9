// The realtime input queue (frame_queue.hpp): never past its capacity, the oldest waiting frame displaced
// by a newer one (the newest wins), every frame accounted for exactly once (popped or displaced), and a
// clean shutdown.

#include <navee/runtime/frame_queue.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <memory>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

namespace {

using navee::runtime::LatestFrameQueue;

TEST(LatestFrameQueue, FullQueueDisplacesTheOldest) {
  LatestFrameQueue<int> q(3);
  EXPECT_EQ(q.capacity(), 3U);
  EXPECT_EQ(q.push(1), std::nullopt);
  EXPECT_EQ(q.push(2), std::nullopt);
  EXPECT_EQ(q.push(3), std::nullopt);
  EXPECT_EQ(q.size(), 3U);
  EXPECT_EQ(q.push(4), std::optional<int>(1));
  EXPECT_EQ(q.push(5), std::optional<int>(2));
  EXPECT_EQ(q.size(), 3U);
  EXPECT_EQ(q.max_size_seen(), 3U);
  EXPECT_EQ(q.pop(), std::optional<int>(3));
  EXPECT_EQ(q.push(6), std::nullopt) << "a slot was free again";
  EXPECT_EQ(q.push(7), std::optional<int>(4));
  EXPECT_EQ(q.pop(), std::optional<int>(5));
  EXPECT_EQ(q.pop(), std::optional<int>(6));
  EXPECT_EQ(q.pop(), std::optional<int>(7)) << "the last pushed frame is the one that runs";
  EXPECT_EQ(q.size(), 0U);
  EXPECT_EQ(q.max_size_seen(), 3U);
}

TEST(LatestFrameQueue, CapacityZeroIsTreatedAsOne) {
  LatestFrameQueue<int> q(0);
  EXPECT_EQ(q.capacity(), 1U);
  EXPECT_EQ(q.push(10), std::nullopt);
  EXPECT_EQ(q.push(11), std::optional<int>(10));
  EXPECT_EQ(q.push(12), std::optional<int>(11));
  EXPECT_EQ(q.size(), 1U);
  EXPECT_EQ(q.max_size_seen(), 1U);
  EXPECT_EQ(q.pop(), std::optional<int>(12));
  EXPECT_EQ(q.size(), 0U);
}

TEST(LatestFrameQueue, PopDrainsThenReturnsNulloptAfterClose) {
  LatestFrameQueue<int> q(4);
  q.push(1);
  q.push(2);
  q.close();
  EXPECT_EQ(q.pop(), std::optional<int>(1)) << "frames queued before close() still run";
  EXPECT_EQ(q.pop(), std::optional<int>(2));
  EXPECT_EQ(q.pop(), std::nullopt);
  EXPECT_EQ(q.pop(), std::nullopt) << "and stays so";
}

TEST(LatestFrameQueue, PushAfterCloseIsRefusedAndReturnsTheItem) {
  LatestFrameQueue<std::unique_ptr<int>> q(2);
  EXPECT_FALSE(q.push(std::make_unique<int>(1)).has_value());
  q.close();
  auto item = std::make_unique<int>(42);
  int* const raw = item.get();
  std::optional<std::unique_ptr<int>> back = q.push(std::move(item));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->get(), raw) << "the very item handed in comes back";
  EXPECT_EQ(q.size(), 1U) << "the refused item was not queued";
  auto first = q.pop();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(**first, 1);
  EXPECT_EQ(q.pop(), std::nullopt);
}

TEST(LatestFrameQueue, CloseWakesABlockedConsumer) {
  LatestFrameQueue<int> q(1);
  std::atomic<bool> done{false};
  std::optional<int> got = 7;
  std::thread consumer([&] {
    got = q.pop();
    done = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(done.load()) << "pop waits while the queue is open and empty";
  q.close();
  consumer.join();
  EXPECT_TRUE(done.load());
  EXPECT_EQ(got, std::nullopt);
}

TEST(LatestFrameQueue, PopWaitsForAPush) {
  LatestFrameQueue<int> q(2);
  std::optional<int> got;
  std::thread consumer([&] { got = q.pop(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  q.push(5);
  consumer.join();
  EXPECT_EQ(got, std::optional<int>(5));
}

// A fast producer and a slow consumer: the queue stays within its capacity, and every frame is either
// popped or displaced, exactly once, the displaced always the oldest waiting.
TEST(LatestFrameQueue, FastProducerSlowConsumerLosesNothingAndNeverOverflows) {
  constexpr int kItems = 10000;
  constexpr size_t kCapacity = 4;
  LatestFrameQueue<int> q(kCapacity);

  std::vector<int> popped;
  std::atomic<size_t> consumer_max_size{0};
  std::thread consumer([&] {
    while (auto item = q.pop()) {
      popped.push_back(*item);
      const size_t s = q.size();
      if (s > consumer_max_size) consumer_max_size = s;
      std::this_thread::sleep_for(std::chrono::microseconds(20));  // slower than the producer
    }
  });

  std::vector<std::pair<int, int>> displaced;  // (displaced item, the push that displaced it)
  size_t producer_max_size = 0;
  for (int i = 0; i < kItems; ++i) {
    if (auto d = q.push(i)) displaced.emplace_back(*d, i);
    producer_max_size = std::max(producer_max_size, q.size());
  }
  q.close();
  consumer.join();

  EXPECT_LE(producer_max_size, kCapacity);
  EXPECT_LE(consumer_max_size.load(), kCapacity);
  EXPECT_EQ(q.max_size_seen(), kCapacity) << "a fast producer fills the queue";
  EXPECT_EQ(q.size(), 0U);
  EXPECT_FALSE(displaced.empty()) << "a slow consumer makes the queue displace frames";
  ASSERT_FALSE(popped.empty());
  EXPECT_EQ(popped.back(), kItems - 1) << "newest wins: the last pushed frame is never displaced";

  // Exactly once: every item in popped or displaced, none in both, none twice.
  std::vector<int> seen(kItems, 0);
  for (const int v : popped) {
    ASSERT_GE(v, 0);
    ASSERT_LT(v, kItems);
    ++seen[static_cast<size_t>(v)];
  }
  for (const auto& [v, by] : displaced) {
    ASSERT_GE(v, 0);
    ASSERT_LT(v, kItems);
    ++seen[static_cast<size_t>(v)];
  }
  for (int i = 0; i < kItems; ++i) ASSERT_EQ(seen[static_cast<size_t>(i)], 1) << "item " << i;
  EXPECT_EQ(popped.size() + displaced.size(), static_cast<size_t>(kItems));

  // FIFO order on both sides, and the displaced one is the oldest of a full queue: pushed at least
  // `capacity` pushes before the push that displaced it (a newer one would be fewer pushes back).
  for (size_t k = 1; k < popped.size(); ++k) ASSERT_LT(popped[k - 1], popped[k]) << "pop " << k;
  for (size_t k = 0; k < displaced.size(); ++k) {
    const auto [v, by] = displaced[k];
    ASSERT_GE(by - v, static_cast<int>(kCapacity)) << "push " << by << " displaced " << v;
    if (k > 0) {
      ASSERT_LT(displaced[k - 1].first, v);
    }
  }
}

}  // namespace
