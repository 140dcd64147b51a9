// AVX-512 policy of the packed GEMM (gemm_kernel.hpp): 12 tokens x 32 outputs per micro-tile, 24 of the
// 32 zmm registers as accumulators. Only AVX-512F instructions (plus F16C's 512-bit form), so it also runs
// on AVX-512 CPUs without VNNI/BF16, which navee's `avx512` kernel table does not take.

#if defined(__GNUC__) && !defined(__clang__)  // GCC 12 only: false positives in its AVX-512 headers
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include "kernels/gemm_kernel.hpp"
#include "kernels/transpose_avx512.hpp"
#include "kernels/simd_exp_x86.hpp"

#include <immintrin.h>

#include <cmath>

namespace navee::kernels {
namespace {

struct Avx512Policy {
  static constexpr int W = 16, MR = 12, NR = 32;
  using V = __m512;
  static V zero() { return _mm512_setzero_ps(); }
  static V load(const float* p) { return _mm512_loadu_ps(p); }
  static void store(float* p, V v) { _mm512_storeu_ps(p, v); }
  static V bcast(const float* p) { return _mm512_set1_ps(*p); }
  static V fmadd(V a, V b, V c) { return _mm512_fmadd_ps(a, b, c); }
  static V mul(V a, V b) { return _mm512_mul_ps(a, b); }
  static V max(V a, V b) { return _mm512_max_ps(a, b); }
  static float hmax(V v) { return _mm512_reduce_max_ps(v); }
  static V set1(float f) { return _mm512_set1_ps(f); }
  static V add(V a, V b) { return _mm512_add_ps(a, b); }
  static V sub(V a, V b) { return _mm512_sub_ps(a, b); }
  static float hsum(V v) { return _mm512_reduce_add_ps(v); }
  static float exp1(float x) { return std::exp(x); }
  static V exp(V x) { return exp512_ps(x); }
  static V load_row(DType type, const std::byte* p) {
    switch (type) {
      case DType::F16: return _mm512_cvtph_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
      case DType::BF16:
        return _mm512_castsi512_ps(
            _mm512_slli_epi32(_mm512_cvtepu16_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p))), 16));
      default: return _mm512_loadu_ps(reinterpret_cast<const float*>(p));
    }
  }
  static void transpose(V (&r)[16]) { transpose16x16_ps(r); }
  static void round_f16(const float* x, float* out) {
    _mm512_storeu_ps(out, _mm512_cvtph_ps(_mm512_cvtps_ph(_mm512_loadu_ps(x), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC)));
  }
  static void round_bf16(const float* x, float* out) {
    const __m512i b = _mm512_castps_si512(_mm512_loadu_ps(x));
    const __m512i odd = _mm512_and_si512(_mm512_srli_epi32(b, 16), _mm512_set1_epi32(1));
    __m512i r = _mm512_add_epi32(b, _mm512_add_epi32(odd, _mm512_set1_epi32(0x7fff)));
    r = _mm512_and_si512(r, _mm512_set1_epi32(static_cast<int>(0xffff0000u)));
    // NaN stays NaN, quietened (f32_to_bf16's rule: top half | 0x40).
    const __mmask16 nan = _mm512_cmp_epi32_mask(_mm512_and_si512(b, _mm512_set1_epi32(0x7fffffff)),
                                                _mm512_set1_epi32(0x7f800000), _MM_CMPINT_NLE);
    const __m512i q = _mm512_or_si512(_mm512_and_si512(b, _mm512_set1_epi32(static_cast<int>(0xffff0000u))),
                                      _mm512_set1_epi32(0x00400000));
    _mm512_storeu_ps(out, _mm512_castsi512_ps(_mm512_mask_mov_epi32(r, nan, q)));
  }
};

}  // namespace

GemmKernels gemm_kernels_avx512() { return gemm_impl::kernels<Avx512Policy>(); }

}  // namespace navee::kernels
