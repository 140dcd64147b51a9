// Non-matmul kernels of a llama block, per ISA (the benchmark argument; NAVEE_ISA caps it too):
// attention at a 512-token prefill and at one decode step over 544 cache rows (32 heads, 4 KV heads,
// head_dim 64, a TinyLlama-like shape), rms_norm and swiglu at the hidden (2048) and FFN (5632) widths,
// and the thread pool's cost for one empty parallel loop (decode issues ~200 per token).

#include <navee/core/thread_pool.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/kernels/ops.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace navee;

std::vector<float> random_floats(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
  std::vector<float> v(n);
  for (auto& x : v) x = dist(rng);
  return v;
}

// Runs the benchmark body under the ISA given as range(0); skips ISAs this CPU lacks.
class IsaScope {
 public:
  explicit IsaScope(benchmark::State& state) : saved_(active_isa()) {
    const auto isa = static_cast<Isa>(state.range(0));
    ok_ = isa_supported(isa);
    force_isa(isa);
    if (ok_) state.SetLabel(std::string(isa_name(isa)));
    else state.SkipWithError("ISA not supported on this CPU");
  }
  ~IsaScope() { force_isa(saved_); }
  IsaScope(const IsaScope&) = delete;
  IsaScope& operator=(const IsaScope&) = delete;
  bool ok() const { return ok_; }

 private:
  Isa saved_;
  bool ok_ = false;
};

void attention_case(benchmark::State& state, int64_t n_q, int64_t pos0) {
  IsaScope scope(state);
  if (!scope.ok()) return;
  ThreadPool pool(static_cast<int>(state.range(1)));  // range(1) threads; 0 = all cores
  const AttentionShape s{n_q, pos0, pos0 + n_q, 32, 4, 64, 0.125f};
  const auto q = random_floats(static_cast<size_t>(n_q * 32 * 64), 1);
  const auto k = random_floats(static_cast<size_t>(s.n_kv * 4 * 64), 2);
  const auto v = random_floats(static_cast<size_t>(s.n_kv * 4 * 64), 3);
  std::vector<float> out(q.size());
  for (auto _ : state) {
    attention(q.data(), k.data(), v.data(), out.data(), s, pool);
    benchmark::DoNotOptimize(out.data());
  }
  // Multiply-adds of q.k and p.v over the causal triangle.
  double pairs = 0;
  for (int64_t i = 0; i < n_q; ++i) pairs += static_cast<double>(pos0 + i + 1);
  state.counters["GFLOP/s"] = benchmark::Counter(pairs * 32 * 64 * 4, benchmark::Counter::kIsIterationInvariantRate,
                                                 benchmark::Counter::kIs1000);
  state.counters["threads"] = pool.size();
}

void BM_AttentionPrefill512(benchmark::State& state) { attention_case(state, 512, 0); }
void BM_AttentionDecode544(benchmark::State& state) { attention_case(state, 1, 543); }

void BM_RmsNorm(benchmark::State& state) {
  IsaScope scope(state);
  if (!scope.ok()) return;
  const auto n = static_cast<int64_t>(state.range(1));
  const auto x = random_floats(static_cast<size_t>(n), 4);
  const auto w = random_floats(static_cast<size_t>(n), 5);
  std::vector<float> out(static_cast<size_t>(n));
  for (auto _ : state) {
    rms_norm(x.data(), w.data(), n, 1e-5f, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(state.iterations() * n * 12);
}

void BM_Swiglu(benchmark::State& state) {
  IsaScope scope(state);
  if (!scope.ok()) return;
  const auto n = static_cast<int64_t>(state.range(1));
  const auto g = random_floats(static_cast<size_t>(n), 6);
  const auto u = random_floats(static_cast<size_t>(n), 7);
  std::vector<float> out(static_cast<size_t>(n));
  for (auto _ : state) {
    swiglu(g.data(), u.data(), n, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(state.iterations() * n * 12);
}

void BM_Softmax(benchmark::State& state) {
  IsaScope scope(state);
  if (!scope.ok()) return;
  const auto n = static_cast<int64_t>(state.range(1));
  const auto x = random_floats(static_cast<size_t>(n), 8);
  std::vector<float> y(x.size());
  for (auto _ : state) {
    y = x;
    softmax(y.data(), n);
    benchmark::DoNotOptimize(y.data());
  }
}

// Latency of one parallel loop with no work: the fixed cost every decode-step kernel pays.
void BM_ThreadPoolEmptyLoop(benchmark::State& state) {
  ThreadPool pool(0);
  for (auto _ : state) {
    pool.parallel_for(pool.size(), 1, [](int64_t b, int64_t e) { benchmark::DoNotOptimize(b + e); });
  }
  state.counters["threads"] = pool.size();
}

// Registered from main, not by static initialisers: which ISAs exist is only known once the CPU-feature
// table (another translation unit) has been initialised.
void register_benchmarks() {
  for (Isa isa : {Isa::Scalar, Isa::Avx2, Isa::Avx512, Isa::Neon}) {
    if (!isa_supported(isa)) continue;
    const int i = static_cast<int>(isa);
    // Arguments: ISA, threads (1 gives clean per-core numbers on a shared machine; 0 = every core).
    for (int threads : {1, 0}) {
      benchmark::RegisterBenchmark("BM_AttentionPrefill512", BM_AttentionPrefill512)
          ->Args({i, threads})->Unit(benchmark::kMillisecond)->UseRealTime();
      benchmark::RegisterBenchmark("BM_AttentionDecode544", BM_AttentionDecode544)
          ->Args({i, threads})->Unit(benchmark::kMicrosecond)->UseRealTime();
    }
    for (int n : {2048, 5632}) {
      benchmark::RegisterBenchmark("BM_RmsNorm", BM_RmsNorm)->Args({i, n});
      benchmark::RegisterBenchmark("BM_Swiglu", BM_Swiglu)->Args({i, n});
      benchmark::RegisterBenchmark("BM_Softmax", BM_Softmax)->Args({i, n});
    }
  }
  benchmark::RegisterBenchmark("BM_ThreadPoolEmptyLoop", BM_ThreadPoolEmptyLoop)->UseRealTime();
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_benchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
