// Matrix-product kernels on the TinyLlama-1.1B shapes (attention 2048x2048, FFN 5632x2048 / 2048x5632,
// head 32000x2048) for decode (1 token) and prefill (64 tokens), 2 threads by default (NAVEE_BENCH_THREADS).
// Counters: GFLOP/s (2 * rows * cols * tokens per product) and, for decode, the weight bytes streamed
// per second (decode is memory-bound). NAVEE_ISA=scalar|avx2|avx512|neon picks the path;
// NAVEE_GEMM=off|avx2|avx512bw|vnni caps the interleaved prefill GEMM (src/kernels/gemm_q8.hpp; off: the
// vec_dot tile kernels, i.e. the path before it, for side-by-side runs). With
// NAVEE_BENCH_THREADS=1 the rates are per CPU second of the calling thread.

#include <navee/core/dtype.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/kernels/matmul.hpp>

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

namespace {

using navee::DType;

int bench_threads() {
  const char* env = std::getenv("NAVEE_BENCH_THREADS");
  return env != nullptr ? std::atoi(env) : 2;
}

// Random blocks with small positive half scales (every quant bit pattern is a valid block); F16/BF16
// weights get random finite values.
std::vector<std::byte> random_weights(DType type, int64_t rows, int64_t cols) {
  std::vector<std::byte> data(navee::dtype_row_bytes(type, cols) * static_cast<size_t>(rows));
  std::mt19937 rng(42);
  if (type == DType::F16) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    auto* h = reinterpret_cast<uint16_t*>(data.data());
    for (size_t i = 0; i < data.size() / 2; ++i) h[i] = navee::f32_to_f16(u(rng));
    return data;
  }
  for (auto& b : data) b = static_cast<std::byte>(rng() & 0xFF);
  std::vector<size_t> halves;
  switch (type) {
    case DType::Q8_0: case DType::Q4_0: halves = {0}; break;
    case DType::Q4_K: halves = {0, 2}; break;
    case DType::Q6_K: halves = {208}; break;
    default: break;
  }
  const auto& info = navee::dtype_info(type);
  const uint16_t scale = navee::f32_to_f16(0.01f);
  for (size_t blk = 0; blk < data.size() / info.block_bytes; ++blk) {
    for (size_t off : halves) std::memcpy(data.data() + blk * info.block_bytes + off, &scale, 2);
  }
  return data;
}

void BM_matmul(benchmark::State& state, DType type) {
  const int64_t rows = state.range(0), cols = state.range(1), n_tokens = state.range(2);
  const auto data = random_weights(type, rows, cols);
  const navee::WeightMatrix w{type, data.data(), rows, cols};
  std::vector<float> x(static_cast<size_t>(cols * n_tokens));
  std::mt19937 rng(7);
  std::normal_distribution<float> nd;
  for (auto& v : x) v = nd(rng);
  std::vector<float> out(static_cast<size_t>(rows * n_tokens));
  navee::ThreadPool pool(bench_threads());
  for (auto _ : state) {
    navee::matmul(w, x.data(), n_tokens, out.data(), rows, pool);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  const double flops = 2.0 * static_cast<double>(rows * cols * n_tokens);
  state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GB/s"] = benchmark::Counter(static_cast<double>(data.size()) * 1e-9,
                                              benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::string(navee::dtype_name(type)) + " " + std::string(navee::isa_name(navee::active_isa())) +
                 " threads=" + std::to_string(pool.size()));
}

void shapes(benchmark::internal::Benchmark* b) {
  for (int64_t tokens : {1, 64}) {
    for (auto [rows, cols] : {std::pair<int64_t, int64_t>{2048, 2048}, {5632, 2048}, {2048, 5632}, {32000, 2048}}) {
      b->Args({rows, cols, tokens});
    }
  }
  b->ArgNames({"rows", "cols", "tokens"})->Unit(benchmark::kMicrosecond);
  // One thread runs inline, so its CPU time is the kernel's cost even on a loaded machine; with workers
  // only wall time counts them.
  if (bench_threads() > 1) b->UseRealTime();
}

BENCHMARK_CAPTURE(BM_matmul, q4_K, DType::Q4_K)->Apply(shapes);
BENCHMARK_CAPTURE(BM_matmul, q6_K, DType::Q6_K)->Apply(shapes);
BENCHMARK_CAPTURE(BM_matmul, q8_0, DType::Q8_0)->Apply(shapes);
BENCHMARK_CAPTURE(BM_matmul, q4_0, DType::Q4_0)->Apply(shapes);
BENCHMARK_CAPTURE(BM_matmul, f16, DType::F16)->Apply(shapes);

}  // namespace

BENCHMARK_MAIN();
