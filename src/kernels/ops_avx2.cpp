// AVX2 + FMA versions of the element-wise ops and attention building blocks. Same arithmetic as
// ops_scalar.cpp where it matters for matching ggml (squares summed in double for rms_norm, the softmax
// sum in double, x*scale*weight as two multiplies); exp is a vector polynomial accurate to ~2 ulp.

#include "kernels/ops_isa.hpp"
#include "kernels/simd_exp_x86.hpp"

#include <immintrin.h>

#include <cmath>
#include <limits>

namespace navee::ops_detail {

namespace {

inline float hsum256(__m256 v) {
  __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_add_ps(s, _mm_movehl_ps(s, s));
  s = _mm_add_ss(s, _mm_movehdup_ps(s));
  return _mm_cvtss_f32(s);
}

inline double hsum256d(__m256d v) {
  __m128d s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  s = _mm_add_sd(s, _mm_unpackhi_pd(s, s));
  return _mm_cvtsd_f64(s);
}

// Lanes [0, count) set, for the last partial vector of a row (1 <= count <= 7).
inline __m256i tail_mask(int64_t count) {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(count)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

inline __m256d widen_lo(__m256 v) { return _mm256_cvtps_pd(_mm256_castps256_ps128(v)); }
inline __m256d widen_hi(__m256 v) { return _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1)); }

void rms_norm_avx2(const float* x, const float* weight, int64_t n, float eps, float* out) {
  __m256d acc0 = _mm256_setzero_pd();
  __m256d acc1 = _mm256_setzero_pd();
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 v = _mm256_loadu_ps(x + i);
    const __m256 sq = _mm256_mul_ps(v, v);  // float square, then widened: as ggml does
    acc0 = _mm256_add_pd(acc0, widen_lo(sq));
    acc1 = _mm256_add_pd(acc1, widen_hi(sq));
  }
  double sum = hsum256d(_mm256_add_pd(acc0, acc1));
  for (; i < n; ++i) sum += static_cast<double>(x[i] * x[i]);
  const float mean = static_cast<float>(sum / static_cast<double>(n));
  const float scale = 1.0f / std::sqrt(mean + eps);
  const __m256 vs = _mm256_set1_ps(scale);
  i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 y = _mm256_mul_ps(_mm256_loadu_ps(x + i), vs);
    _mm256_storeu_ps(out + i, _mm256_mul_ps(y, _mm256_loadu_ps(weight + i)));
  }
  for (; i < n; ++i) out[i] = (x[i] * scale) * weight[i];
}

void softmax_avx2(float* x, int64_t n) {
  constexpr float kNegInf = -std::numeric_limits<float>::infinity();
  __m256 vmax = _mm256_set1_ps(kNegInf);
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) vmax = _mm256_max_ps(vmax, _mm256_loadu_ps(x + i));
  __m128 m4 = _mm_max_ps(_mm256_castps256_ps128(vmax), _mm256_extractf128_ps(vmax, 1));
  m4 = _mm_max_ps(m4, _mm_movehl_ps(m4, m4));
  m4 = _mm_max_ss(m4, _mm_movehdup_ps(m4));
  float max = _mm_cvtss_f32(m4);
  for (; i < n; ++i) max = std::fmax(max, x[i]);
  if (max == kNegInf) {
    for (i = 0; i < n; ++i) x[i] = 0.0f;
    return;
  }
  const __m256 vm = _mm256_set1_ps(max);
  __m256d acc0 = _mm256_setzero_pd();
  __m256d acc1 = _mm256_setzero_pd();
  i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 e = kernels::exp256_ps(_mm256_sub_ps(_mm256_loadu_ps(x + i), vm));
    _mm256_storeu_ps(x + i, e);
    acc0 = _mm256_add_pd(acc0, widen_lo(e));
    acc1 = _mm256_add_pd(acc1, widen_hi(e));
  }
  if (i < n) {
    const __m256i mask = tail_mask(n - i);
    const __m256 e = _mm256_and_ps(kernels::exp256_ps(_mm256_sub_ps(_mm256_maskload_ps(x + i, mask), vm)),
                                   _mm256_castsi256_ps(mask));
    _mm256_maskstore_ps(x + i, mask, e);
    acc0 = _mm256_add_pd(acc0, widen_lo(e));
    acc1 = _mm256_add_pd(acc1, widen_hi(e));
  }
  const __m256 inv = _mm256_set1_ps(static_cast<float>(1.0 / hsum256d(_mm256_add_pd(acc0, acc1))));
  i = 0;
  for (; i + 8 <= n; i += 8) _mm256_storeu_ps(x + i, _mm256_mul_ps(_mm256_loadu_ps(x + i), inv));
  const float inv_s = _mm256_cvtss_f32(inv);
  for (; i < n; ++i) x[i] *= inv_s;
}

inline __m256 swiglu8(__m256 g, __m256 u) {
  const __m256 denom =
      _mm256_add_ps(_mm256_set1_ps(1.0f), kernels::exp256_ps(_mm256_sub_ps(_mm256_setzero_ps(), g)));
  return _mm256_mul_ps(_mm256_div_ps(g, denom), u);
}

void swiglu_avx2(const float* gate, const float* up, int64_t n, float* out) {
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) _mm256_storeu_ps(out + i, swiglu8(_mm256_loadu_ps(gate + i), _mm256_loadu_ps(up + i)));
  if (i < n) {
    const __m256i mask = tail_mask(n - i);
    _mm256_maskstore_ps(out + i, mask, swiglu8(_mm256_maskload_ps(gate + i, mask), _mm256_maskload_ps(up + i, mask)));
  }
}

