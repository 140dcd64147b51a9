// The machine's own limits, measured here rather than taken from a data sheet, so that a kernel's speed
// can be read as a share of what the cores and memory can do on whichever machine the bench runs:
//   read bandwidth  every thread sums its own slice of a buffer far larger than the caches, with the
//                   baseline loop and with 512-bit loads where AVX-512 exists, the faster (GB/s);
//   f32 FMA peak    independent vfmadd chains in registers, 512-bit where AVX-512 exists (GFLOP/s);
//   int8 dot peak   independent vpdpbusd chains (AVX-512 VNNI), else AVX2's maddubs + madd + add, the
//                   sequence an int8 kernel without VNNI issues per 32 products (GOP/s, 2 ops per product).
// Each is the best of several short runs with all threads started together (a shared machine gives the
// best run the fewest interruptions). scripts/bench-peer reads the --json output.
//
//   bench_limits [--threads 1,2] [--mib 1024] [--json FILE]

#include <navee/core/error.hpp>
#include <navee/kernels/cpu_features.hpp>

#include "bench_machine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace {

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Runs body(thread) on n threads released together; returns the wall seconds of the slowest.
double timed_parallel(int n, const std::function<void(int)>& body) {
  std::atomic<int> ready{0};
  std::atomic<bool> go{false};
  std::vector<std::thread> ts;
  for (int t = 0; t < n; ++t)
    ts.emplace_back([&, t] {
      ready.fetch_add(1);
      while (!go.load(std::memory_order_acquire)) std::this_thread::yield();
      body(t);
    });
  while (ready.load() < n) std::this_thread::yield();
  const double t0 = now_s();
  go.store(true, std::memory_order_release);
  for (auto& t : ts) t.join();
  return now_s() - t0;
}

template <class F>
double best_of(int runs, F f) {
  double best = 0;
  for (int i = 0; i < runs; ++i) best = std::max(best, f());
  return best;
}

// Sum of a slice with 8 independent accumulators (vectorized by the compiler for the baseline ISA); the
// sum is returned so that the loads cannot be dropped.
uint64_t sum_slice(const uint64_t* p, size_t n) {
  uint64_t a[8] = {};
  size_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int k = 0; k < 8; ++k) a[k] += p[i + k];
  for (; i < n; ++i) a[0] += p[i];
  uint64_t s = 0;
  for (const uint64_t x : a) s += x;
  return s;
}

#if defined(__x86_64__)
// The same with 512-bit loads, four accumulators: one core reads more with the wide loads the kernels
// use (Zen 5: 29 against 24 GB/s measured with the baseline loop), so the limit must be measured with them.
__attribute__((target("avx512f"))) uint64_t sum_slice_avx512(const uint64_t* p, size_t n) {
  __m512i a[4] = {_mm512_setzero_si512(), _mm512_setzero_si512(), _mm512_setzero_si512(), _mm512_setzero_si512()};
  size_t i = 0;
  for (; i + 32 <= n; i += 32)
    for (int k = 0; k < 4; ++k) a[k] = _mm512_add_epi64(a[k], _mm512_loadu_si512(p + i + 8 * k));
  alignas(64) uint64_t lanes[8];  // not _mm512_reduce_add_epi64: see fma_avx512
  _mm512_store_si512(lanes, _mm512_add_epi64(_mm512_add_epi64(a[0], a[1]), _mm512_add_epi64(a[2], a[3])));
  uint64_t s = 0;
  for (const uint64_t x : lanes) s += x;
  for (; i < n; ++i) s += p[i];
  return s;
}
#endif

double read_bandwidth_with(int threads, const std::vector<uint64_t>& buf, uint64_t (*sum)(const uint64_t*, size_t)) {
  std::vector<uint64_t> sink(static_cast<size_t>(threads));
  const size_t per = buf.size() / static_cast<size_t>(threads);
  constexpr int kPasses = 3;
  const double gbs = best_of(5, [&] {
    const double s = timed_parallel(threads, [&](int t) {
      for (int p = 0; p < kPasses; ++p)
        sink[static_cast<size_t>(t)] += sum(buf.data() + static_cast<size_t>(t) * per, per);
    });
    return static_cast<double>(per * static_cast<size_t>(threads) * sizeof(uint64_t) * kPasses) / s * 1e-9;
  });
  if (std::find(sink.begin(), sink.end(), uint64_t{1}) != sink.end()) std::puts("");  // keeps sink alive
  return gbs;
}

// The faster of the baseline and the 512-bit loop (where the CPU has AVX-512).
double read_bandwidth_gbs(int threads, size_t bytes) {
  const size_t n = bytes / sizeof(uint64_t);
  std::vector<uint64_t> buf(n);
  for (size_t i = 0; i < n; ++i) buf[i] = i;
  double best = read_bandwidth_with(threads, buf, sum_slice);
#if defined(__x86_64__)
  if (navee::cpu_features().avx512f) best = std::max(best, read_bandwidth_with(threads, buf, sum_slice_avx512));
#endif
  return best;
}

