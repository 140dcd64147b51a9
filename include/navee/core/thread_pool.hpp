#pragma once
// A fixed pool of worker threads for data-parallel loops. The calling thread takes part, so a pool of
// size 1 runs everything inline. Workers spin briefly before sleeping because decode issues thousands of
// small loops per second and a sleep/wake per loop would dominate.
// Each index of a loop runs exactly once, but not necessarily on its own thread: work not yet claimed
// by a worker is run by the caller (so an oversubscribed machine does not stall). One outside thread at a
// time may call run(); a nested call from inside a job runs inline.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace navee {

class ThreadPool {
 public:
  // n_threads <= 0 means std::thread::hardware_concurrency().
  explicit ThreadPool(int n_threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return n_threads_; }

  // Calls fn(i) once for each i in 0 .. size()-1 and returns when all have finished.
  // Exceptions thrown by fn are rethrown here (the first one).
  void run(const std::function<void(int thread_index)>& fn);

  // Splits [0, n) into contiguous chunks of at least `grain` items, one range per thread.
  void parallel_for(int64_t n, int64_t grain, const std::function<void(int64_t begin, int64_t end)>& fn);

  // The same items in about kBalancedChunksPerThread ranges per thread (each at least `grain` items),
  // handed out in order to whichever thread is free. For loops whose items cost alike but whose threads
  // do not run alike: memory-bound decode on a shared machine, where with one range each the faster
  // thread waits for the slower one on every matrix. Which thread runs a range varies from call to call,
  // so fn must not depend on it.
  static constexpr int64_t kBalancedChunksPerThread = 4;
  void parallel_for_balanced(int64_t n, int64_t grain, const std::function<void(int64_t begin, int64_t end)>& fn);

 private:
  void worker_loop(int index);

  int n_threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  const std::function<void(int)>* job_ = nullptr;
  std::atomic<uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  std::exception_ptr error_;
  std::mutex error_mutex_;
};

}  // namespace navee
