// AVX-512 versions of the element-wise ops and attention building blocks: the AVX2 algorithms at 16
// lanes, with mask registers for the row tails. Same ggml-matching arithmetic as ops_scalar.cpp.

#include "kernels/ops_isa.hpp"
#include "kernels/simd_exp_x86.hpp"

// GCC 12's AVX-512 headers initialise their "undefined" vectors from themselves (`__m512 __Y = __Y;`),
// which -W(maybe-)uninitialized reports at every inlined use (GCC PR 105593); the values are never read.
#if defined(__GNUC__) && !defined(__clang__)  // GCC 12 only: false positives in its AVX-512 headers
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>

#include <cmath>
#include <limits>

namespace navee::ops_detail {

namespace {

inline __mmask16 tail_mask(int64_t count) { return static_cast<__mmask16>((1u << count) - 1u); }

// The 16 floats widened to two vectors of 8 doubles and added to the accumulators.
inline void add_widened(__m512 v, __m512d& acc0, __m512d& acc1) {
  acc0 = _mm512_add_pd(acc0, _mm512_cvtps_pd(_mm512_castps512_ps256(v)));
  acc1 = _mm512_add_pd(acc1, _mm512_cvtps_pd(_mm512_extractf32x8_ps(v, 1)));
}

void rms_norm_avx512(const float* x, const float* weight, int64_t n, float eps, float* out) {
  __m512d acc0 = _mm512_setzero_pd();
  __m512d acc1 = _mm512_setzero_pd();
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m512 v = _mm512_loadu_ps(x + i);
    add_widened(_mm512_mul_ps(v, v), acc0, acc1);
  }
  if (i < n) {
    const __m512 v = _mm512_maskz_loadu_ps(tail_mask(n - i), x + i);
    add_widened(_mm512_mul_ps(v, v), acc0, acc1);
  }
  const double sum = _mm512_reduce_add_pd(_mm512_add_pd(acc0, acc1));
  const float mean = static_cast<float>(sum / static_cast<double>(n));
  const __m512 vs = _mm512_set1_ps(1.0f / std::sqrt(mean + eps));
  i = 0;
  for (; i + 16 <= n; i += 16)
    _mm512_storeu_ps(out + i, _mm512_mul_ps(_mm512_mul_ps(_mm512_loadu_ps(x + i), vs), _mm512_loadu_ps(weight + i)));
  if (i < n) {
    const __mmask16 m = tail_mask(n - i);
    const __m512 y = _mm512_mul_ps(_mm512_maskz_loadu_ps(m, x + i), vs);
    _mm512_mask_storeu_ps(out + i, m, _mm512_mul_ps(y, _mm512_maskz_loadu_ps(m, weight + i)));
  }
}

void softmax_avx512(float* x, int64_t n) {
  constexpr float kNegInf = -std::numeric_limits<float>::infinity();
  __m512 vmax = _mm512_set1_ps(kNegInf);
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) vmax = _mm512_max_ps(vmax, _mm512_loadu_ps(x + i));
  if (i < n) vmax = _mm512_mask_max_ps(vmax, tail_mask(n - i), vmax, _mm512_maskz_loadu_ps(tail_mask(n - i), x + i));
  const float max = _mm512_reduce_max_ps(vmax);
  if (max == kNegInf) {
    for (i = 0; i < n; ++i) x[i] = 0.0f;
    return;
  }
  const __m512 vm = _mm512_set1_ps(max);
  __m512d acc0 = _mm512_setzero_pd();
  __m512d acc1 = _mm512_setzero_pd();
  i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m512 e = kernels::exp512_ps(_mm512_sub_ps(_mm512_loadu_ps(x + i), vm));
    _mm512_storeu_ps(x + i, e);
    add_widened(e, acc0, acc1);
  }
  if (i < n) {
    const __mmask16 m = tail_mask(n - i);
    const __m512 e = _mm512_maskz_mov_ps(m, kernels::exp512_ps(_mm512_sub_ps(_mm512_maskz_loadu_ps(m, x + i), vm)));
    _mm512_mask_storeu_ps(x + i, m, e);
    add_widened(e, acc0, acc1);
  }
  const __m512 inv = _mm512_set1_ps(static_cast<float>(1.0 / _mm512_reduce_add_pd(_mm512_add_pd(acc0, acc1))));
  i = 0;
  for (; i + 16 <= n; i += 16) _mm512_storeu_ps(x + i, _mm512_mul_ps(_mm512_loadu_ps(x + i), inv));
  if (i < n) {
    const __mmask16 m = tail_mask(n - i);
    _mm512_mask_storeu_ps(x + i, m, _mm512_mul_ps(_mm512_maskz_loadu_ps(m, x + i), inv));
  }
}

