#include <navee/core/thread_pool.hpp>

#include <algorithm>
#include <chrono>

namespace navee {

namespace {

// Waiting has three stages. Pure spinning catches the next loop of a decode step within nanoseconds;
// after kSpinOnly the waiter also yields its core each round, so that on an oversubscribed machine (CI, a
// shared box, more pool threads than free cores) the thread it waits for can run instead of being starved
// by the spinner; after kSpinBudget an idle worker sleeps on the condition variable. The limits are
// times, not iteration counts, because a pause instruction costs 10 to 140 cycles depending on the CPU.
constexpr auto kSpinOnly = std::chrono::microseconds(50);
constexpr auto kSpinBudget = std::chrono::microseconds(2000);
constexpr int kPollsPerClockRead = 64;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// Spins (then spins and yields) until done() or until `budget` has passed; returns done().
template <typename Done>
bool spin_until(Done done, std::chrono::steady_clock::duration budget) {
  const auto start = std::chrono::steady_clock::now();
  bool yielding = false;
  for (;;) {
    for (int i = 0; i < kPollsPerClockRead; ++i) {
      if (done()) return true;
      if (yielding) std::this_thread::yield();
      else cpu_relax();
    }
    const auto waited = std::chrono::steady_clock::now() - start;
    if (waited >= budget) return done();
    yielding = waited >= kSpinOnly;
  }
}

// pending_ packs two counts of the current job into one atomic, so that claiming and finishing need
// no further state: bits 0..15 = indices not yet claimed (index u is claimed by lowering the count from
// u to u-1; index 0 belongs to the caller), bits 16.. = indices not yet finished. Any thread may run any
// index: a caller whose workers are descheduled (an oversubscribed machine) runs their indices itself
// instead of waiting for the scheduler, and a worker that wakes late finds nothing left to claim.
constexpr int kUnclaimedBits = 16;
constexpr int kUnclaimedMask = (1 << kUnclaimedBits) - 1;
constexpr int kMaxThreads = 4096;  // far below the packing limit of 32767

bool claim(std::atomic<int>& pending, int& index) {
  int v = pending.load(std::memory_order_acquire);
  while ((v & kUnclaimedMask) != 0) {
    if (pending.compare_exchange_weak(v, v - 1, std::memory_order_acq_rel, std::memory_order_acquire)) {
      index = v & kUnclaimedMask;
      return true;
    }
  }
  return false;
}

void finish(std::atomic<int>& pending) { pending.fetch_sub(1 << kUnclaimedBits, std::memory_order_acq_rel); }

// Set while this thread runs a job of some pool. A kernel that calls run() from inside a job (nested
// parallelism) gets its indices run inline: handing them to the pool would overwrite the job that is
// still running and hang. (Per-thread state, not shared: the style's one-global rule is about shared state.)
thread_local bool t_inside_job = false;

class InsideJob {
 public:
  InsideJob() : saved_(t_inside_job) { t_inside_job = true; }
  ~InsideJob() { t_inside_job = saved_; }
  InsideJob(const InsideJob&) = delete;
  InsideJob& operator=(const InsideJob&) = delete;