void add_avx2(const float* a, const float* b, int64_t n, float* out) {
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) _mm256_storeu_ps(out + i, _mm256_add_ps(_mm256_loadu_ps(a + i), _mm256_loadu_ps(b + i)));
  for (; i < n; ++i) out[i] = a[i] + b[i];
}

// Four K rows per pass share each load of q; the four sums are reduced together.
void scores_avx2(const float* q, const float* k, int64_t stride, int64_t n, int head_dim, float scale,
                 float* out) {
  const int64_t full = head_dim / 8 * 8;
  const bool has_tail = full < head_dim;
  const __m256i mask = has_tail ? tail_mask(head_dim - full) : _mm256_setzero_si256();
  int64_t j = 0;
  for (; j + 4 <= n; j += 4) {
    const float* k0 = k + j * stride;
    const float* k1 = k0 + stride;
    const float* k2 = k1 + stride;
    const float* k3 = k2 + stride;
    __m256 a0 = _mm256_setzero_ps(), a1 = _mm256_setzero_ps(), a2 = _mm256_setzero_ps(), a3 = _mm256_setzero_ps();
    for (int64_t d = 0; d < full; d += 8) {
      const __m256 qv = _mm256_loadu_ps(q + d);
      a0 = _mm256_fmadd_ps(qv, _mm256_loadu_ps(k0 + d), a0);
      a1 = _mm256_fmadd_ps(qv, _mm256_loadu_ps(k1 + d), a1);
      a2 = _mm256_fmadd_ps(qv, _mm256_loadu_ps(k2 + d), a2);
      a3 = _mm256_fmadd_ps(qv, _mm256_loadu_ps(k3 + d), a3);
    }
    if (has_tail) {
      const __m256 qv = _mm256_maskload_ps(q + full, mask);
      a0 = _mm256_fmadd_ps(qv, _mm256_maskload_ps(k0 + full, mask), a0);
      a1 = _mm256_fmadd_ps(qv, _mm256_maskload_ps(k1 + full, mask), a1);
      a2 = _mm256_fmadd_ps(qv, _mm256_maskload_ps(k2 + full, mask), a2);
      a3 = _mm256_fmadd_ps(qv, _mm256_maskload_ps(k3 + full, mask), a3);
    }
    // hadd twice leaves [s0 s1 s2 s3] split over the two 128-bit halves.
    const __m256 h = _mm256_hadd_ps(_mm256_hadd_ps(a0, a1), _mm256_hadd_ps(a2, a3));
    const __m128 s = _mm_add_ps(_mm256_castps256_ps128(h), _mm256_extractf128_ps(h, 1));
    _mm_storeu_ps(out + j, _mm_mul_ps(s, _mm_set1_ps(scale)));
  }
  for (; j < n; ++j) {
    const float* kj = k + j * stride;
    __m256 a = _mm256_setzero_ps();
    for (int64_t d = 0; d < full; d += 8) a = _mm256_fmadd_ps(_mm256_loadu_ps(q + d), _mm256_loadu_ps(kj + d), a);
    if (has_tail) a = _mm256_fmadd_ps(_mm256_maskload_ps(q + full, mask), _mm256_maskload_ps(kj + full, mask), a);
    out[j] = hsum256(a) * scale;
  }
}

// NV vectors of out (8*NV floats starting at out) plus the sum over all n rows, kept in registers.
template <int NV>
void weighted_chunk(const float* p, const float* v, int64_t stride, int64_t n, float* out) {
  __m256 acc[NV];
  for (int u = 0; u < NV; ++u) acc[u] = _mm256_loadu_ps(out + 8 * u);
  for (int64_t j = 0; j < n; ++j) {
    const __m256 w = _mm256_broadcast_ss(p + j);
    const float* vj = v + j * stride;
    for (int u = 0; u < NV; ++u) acc[u] = _mm256_fmadd_ps(w, _mm256_loadu_ps(vj + 8 * u), acc[u]);
  }
  for (int u = 0; u < NV; ++u) _mm256_storeu_ps(out + 8 * u, acc[u]);
}

void weighted_sum_avx2(const float* p, const float* v, int64_t stride, int64_t n, int head_dim, float* out) {
  int d = 0;
  for (; d + 64 <= head_dim; d += 64) weighted_chunk<8>(p, v + d, stride, n, out + d);
  switch ((head_dim - d) / 8) {
    case 7: weighted_chunk<7>(p, v + d, stride, n, out + d); break;
    case 6: weighted_chunk<6>(p, v + d, stride, n, out + d); break;
    case 5: weighted_chunk<5>(p, v + d, stride, n, out + d); break;
    case 4: weighted_chunk<4>(p, v + d, stride, n, out + d); break;
    case 3: weighted_chunk<3>(p, v + d, stride, n, out + d); break;
    case 2: weighted_chunk<2>(p, v + d, stride, n, out + d); break;
    case 1: weighted_chunk<1>(p, v + d, stride, n, out + d); break;
    default: break;
  }
  d += (head_dim - d) / 8 * 8;
  if (d < head_dim) {
    const __m256i mask = tail_mask(head_dim - d);
    __m256 acc = _mm256_maskload_ps(out + d, mask);
    for (int64_t j = 0; j < n; ++j)
      acc = _mm256_fmadd_ps(_mm256_broadcast_ss(p + j), _mm256_maskload_ps(v + j * stride + d, mask), acc);
    _mm256_maskstore_ps(out + d, mask, acc);
  }
}

}  // namespace

OpsTable avx2_ops() {
  return {rms_norm_avx2, softmax_avx2, swiglu_avx2, add_avx2, scores_avx2, weighted_sum_avx2};
}

}  // namespace navee::ops_detail