inline __m512 swiglu16(__m512 g, __m512 u) {
  const __m512 denom = _mm512_add_ps(_mm512_set1_ps(1.0f), kernels::exp512_ps(_mm512_sub_ps(_mm512_setzero_ps(), g)));
  return _mm512_mul_ps(_mm512_div_ps(g, denom), u);
}

void swiglu_avx512(const float* gate, const float* up, int64_t n, float* out) {
  int64_t i = 0;
  for (; i + 16 <= n; i += 16)
    _mm512_storeu_ps(out + i, swiglu16(_mm512_loadu_ps(gate + i), _mm512_loadu_ps(up + i)));
  if (i < n) {
    const __mmask16 m = tail_mask(n - i);
    _mm512_mask_storeu_ps(out + i, m, swiglu16(_mm512_maskz_loadu_ps(m, gate + i), _mm512_maskz_loadu_ps(m, up + i)));
  }
}

void add_avx512(const float* a, const float* b, int64_t n, float* out) {
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) _mm512_storeu_ps(out + i, _mm512_add_ps(_mm512_loadu_ps(a + i), _mm512_loadu_ps(b + i)));
  if (i < n) {
    const __mmask16 m = tail_mask(n - i);
    _mm512_mask_storeu_ps(out + i, m, _mm512_add_ps(_mm512_maskz_loadu_ps(m, a + i), _mm512_maskz_loadu_ps(m, b + i)));
  }
}

inline __m256 fold256(__m512 v) { return _mm256_add_ps(_mm512_castps512_ps256(v), _mm512_extractf32x8_ps(v, 1)); }

// R rows of K against one q: every load of q serves R rows, and R independent FMA chains keep both FMA
// units busy (with 4 the chains' latency was the limit). Sums are reduced four at a time: fold each to
// 256 bits, then two rounds of hadd leave [s0 s1 s2 s3] split over the 128-bit halves.
template <int R>
inline void score_rows(const float* q, const float* k, int64_t stride, int64_t full, __mmask16 tail, float scale,
                       float* out) {
  __m512 acc[R];
  for (int r = 0; r < R; ++r) acc[r] = _mm512_setzero_ps();
  for (int64_t d = 0; d < full; d += 16) {
    const __m512 qv = _mm512_loadu_ps(q + d);
    for (int r = 0; r < R; ++r) acc[r] = _mm512_fmadd_ps(qv, _mm512_loadu_ps(k + r * stride + d), acc[r]);
  }
  if (tail != 0) {
    const __m512 qv = _mm512_maskz_loadu_ps(tail, q + full);
    for (int r = 0; r < R; ++r)
      acc[r] = _mm512_fmadd_ps(qv, _mm512_maskz_loadu_ps(tail, k + r * stride + full), acc[r]);
  }
  if constexpr (R % 4 == 0) {
    for (int g = 0; g < R; g += 4) {
      const __m256 h = _mm256_hadd_ps(_mm256_hadd_ps(fold256(acc[g]), fold256(acc[g + 1])),
                                      _mm256_hadd_ps(fold256(acc[g + 2]), fold256(acc[g + 3])));
      const __m128 sum = _mm_add_ps(_mm256_castps256_ps128(h), _mm256_extractf128_ps(h, 1));
      _mm_storeu_ps(out + g, _mm_mul_ps(sum, _mm_set1_ps(scale)));
    }
  } else {
    for (int r = 0; r < R; ++r) out[r] = _mm512_reduce_add_ps(acc[r]) * scale;
  }
}

