// The packed GEMM on bf16 pairs (gemm_kernel.hpp, k_pack 2): vdpbf16ps multiplies 16 pairs of bf16 values
// and adds both products to 16 f32 lanes, twice the products of one f32 FMA per instruction (Zen 5: 382
// against 190 GFLOP/s per core, measured). Micro-tile 12 tokens x 32 outputs as the AVX-512F kernel:
// 24 accumulators cover the instruction's latency (6 cycles on 2 pipes needs 12 chains).
//
// Operands: activations rounded to bf16 (round to nearest even, as ggml rounds them for BF16 weights);
// BF16 weights as stored, F16 weights rounded to bf16 (only when the caller asked for bf16 precision:
// gemm.hpp). Each f32 lane adds the exact products one at a time, so for BF16 weights the result differs
// from the f32 kernels' single FMA chain only in the order of the two adds within a pair and in denormals
// (the instruction treats them as zero).

#if defined(__GNUC__) && !defined(__clang__)  // GCC 12 only: false positives in its AVX-512 headers
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include "kernels/gemm_kernel.hpp"
#include "kernels/transpose_avx512.hpp"

#include <immintrin.h>

#include <bit>
#include <cstring>

namespace navee::kernels {
namespace {

constexpr int kMr = 12, kNr = 32, kLanes = 16;

// Reinterpretations between the bf16 vector type and plain bits (vector casts, no instruction).
__m512bh as_bh(__m512i v) { return (__m512bh)v; }   // NOLINT(google-readability-casting): a vector bit cast
__m512i as_bits(__m512bh v) { return (__m512i)v; }  // NOLINT(google-readability-casting)

// Two bf16 values of consecutive columns in one 32-bit slot, the lower column in the low half.
float pair_slot(uint16_t lo, uint16_t hi) {
  return std::bit_cast<float>(static_cast<uint32_t>(lo) | (static_cast<uint32_t>(hi) << 16));
}

uint16_t weight_bf16(const std::byte* row, DType type, int64_t k) {
  return f32_to_bf16(gemm_impl::weight_value(row, type, k));
}

// 32 consecutive values as 16 bf16 pairs: F16 widened and rounded, BF16 as stored.
__m512 load_pairs(DType type, const std::byte* p) {
  if (type == DType::BF16) return _mm512_castsi512_ps(_mm512_loadu_si512(p));
  const __m512 lo = _mm512_cvtph_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
  const __m512 hi = _mm512_cvtph_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 32)));
  return _mm512_castsi512_ps(as_bits(_mm512_cvtne2ps_pbh(hi, lo)));
}

void micro(int64_t kc, const float* a, const float* b, int64_t ldb, float* c, int64_t ldc, bool accumulate) {
  constexpr int NV = kNr / kLanes;
  __m512 acc[kMr][NV];
  for (int m = 0; m < kMr; ++m)
    for (int v = 0; v < NV; ++v)
      acc[m][v] = accumulate ? _mm512_loadu_ps(c + m * ldc + v * kLanes) : _mm512_setzero_ps();
  for (int64_t k = 0; k < kc; ++k) {
    __m512bh bv[NV];
    for (int v = 0; v < NV; ++v) bv[v] = as_bh(_mm512_loadu_si512(b + k * ldb + v * kLanes));
    const float* ak = a + k * kMr;
    for (int m = 0; m < kMr; ++m) {
      const auto av = as_bh(_mm512_castps_si512(_mm512_set1_ps(ak[m])));
      for (int v = 0; v < NV; ++v) acc[m][v] = _mm512_dpbf16_ps(acc[m][v], av, bv[v]);
    }
  }
  for (int m = 0; m < kMr; ++m)
    for (int v = 0; v < NV; ++v) _mm512_storeu_ps(c + m * ldc + v * kLanes, acc[m][v]);
}

void pack_a(const float* x, int64_t ldx, int rows, int64_t kdim, ActRounding, float* dst) {
  const int64_t slots = (kdim + 1) / 2;
  alignas(64) uint32_t buf[kLanes];
  for (int m = 0; m < kMr; ++m) {
    if (m >= rows) {
      for (int64_t s = 0; s < slots; ++s) dst[s * kMr + m] = 0.0f;
      continue;
    }
    const float* row = x + m * ldx;
    int64_t k = 0;
    for (; k + 2 * kLanes <= kdim; k += 2 * kLanes) {
      const __m512bh p = _mm512_cvtne2ps_pbh(_mm512_loadu_ps(row + k + kLanes), _mm512_loadu_ps(row + k));
      _mm512_store_si512(buf, as_bits(p));
      for (int s = 0; s < kLanes; ++s) std::memcpy(dst + (k / 2 + s) * kMr + m, buf + s, 4);
    }
    for (; k < kdim; k += 2) {
      const uint16_t hi = k + 1 < kdim ? f32_to_bf16(row[k + 1]) : 0;
      dst[(k / 2) * kMr + m] = pair_slot(f32_to_bf16(row[k]), hi);
    }
  }
}

void pack_b(const std::byte* w, size_t w_stride, DType type, int rows, int64_t k0, int64_t kc, float* dst) {
  // 16 rows x 32 columns at a time: each row's 16 pairs in one register, transposed so that register i
  // holds pair i of the 16 rows, stored as one slot row of the panel.
  for (int j0 = 0; j0 < kNr; j0 += kLanes) {
    int64_t k = 0;
    if (j0 < rows) {
      for (; k + 2 * kLanes <= kc; k += 2 * kLanes) {
        __m512 t[kLanes];
        for (int r = 0; r < kLanes; ++r)
          t[r] = j0 + r < rows ? load_pairs(type, w + static_cast<size_t>(j0 + r) * w_stride + (k0 + k) * 2)
                               : _mm512_setzero_ps();
        transpose16x16_ps(t);
        for (int i = 0; i < kLanes; ++i) _mm512_storeu_ps(dst + (k / 2 + i) * kNr + j0, t[i]);
      }
    }
    for (; k < kc; k += 2) {
      for (int j = j0; j < j0 + kLanes; ++j) {
        if (j >= rows) {
          dst[(k / 2) * kNr + j] = 0.0f;
          continue;
        }
        const std::byte* row = w + static_cast<size_t>(j) * w_stride;
        const uint16_t hi = k + 1 < kc ? weight_bf16(row, type, k0 + k + 1) : 0;
        dst[(k / 2) * kNr + j] = pair_slot(weight_bf16(row, type, k0 + k), hi);
      }
    }
  }
}

}  // namespace

GemmKernels gemm_kernels_avx512_bf16() {
  GemmKernels k{kMr, kNr, micro, pack_a, pack_b, nullptr};
  k.k_pack = 2;
  return k;
}

}  // namespace navee::kernels