#if defined(__x86_64__)
constexpr int64_t kIters = 50'000'000;

// 12 independent chains hide the FMA latency (4 cycles, 2 ports) on every x86 core we run on.
__attribute__((target("avx2,fma"))) float fma_avx2(int64_t iters) {
  __m256 acc[12];
  for (int k = 0; k < 12; ++k) acc[k] = _mm256_set1_ps(static_cast<float>(k) * 1e-3f);
  const __m256 a = _mm256_set1_ps(0.999999f), b = _mm256_set1_ps(1e-7f);
  for (int64_t i = 0; i < iters; ++i)
    for (int k = 0; k < 12; ++k) acc[k] = _mm256_fmadd_ps(acc[k], a, b);
  __m256 s = acc[0];
  for (int k = 1; k < 12; ++k) s = _mm256_add_ps(s, acc[k]);
  return _mm256_cvtss_f32(s);
}

__attribute__((target("avx512f"))) float fma_avx512(int64_t iters) {
  __m512 acc[12];
  for (int k = 0; k < 12; ++k) acc[k] = _mm512_set1_ps(static_cast<float>(k) * 1e-3f);
  const __m512 a = _mm512_set1_ps(0.999999f), b = _mm512_set1_ps(1e-7f);
  for (int64_t i = 0; i < iters; ++i)
    for (int k = 0; k < 12; ++k) acc[k] = _mm512_fmadd_ps(acc[k], a, b);
  __m512 s = acc[0];
  for (int k = 1; k < 12; ++k) s = _mm512_add_ps(s, acc[k]);
  // Stored and summed by hand: GCC 12 flags its own _mm512_reduce_* helpers as reading uninitialized
  // values when they are inlined into a target("avx512f") function (-Werror=uninitialized).
  alignas(64) float lanes[16];
  _mm512_store_ps(lanes, s);
  float sum = 0.0f;
  for (float v : lanes) sum += v;
  return sum;
}

// AVX2 int8: maddubs (u8 x s8 -> pairs summed to s16), madd with ones (-> s32), add: 32 products.
__attribute__((target("avx2"))) int dot_avx2(int64_t iters) {
  __m256i acc[6], u[6];
  for (int k = 0; k < 6; ++k) {
    acc[k] = _mm256_set1_epi32(k);
    u[k] = _mm256_set1_epi8(static_cast<char>(3 + k));
  }
  const __m256i s = _mm256_set1_epi8(-2), ones = _mm256_set1_epi16(1);
  for (int64_t i = 0; i < iters; ++i) {
    // The empty asm makes every u[k] "change" each iteration, so the products cannot be hoisted out of
    // the loop or shared between chains; it emits no instruction.
    for (int k = 0; k < 6; ++k) asm volatile("" : "+x"(u[k]));
    for (int k = 0; k < 6; ++k)
      acc[k] = _mm256_add_epi32(acc[k], _mm256_madd_epi16(_mm256_maddubs_epi16(u[k], s), ones));
  }
  __m256i t = acc[0];
  for (int k = 1; k < 6; ++k) t = _mm256_add_epi32(t, acc[k]);
  return _mm256_extract_epi32(t, 0);
}

// The same sequence 512 bits wide (AVX-512BW without VNNI, e.g. Skylake-SP): 64 products.
__attribute__((target("avx512f,avx512bw"))) int dot_avx512bw(int64_t iters) {
  __m512i acc[6], u[6];
  for (int k = 0; k < 6; ++k) {
    acc[k] = _mm512_set1_epi32(k);
    u[k] = _mm512_set1_epi8(static_cast<char>(3 + k));
  }
  const __m512i s = _mm512_set1_epi8(-2), ones = _mm512_set1_epi16(1);
  for (int64_t i = 0; i < iters; ++i) {
    for (int k = 0; k < 6; ++k) asm volatile("" : "+v"(u[k]));
    for (int k = 0; k < 6; ++k)
      acc[k] = _mm512_add_epi32(acc[k], _mm512_madd_epi16(_mm512_maddubs_epi16(u[k], s), ones));
  }
  __m512i t = acc[0];
  for (int k = 1; k < 6; ++k) t = _mm512_add_epi32(t, acc[k]);
  alignas(64) int32_t lanes[16];  // not _mm512_reduce_add_epi32: see fma_avx512
  _mm512_store_si512(lanes, t);
  int sum = 0;
  for (int32_t v : lanes) sum += v;
  return sum;
}

// AVX-512 VNNI: one vpdpbusd = 64 u8 x s8 products accumulated into 16 s32 lanes.
__attribute__((target("avx512f,avx512vnni"))) int dot_vnni512(int64_t iters) {
  __m512i acc[10];
  for (int k = 0; k < 10; ++k) acc[k] = _mm512_set1_epi32(k);
  const __m512i u = _mm512_set1_epi8(3), s = _mm512_set1_epi8(-2);
  for (int64_t i = 0; i < iters; ++i)
    for (int k = 0; k < 10; ++k) acc[k] = _mm512_dpbusd_epi32(acc[k], u, s);
  __m512i t = acc[0];
  for (int k = 1; k < 10; ++k) t = _mm512_add_epi32(t, acc[k]);
  alignas(64) int32_t lanes[16];  // not _mm512_reduce_add_epi32: see fma_avx512
  _mm512_store_si512(lanes, t);
  int sum = 0;
  for (int32_t v : lanes) sum += v;
  return sum;
}
#endif

