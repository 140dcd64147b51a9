// AVX2/FMA policy of the packed GEMM (gemm_kernel.hpp): 6 tokens x 16 outputs per micro-tile, 12 of the
// 16 ymm registers as accumulators (the classic 6x16 FMA kernel).

#include "kernels/gemm_kernel.hpp"
#include "kernels/simd_exp_x86.hpp"

#include <immintrin.h>

#include <cmath>

namespace navee::kernels {
namespace {

struct Avx2Policy {
  static constexpr int W = 8, MR = 6, NR = 16;
  using V = __m256;
  static V zero() { return _mm256_setzero_ps(); }
  static V load(const float* p) { return _mm256_loadu_ps(p); }
  static void store(float* p, V v) { _mm256_storeu_ps(p, v); }
  static V bcast(const float* p) { return _mm256_broadcast_ss(p); }
  static V fmadd(V a, V b, V c) { return _mm256_fmadd_ps(a, b, c); }
  static V mul(V a, V b) { return _mm256_mul_ps(a, b); }
  static V max(V a, V b) { return _mm256_max_ps(a, b); }
  static float hmax(V v) {
    __m128 s = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    s = _mm_max_ps(s, _mm_movehl_ps(s, s));
    return _mm_cvtss_f32(_mm_max_ss(s, _mm_movehdup_ps(s)));
  }
  static V set1(float f) { return _mm256_set1_ps(f); }
  static V add(V a, V b) { return _mm256_add_ps(a, b); }
  static V sub(V a, V b) { return _mm256_sub_ps(a, b); }
  static float hsum(V v) {
    __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    s = _mm_add_ps(s, _mm_movehl_ps(s, s));
    return _mm_cvtss_f32(_mm_add_ss(s, _mm_movehdup_ps(s)));
  }
  static float exp1(float x) { return std::exp(x); }
  static V exp(V x) { return exp256_ps(x); }
  static V load_row(DType type, const std::byte* p) {
    switch (type) {
      case DType::F16: return _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
      case DType::BF16:
        return _mm256_castsi256_ps(
            _mm256_slli_epi32(_mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))), 16));
      default: return _mm256_loadu_ps(reinterpret_cast<const float*>(p));
    }
  }
  // 8 x 8 transpose in three shuffle stages.
  static void transpose(V (&r)[8]) {
    __m256 t[8];
    for (int i = 0; i < 8; i += 2) {
      t[i] = _mm256_unpacklo_ps(r[i], r[i + 1]);
      t[i + 1] = _mm256_unpackhi_ps(r[i], r[i + 1]);
    }
    __m256 s[8];
    for (int i = 0; i < 8; i += 4) {
      s[i] = _mm256_shuffle_ps(t[i], t[i + 2], 0x44);
      s[i + 1] = _mm256_shuffle_ps(t[i], t[i + 2], 0xee);
      s[i + 2] = _mm256_shuffle_ps(t[i + 1], t[i + 3], 0x44);
      s[i + 3] = _mm256_shuffle_ps(t[i + 1], t[i + 3], 0xee);
    }
    // s[4q + c], 128-bit lane L: column 4L + c of rows 4q .. 4q + 3.
    for (int c = 0; c < 4; ++c) {
      r[c] = _mm256_permute2f128_ps(s[c], s[4 + c], 0x20);
      r[4 + c] = _mm256_permute2f128_ps(s[c], s[4 + c], 0x31);
    }
  }
  static void round_f16(const float* x, float* out) {
    _mm256_storeu_ps(out, _mm256_cvtph_ps(_mm256_cvtps_ph(_mm256_loadu_ps(x), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC)));
  }
  static void round_bf16(const float* x, float* out) {
    const __m256i b = _mm256_castps_si256(_mm256_loadu_ps(x));
    const __m256i odd = _mm256_and_si256(_mm256_srli_epi32(b, 16), _mm256_set1_epi32(1));
    __m256i r = _mm256_add_epi32(b, _mm256_add_epi32(odd, _mm256_set1_epi32(0x7fff)));
    r = _mm256_and_si256(r, _mm256_set1_epi32(static_cast<int>(0xffff0000u)));
    // NaN stays NaN, quietened (f32_to_bf16's rule: top half | 0x40).
    const __m256i nan = _mm256_cmpgt_epi32(_mm256_and_si256(b, _mm256_set1_epi32(0x7fffffff)), _mm256_set1_epi32(0x7f800000));
    const __m256i q = _mm256_or_si256(_mm256_and_si256(b, _mm256_set1_epi32(static_cast<int>(0xffff0000u))),
                                      _mm256_set1_epi32(0x00400000));
    _mm256_storeu_ps(out, _mm256_castsi256_ps(_mm256_blendv_epi8(r, q, nan)));
  }
};

}  // namespace

GemmKernels gemm_kernels_avx2() { return gemm_impl::kernels<Avx2Policy>(); }

}  // namespace navee::kernels