 private:
  bool saved_;
};

}  // namespace

ThreadPool::ThreadPool(int n_threads) {
  if (n_threads <= 0) n_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  n_threads_ = std::min(n_threads, kMaxThreads);
  workers_.reserve(static_cast<size_t>(n_threads_ - 1));
  for (int i = 1; i < n_threads_; ++i) workers_.emplace_back([this] { worker_loop(0); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_.store(true);
    generation_.fetch_add(1);
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

// Indices are claimed, not assigned, so the worker's own number is unused (see `claim`).
void ThreadPool::worker_loop(int /*unused*/) {
  uint64_t seen = 0;
  for (;;) {
    // Spin first: the next job usually arrives within microseconds during decode.
    const bool woke = spin_until([&] { return generation_.load(std::memory_order_acquire) != seen; }, kSpinBudget);
    if (!woke) {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load() != seen; });
    }
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load()) return;
    int index = 0;
    while (claim(pending_, index)) {
      // job_ is read only after a successful claim: the claim's acquire orders it after run() set it.
      InsideJob inside;
      try {
        (*job_)(index);
      } catch (...) {
        std::lock_guard lock(error_mutex_);
        if (!error_) error_ = std::current_exception();
      }
      finish(pending_);
    }
  }
}

void ThreadPool::run(const std::function<void(int)>& fn) {
  if (n_threads_ == 1) {
    fn(0);
    return;
  }
  if (t_inside_job) {
    for (int i = 0; i < n_threads_; ++i) fn(i);
    return;
  }
  InsideJob inside;
  error_ = nullptr;
  job_ = &fn;
  const int others = n_threads_ - 1;
  pending_.store((others << kUnclaimedBits) | others, std::memory_order_release);
  {
    std::lock_guard lock(mutex_);
    generation_.fetch_add(1, std::memory_order_acq_rel);
  }
  wake_.notify_all();
  std::exception_ptr own;
  try {
    fn(0);
  } catch (...) {
    own = std::current_exception();
  }
  // Run whatever the workers have not picked up yet, then wait for the ones they are running.
  int index = 0;
  while (claim(pending_, index)) {
    try {
      fn(index);
    } catch (...) {
      std::lock_guard lock(error_mutex_);
      if (!error_) error_ = std::current_exception();
    }
    finish(pending_);
  }
  while (!spin_until([&] { return pending_.load(std::memory_order_acquire) == 0; }, kSpinBudget)) {
  }
  job_ = nullptr;
  if (own) std::rethrow_exception(own);
  if (error_) std::rethrow_exception(error_);
}

void ThreadPool::parallel_for(int64_t n, int64_t grain, const std::function<void(int64_t, int64_t)>& fn) {
  if (n <= 0) return;
  grain = std::max<int64_t>(1, grain);
  // Every chunk gets at least `grain` items (so fewer chunks than threads for small n).
  const int64_t chunks = std::min<int64_t>(n_threads_, std::max<int64_t>(1, n / grain));
  if (chunks <= 1) {
    fn(0, n);
    return;
  }
  // One pointer captured, so the std::function built for run() fits its small-object buffer and this
  // call does not allocate (it runs ~200 times per decoded token).
  struct Split {
    int64_t n, chunks;
    const std::function<void(int64_t, int64_t)>* fn;
  } split{n, chunks, &fn};
  const Split* sp = &split;
  run([sp](int t) {
    if (t >= sp->chunks) return;
    const int64_t begin = sp->n * t / sp->chunks;
    const int64_t end = sp->n * (t + 1) / sp->chunks;
    if (begin < end) (*sp->fn)(begin, end);
  });
}

void ThreadPool::parallel_for_balanced(int64_t n, int64_t grain, const std::function<void(int64_t, int64_t)>& fn) {
  if (n <= 0) return;
  grain = std::max<int64_t>(1, grain);
  const int64_t chunks = std::min<int64_t>(n_threads_ * kBalancedChunksPerThread, std::max<int64_t>(1, n / grain));
  if (chunks <= 1 || n_threads_ == 1) {
    fn(0, n);
    return;
  }
  std::atomic<int64_t> next{0};
  struct Split {
    int64_t n, chunks;
    std::atomic<int64_t>* next;
    const std::function<void(int64_t, int64_t)>* fn;
  } split{n, chunks, &next, &fn};
  const Split* sp = &split;
  run([sp](int) {
    for (int64_t c = sp->next->fetch_add(1, std::memory_order_relaxed); c < sp->chunks;
         c = sp->next->fetch_add(1, std::memory_order_relaxed)) {
      const int64_t begin = sp->n * c / sp->chunks, end = sp->n * (c + 1) / sp->chunks;
      if (begin < end) (*sp->fn)(begin, end);
    }
  });
}

}  // namespace navee
