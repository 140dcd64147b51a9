#include <navee/core/thread_pool.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <vector>

namespace navee {
namespace {

TEST(ThreadPool, ParallelForCoversEveryIndexOnce) {
  for (int threads : {1, 2, 3, 5}) {
    ThreadPool pool(threads);
    for (int64_t n : {0, 1, 2, 7, 1000}) {
      std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
      pool.parallel_for(n, 1, [&](int64_t b, int64_t e) {
        for (int64_t i = b; i < e; ++i) hits[static_cast<size_t>(i)]++;
      });
      for (auto& h : hits) EXPECT_EQ(h.load(), 1) << "threads=" << threads << " n=" << n;
    }
  }
}

TEST(ThreadPool, RunCallsEveryThreadAndRepeats) {
  ThreadPool pool(3);
  for (int rep = 0; rep < 200; ++rep) {
    std::atomic<int> mask{0};
    pool.run([&](int t) { mask.fetch_or(1 << t); });
    ASSERT_EQ(mask.load(), 0b111);
  }
}

TEST(ThreadPool, RethrowsWorkerException) {
  ThreadPool pool(2);
  EXPECT_THROW(pool.run([](int t) {
    if (t == 1) throw std::runtime_error("boom");
  }),
               std::runtime_error);
  // The pool stays usable.
  std::atomic<int> n{0};
  pool.run([&](int) { n++; });
  EXPECT_EQ(n.load(), 2);
}

TEST(ThreadPool, ParallelForChunksRespectTheGrain) {
  ThreadPool pool(4);
  for (int64_t n : {3, 10, 17, 1000}) {
    std::mutex m;
    std::vector<std::pair<int64_t, int64_t>> chunks;
    pool.parallel_for(n, 5, [&](int64_t b, int64_t e) {
      std::lock_guard lock(m);
      chunks.emplace_back(b, e);
    });
    int64_t covered = 0;
    for (auto [b, e] : chunks) {
      covered += e - b;
      if (n >= 5) {
        EXPECT_GE(e - b, 5) << "n=" << n;
      }
    }
    EXPECT_EQ(covered, n);
    EXPECT_LE(static_cast<int64_t>(chunks.size()), std::max<int64_t>(1, n / 5)) << "n=" << n;
  }
}

// The balanced loop: every index once, ranges of at least the grain, in order, about
// kBalancedChunksPerThread per thread; a slow thread's share is taken by the others; exceptions reach
// the caller.
TEST(ThreadPool, BalancedParallelForCoversEveryIndexOnceInGrainSizedRanges) {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    for (int64_t n : {0, 1, 7, 16, 100, 4096}) {
      std::mutex m;
      std::vector<std::pair<int64_t, int64_t>> ranges;
      std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
      pool.parallel_for_balanced(n, 16, [&](int64_t b, int64_t e) {
        for (int64_t i = b; i < e; ++i) hits[static_cast<size_t>(i)]++;
        std::lock_guard lock(m);
        ranges.emplace_back(b, e);
      });
      for (auto& h : hits) ASSERT_EQ(h.load(), 1) << "threads=" << threads << " n=" << n;
      const int64_t most =
          std::max<int64_t>(1, std::min<int64_t>(threads * ThreadPool::kBalancedChunksPerThread, n / 16));
      if (n > 0) {
        EXPECT_LE(static_cast<int64_t>(ranges.size()), most) << "threads=" << threads << " n=" << n;
      }
      for (auto [b, e] : ranges) {
        if (n >= 16) {
          EXPECT_GE(e - b, 16) << "threads=" << threads << " n=" << n;
        }
      }
    }
  }
  // The first range stalls its thread for 50 ms: the other thread takes every remaining range, so the
  // loop does not wait on the stalled thread's static half (unless the worker never woke up at all, on
  // an oversubscribed machine, when the caller runs everything).
  ThreadPool pool(2);
  std::mutex m;
  std::vector<std::thread::id> ran_on;
  std::atomic<bool> stalled{false};
  pool.parallel_for_balanced(800, 16, [&](int64_t, int64_t) {
    if (!stalled.exchange(true)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::lock_guard lock(m);
    ran_on.push_back(std::this_thread::get_id());
  });
  ASSERT_EQ(static_cast<int64_t>(ran_on.size()), 2 * ThreadPool::kBalancedChunksPerThread);
  // The stalled range finishes last; its thread ran nothing else unless one thread ran everything.
  const std::thread::id slow = ran_on.back();
  const auto on_slow = std::count(ran_on.begin(), ran_on.end(), slow);
  EXPECT_TRUE(on_slow == 1 || on_slow == static_cast<int64_t>(ran_on.size()))
      << on_slow << " ranges on the stalled thread";
  EXPECT_THROW(pool.parallel_for_balanced(100, 1,
                                          [](int64_t b, int64_t) {
                                            if (b == 0) throw std::runtime_error("boom");
                                          }),
               std::runtime_error);
}

// Decode issues hundreds of tiny loops per token; with more threads than cores (as on CI) every one must
// still complete, and wake-ups after the workers have gone to sleep must not be lost.
TEST(ThreadPool, ManyTinyLoopsAndWakeAfterSleep) {
  ThreadPool pool(static_cast<int>(std::thread::hardware_concurrency()) + 2);
  std::atomic<int64_t> total{0};
  for (int rep = 0; rep < 2000; ++rep) pool.parallel_for(pool.size(), 1, [&](int64_t b, int64_t e) { total += e - b; });
  EXPECT_EQ(total.load(), 2000 * static_cast<int64_t>(pool.size()));
  for (int rep = 0; rep < 3; ++rep) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // longer than the spin budget: workers sleep
    std::atomic<int> mask{0};
    pool.run([&](int t) { mask.fetch_or(1 << t); });
    EXPECT_EQ(mask.load(), (1 << pool.size()) - 1);
  }
}

TEST(ThreadPool, RethrowsCallerThreadExceptionAfterWorkersFinish) {
  ThreadPool pool(3);
  std::atomic<int> finished{0};
  EXPECT_THROW(pool.run([&](int t) {
    if (t == 0) throw std::runtime_error("caller");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    finished++;
  }),
               std::runtime_error);
  EXPECT_EQ(finished.load(), 2);  // run() waited for the workers before rethrowing
}

TEST(ThreadPool, NestedRunFromAJobRunsInline) {
  ThreadPool pool(3);
  std::atomic<int> inner{0};
  pool.parallel_for(3, 1, [&](int64_t, int64_t) {
    pool.parallel_for(4, 1, [&](int64_t b, int64_t e) { inner += static_cast<int>(e - b); });
  });
  EXPECT_EQ(inner.load(), 12);
  std::atomic<int> after{0};
  pool.run([&](int) { after++; });  // the pool is still usable afterwards
  EXPECT_EQ(after.load(), 3);
}

}  // namespace
}  // namespace navee
