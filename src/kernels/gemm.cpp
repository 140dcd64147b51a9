// The packed GEMM's driver (include/navee/kernels/gemm.hpp; the loops per ISA are in gemm_kernel.hpp).
//
// Blocking (BLIS order): activations are packed once into panels of MR tokens x all columns. Threads take
// blocks of kBlockOutputs weight rows; per block and per kc columns the weights are converted and packed
// ([k][NR] per NR outputs, kKcFloats floats = 16 KiB per micro-panel, so one stays in L1), then each
// micro-panel meets every token panel (the kc slice of all token panels sits in L2). The next kc block
// resumes every output's FMA chain from C.
#include <navee/core/error.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/kernels/gemm.hpp>

#include "kernels/gemm_kernel.hpp"

#include <algorithm>
#include <vector>

namespace navee {

namespace {

using kernels::ActRounding;
using kernels::GemmKernels;

constexpr int64_t kKcFloats = 4096;      // one B micro-panel: kc x NR floats
constexpr int64_t kBlockOutputs = 128;   // weight rows per work item
// Fewer tokens than this: the matrix-vector style kernels of matmul() win (no packing to amortise).
constexpr int64_t kMinTokens = 16;

bool dense_type(DType t) { return t == DType::F16 || t == DType::BF16 || t == DType::F32; }

}  // namespace

namespace kernels {

// The GEMM path for the active ISA, or null where matmul() is the better (or only) choice. AVX-512F is
// taken whenever the CPU has it and nobody capped the ISA below the best one: navee's `avx512` table also
// needs VNNI and BF16, which this kernel does not use.
const GemmKernels* gemm_kernels_active() {
#if defined(__x86_64__)
  static const GemmKernels avx512 = gemm_kernels_avx512();
  static const GemmKernels avx2 = gemm_kernels_avx2();
  const CpuFeatures& f = cpu_features();
  const bool has512 = f.avx512f && f.avx512bw && f.avx512vl && f.avx512dq && f.fma && f.f16c;
  const Isa isa = active_isa();
  if (isa == Isa::Avx512 || (isa == Isa::Avx2 && best_isa() == Isa::Avx2 && has512)) return &avx512;
  if (isa == Isa::Avx2) return &avx2;
#endif
  return nullptr;
}

void gemm_with(const GemmKernels& k, const WeightMatrix& w, const float* x, int64_t n_tokens, float* out,
               int64_t out_stride, ThreadPool& pool) {
  if (!dense_type(w.type))
    fail("gemm: weight type {} is not F16, BF16 or F32 ({} x {})", dtype_name(w.type), w.rows, w.cols);
  if (w.rows < 0 || w.cols <= 0) fail("gemm: weight of {} rows x {} cols", w.rows, w.cols);
  if (n_tokens < 0) fail("gemm: n_tokens {} is negative", n_tokens);
  if (n_tokens == 0 || w.rows == 0) return;
  if (w.data == nullptr || x == nullptr || out == nullptr) fail("gemm: null weight, input or output");
  if (n_tokens > 1 && out_stride < w.rows)
    fail("gemm: out_stride {} is less than {} outputs per token", out_stride, w.rows);
  const ActRounding rounding = w.type == DType::F16    ? ActRounding::F16
                               : w.type == DType::BF16 ? ActRounding::Bf16
                                                       : ActRounding::None;
  const int64_t K = w.cols, N = w.rows, mr = k.mr, nr = k.nr, kp = k.k_pack;
  const int64_t K_slots = (K + kp - 1) / kp;                         // packed slots per row (gemm_kernel.hpp)
  const int64_t kc_max = std::max<int64_t>(1, kKcFloats / nr) * kp;  // columns per kc block
  const int64_t nc = std::max<int64_t>(nr, kBlockOutputs / nr * nr);
  const size_t w_stride = w.row_bytes();

  const int64_t n_panels = (n_tokens + mr - 1) / mr;
  std::vector<float> a(static_cast<size_t>(n_panels * K_slots * mr));
  pool.parallel_for(n_panels, 1, [&](int64_t begin, int64_t end) {
    for (int64_t p = begin; p < end; ++p)
      k.pack_a(x + p * mr * K, K, static_cast<int>(std::min(mr, n_tokens - p * mr)), K, rounding,
               a.data() + p * K_slots * mr);
  });

  const int64_t n_blocks = (N + nc - 1) / nc;
  pool.parallel_for(n_blocks, 1, [&](int64_t begin, int64_t end) {
    std::vector<float> b(static_cast<size_t>(kc_max / kp * nc));
    std::vector<float> edge(static_cast<size_t>(mr * nr), 0.0f);  // partial tiles go through here
    for (int64_t blk = begin; blk < end; ++blk) {
      const int64_t j0 = blk * nc, jn = std::min(nc, N - j0);
      const int64_t n_sub = (jn + nr - 1) / nr;
      for (int64_t k0 = 0; k0 < K; k0 += kc_max) {
        const int64_t kc = std::min(kc_max, K - k0), kc_slots = (kc + kp - 1) / kp;
        for (int64_t s = 0; s < n_sub; ++s)
          k.pack_b(w.data + static_cast<size_t>(j0 + s * nr) * w_stride, w_stride, w.type,
                   static_cast<int>(std::min(nr, jn - s * nr)), k0, kc, b.data() + s * kc_slots * nr);
        const bool resume = k0 > 0;
        for (int64_t s = 0; s < n_sub; ++s) {
          const float* bs = b.data() + s * kc_slots * nr;
          const int64_t cols = std::min(nr, jn - s * nr);
          for (int64_t p = 0; p < n_panels; ++p) {
            const int64_t rows = std::min(mr, n_tokens - p * mr);
            const float* ap = a.data() + p * K_slots * mr + k0 / kp * mr;
            float* c = out + p * mr * out_stride + j0 + s * nr;
            if (rows == mr && cols == nr) {
              k.micro(kc_slots, ap, bs, nr, c, out_stride, resume);
              continue;
            }
            if (resume)
              for (int64_t m = 0; m < rows; ++m) std::copy_n(c + m * out_stride, cols, edge.data() + m * nr);
            k.micro(kc_slots, ap, bs, nr, edge.data(), nr, resume);
            for (int64_t m = 0; m < rows; ++m) std::copy_n(edge.data() + m * nr, cols, c + m * out_stride);
          }
        }
      }
    }
  });
}

// BF16 weights take the pair kernel whenever the CPU has it (the same products as the f32 kernels: the
// activations are rounded to bf16 either way); F16 weights only at GemmPrecision::Bf16.
const GemmKernels* gemm_kernels_for(DType type, GemmPrecision precision) {
  const GemmKernels* f32 = gemm_kernels_active();
#if defined(__x86_64__)
  static const GemmKernels bf16 = gemm_kernels_avx512_bf16();
  const bool pairs = type == DType::BF16 || (type == DType::F16 && precision == GemmPrecision::Bf16);
  if (f32 != nullptr && pairs && active_isa() == Isa::Avx512) return &bf16;
#else
  (void)type;
  (void)precision;
#endif
  return f32;
}

}  // namespace kernels

bool gemm_packed_path(const WeightMatrix& w, int64_t n_tokens) {
  return dense_type(w.type) && n_tokens >= kMinTokens && kernels::gemm_kernels_active() != nullptr;
}

bool gemm_runs_bf16(DType type, GemmPrecision precision) {
  const GemmKernels* k = dense_type(type) ? kernels::gemm_kernels_for(type, precision) : nullptr;
  return k != nullptr && k->k_pack == 2;
}

void gemm(const WeightMatrix& w, const float* x, int64_t n_tokens, float* out, int64_t out_stride, ThreadPool& pool,
          GemmPrecision precision) {
  if (!gemm_packed_path(w, n_tokens)) {
    matmul(w, x, n_tokens, out, out_stride, pool);
    return;
  }
  kernels::gemm_with(*kernels::gemm_kernels_for(w.type, precision), w, x, n_tokens, out, out_stride, pool);
}

}  // namespace navee