void scores_avx512(const float* q, const float* k, int64_t stride, int64_t n, int head_dim, float scale,
                   float* out) {
  const int64_t full = head_dim / 16 * 16;
  const __mmask16 tail = tail_mask(head_dim - full);
  int64_t j = 0;
  for (; j + 8 <= n; j += 8) score_rows<8>(q, k + j * stride, stride, full, tail, scale, out + j);
  if (j + 4 <= n) {
    score_rows<4>(q, k + j * stride, stride, full, tail, scale, out + j);
    j += 4;
  }
  for (; j < n; ++j) score_rows<1>(q, k + j * stride, stride, full, tail, scale, out + j);
}

// NV vectors of out (16*NV floats, the last one masked by `last`) plus the sum over all n rows, in
// registers. Even and odd rows go to separate accumulators: two independent FMA chains per vector, so a
// 64-wide head (NV = 4) is not bound by FMA latency.
template <int NV>
void weighted_chunk(const float* p, const float* v, int64_t stride, int64_t n, __mmask16 last, float* out) {
  __m512 even[NV];
  __m512 odd[NV];
  for (int u = 0; u + 1 < NV; ++u) even[u] = _mm512_loadu_ps(out + 16 * u);
  even[NV - 1] = _mm512_maskz_loadu_ps(last, out + 16 * (NV - 1));
  for (int u = 0; u < NV; ++u) odd[u] = _mm512_setzero_ps();
  auto row = [&](__m512* acc, int64_t j) {
    const __m512 w = _mm512_set1_ps(p[j]);
    const float* vj = v + j * stride;
    for (int u = 0; u + 1 < NV; ++u) acc[u] = _mm512_fmadd_ps(w, _mm512_loadu_ps(vj + 16 * u), acc[u]);
    acc[NV - 1] = _mm512_fmadd_ps(w, _mm512_maskz_loadu_ps(last, vj + 16 * (NV - 1)), acc[NV - 1]);
  };
  int64_t j = 0;
  for (; j + 2 <= n; j += 2) {
    row(even, j);
    row(odd, j + 1);
  }
  if (j < n) row(even, j);
  for (int u = 0; u + 1 < NV; ++u) _mm512_storeu_ps(out + 16 * u, _mm512_add_ps(even[u], odd[u]));
  _mm512_mask_storeu_ps(out + 16 * (NV - 1), last, _mm512_add_ps(even[NV - 1], odd[NV - 1]));
}

void weighted_sum_avx512(const float* p, const float* v, int64_t stride, int64_t n, int head_dim, float* out) {
  int d = 0;
  for (; d + 128 <= head_dim; d += 128) weighted_chunk<8>(p, v + d, stride, n, 0xFFFF, out + d);
  const int rest = head_dim - d;
  if (rest == 0) return;
  const int nv = (rest + 15) / 16;
  const __mmask16 last = rest % 16 == 0 ? static_cast<__mmask16>(0xFFFF) : tail_mask(rest % 16);
  switch (nv) {
    case 8: weighted_chunk<8>(p, v + d, stride, n, last, out + d); break;
    case 7: weighted_chunk<7>(p, v + d, stride, n, last, out + d); break;
    case 6: weighted_chunk<6>(p, v + d, stride, n, last, out + d); break;
    case 5: weighted_chunk<5>(p, v + d, stride, n, last, out + d); break;
    case 4: weighted_chunk<4>(p, v + d, stride, n, last, out + d); break;
    case 3: weighted_chunk<3>(p, v + d, stride, n, last, out + d); break;
    case 2: weighted_chunk<2>(p, v + d, stride, n, last, out + d); break;
    default: weighted_chunk<1>(p, v + d, stride, n, last, out + d); break;
  }
}

}  // namespace

OpsTable avx512_ops() {
  return {rms_norm_avx512, softmax_avx512, swiglu_avx512, add_avx512, scores_avx512, weighted_sum_avx512};
}

}  // namespace navee::ops_detail