struct Peak {
  std::string path;
  double value = 0;  // GFLOP/s or GOP/s
};

// ops_per_iter: arithmetic operations one iteration of the kernel performs (a product and a sum = 2).
template <class Kernel>
double peak_rate(int threads, Kernel kernel, double ops_per_iter, int64_t iters) {
  std::vector<double> sink(static_cast<size_t>(threads));
  const double rate = best_of(3, [&] {
    const double s = timed_parallel(threads, [&](int t) { sink[static_cast<size_t>(t)] += static_cast<double>(kernel(iters)); });
    return ops_per_iter * static_cast<double>(iters) * threads / s * 1e-9;
  });
  if (std::find(sink.begin(), sink.end(), 1.2345) != sink.end()) std::puts("");
  return rate;
}

// The fastest path the CPU has, each measured (a wider one is not always faster).
Peak fma_peak(int threads) {
  Peak best{"none", 0};
#if defined(__x86_64__)
  const auto& f = navee::cpu_features();
  auto consider = [&](const char* path, double rate) {
    if (rate > best.value) best = {path, rate};
  };
  if (f.avx2 && f.fma) consider("avx2 fma", peak_rate(threads, fma_avx2, 12 * 8 * 2, kIters));
  if (f.avx512f) consider("avx512 fma", peak_rate(threads, fma_avx512, 12 * 16 * 2, kIters));
#endif
  (void)threads;
  return best;
}

// Likewise for int8 products.
Peak int8_peak(int threads) {
  Peak best{"none", 0};
#if defined(__x86_64__)
  const auto& f = navee::cpu_features();
  auto consider = [&](const char* path, double rate) {
    if (rate > best.value) best = {path, rate};
  };
  if (f.avx2) consider("avx2 maddubs+madd", peak_rate(threads, dot_avx2, 6 * 32 * 2, kIters));
  if (f.avx512f && f.avx512bw) consider("avx512 maddubs+madd", peak_rate(threads, dot_avx512bw, 6 * 64 * 2, kIters));
  if (f.avx512f && f.avx512vnni) consider("avx512 vpdpbusd", peak_rate(threads, dot_vnni512, 10 * 64 * 2, kIters));
#endif
  (void)threads;
  return best;
}

std::vector<int> parse_threads(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    const int t = std::atoi(item.c_str());
    if (t < 1) navee::fail("--threads: '{}' is not a thread count >= 1", item);
    out.push_back(t);
  }
  if (out.empty()) navee::fail("--threads: no thread count given");
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::vector<int> threads{1, 2};
    size_t mib = 1024;
    std::string json;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        std::puts("bench_limits [--threads 1,2] [--mib 1024] [--json FILE]: read bandwidth, f32 FMA and int8 dot peaks");
        return 0;
      }
      if (i + 1 >= argc) navee::fail("{}: missing value (see --help)", a);
      const std::string v = argv[++i];
      if (a == "--threads") threads = parse_threads(v);
      else if (a == "--mib") mib = static_cast<size_t>(std::max(64, std::atoi(v.c_str())));
      else if (a == "--json") json = v;
      else navee::fail("unknown option '{}' (see --help)", a);
    }
    std::printf("machine limits, %s; cpu %s\n", navee::bench::utc_now().c_str(), navee::bench::cpu_model_name().c_str());
    std::printf("%8s %14s %18s %22s\n", "threads", "read GB/s", "f32 FMA GFLOP/s", "int8 dot GOP/s");
    std::string rows;
    for (const int t : threads) {
      const double bw = read_bandwidth_gbs(t, mib << 20);
      const Peak fma = fma_peak(t);
      const Peak dot = int8_peak(t);
      std::printf("%8d %14.1f %18.1f %22.1f   (%s; %s)\n", t, bw, fma.value, dot.value, fma.path.c_str(), dot.path.c_str());
      std::fflush(stdout);
      rows += fmt::format(
          "{}{{\"threads\": {}, \"read_gbs\": {:.2f}, \"fma_gflops\": {:.1f}, \"fma_path\": \"{}\", "
          "\"int8_gops\": {:.1f}, \"int8_path\": \"{}\"}}",
          rows.empty() ? "" : ",\n  ", t, bw, fma.value, fma.path, dot.value, dot.path);
    }
    if (!json.empty()) {
      std::ofstream out(json);
      out << fmt::format("{{\"date\": \"{}\", \"limits\": [\n  {}\n]}}\n", navee::bench::utc_now(), rows);
      if (!out.flush()) navee::fail("{}: write failed", json);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_limits: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
