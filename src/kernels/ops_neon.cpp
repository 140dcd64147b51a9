// NEON (ARMv8.2) versions of the element-wise ops and attention building blocks: the AVX2 algorithms at
// 4 lanes. Partial vectors at the end of a row go through a zero-padded 4-float buffer so that every
// element of a row sees the same exp approximation.

#include "kernels/ops_isa.hpp"

#include <arm_neon.h>

#include <cmath>
#include <limits>

namespace navee::ops_detail {

namespace {

// exp(x): x = n*ln2 + r and the Cephes degree-6 polynomial in r, as in ops_avx2.cpp; below ln(FLT_MIN) -> 0.
inline float32x4_t exp4(float32x4_t x) {
  const uint32x4_t keep = vcgeq_f32(x, vdupq_n_f32(-87.33654f));
  x = vminq_f32(x, vdupq_n_f32(88.0f));
  x = vmaxq_f32(x, vdupq_n_f32(-87.33654f));
  const float32x4_t n = vrndnq_f32(vmulq_f32(x, vdupq_n_f32(1.44269504088896341f)));
  float32x4_t r = vfmsq_f32(x, n, vdupq_n_f32(0.693359375f));
  r = vfmsq_f32(r, n, vdupq_n_f32(-2.12194440e-4f));
  float32x4_t y = vdupq_n_f32(1.9875691500e-4f);
  y = vfmaq_f32(vdupq_n_f32(1.3981999507e-3f), y, r);
  y = vfmaq_f32(vdupq_n_f32(8.3334519073e-3f), y, r);
  y = vfmaq_f32(vdupq_n_f32(4.1665795894e-2f), y, r);
  y = vfmaq_f32(vdupq_n_f32(1.6666665459e-1f), y, r);
  y = vfmaq_f32(vdupq_n_f32(5.0000001201e-1f), y, r);
  y = vfmaq_f32(vaddq_f32(r, vdupq_n_f32(1.0f)), y, vmulq_f32(r, r));
  const int32x4_t bits = vshlq_n_s32(vaddq_s32(vcvtq_s32_f32(n), vdupq_n_s32(127)), 23);
  const float32x4_t e = vmulq_f32(y, vreinterpretq_f32_s32(bits));
  return vreinterpretq_f32_u32(vandq_u32(vreinterpretq_u32_f32(e), keep));
}

// Adds the four floats of v, widened to double, to acc.
inline float64x2_t add_widened(float64x2_t acc, float32x4_t v) {
  return vaddq_f64(vaddq_f64(acc, vcvt_f64_f32(vget_low_f32(v))), vcvt_high_f64_f32(v));
}

void rms_norm_neon(const float* x, const float* weight, int64_t n, float eps, float* out) {
  float64x2_t acc = vdupq_n_f64(0.0);
  int64_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const float32x4_t v = vld1q_f32(x + i);
    acc = add_widened(acc, vmulq_f32(v, v));  // float square, then widened: as ggml does
  }
  double sum = vaddvq_f64(acc);
  for (; i < n; ++i) sum += static_cast<double>(x[i] * x[i]);
  const float mean = static_cast<float>(sum / static_cast<double>(n));
  const float scale = 1.0f / std::sqrt(mean + eps);
  const float32x4_t vs = vdupq_n_f32(scale);
  i = 0;
  for (; i + 4 <= n; i += 4) vst1q_f32(out + i, vmulq_f32(vmulq_f32(vld1q_f32(x + i), vs), vld1q_f32(weight + i)));
  for (; i < n; ++i) out[i] = (x[i] * scale) * weight[i];
}

void softmax_neon(float* x, int64_t n) {
  constexpr float kNegInf = -std::numeric_limits<float>::infinity();
  float32x4_t vmax = vdupq_n_f32(kNegInf);
  int64_t i = 0;
  for (; i + 4 <= n; i += 4) vmax = vmaxq_f32(vmax, vld1q_f32(x + i));
  float max = vmaxvq_f32(vmax);
  for (; i < n; ++i) max = std::fmax(max, x[i]);
  if (max == kNegInf) {
    for (i = 0; i < n; ++i) x[i] = 0.0f;
    return;
  }
  const float32x4_t vm = vdupq_n_f32(max);
  float64x2_t acc = vdupq_n_f64(0.0);
  i = 0;
  for (; i + 4 <= n; i += 4) {
    const float32x4_t e = exp4(vsubq_f32(vld1q_f32(x + i), vm));
    vst1q_f32(x + i, e);
    acc = add_widened(acc, e);
  }
  if (i < n) {
    float buf[4] = {kNegInf, kNegInf, kNegInf, kNegInf};  // padding contributes exp(-inf) = 0
    for (int64_t t = i; t < n; ++t) buf[t - i] = x[t];
    const float32x4_t e = exp4(vsubq_f32(vld1q_f32(buf), vm));
    vst1q_f32(buf, e);
    acc = add_widened(acc, e);
    for (int64_t t = i; t < n; ++t) x[t] = buf[t - i];
  }
  const float inv = static_cast<float>(1.0 / vaddvq_f64(acc));
  i = 0;
  for (; i + 4 <= n; i += 4) vst1q_f32(x + i, vmulq_f32(vld1q_f32(x + i), vdupq_n_f32(inv)));
  for (; i < n; ++i) x[i] *= inv;
}

inline float32x4_t swiglu4(float32x4_t g, float32x4_t u) {
  const float32x4_t denom = vaddq_f32(vdupq_n_f32(1.0f), exp4(vnegq_f32(g)));
  return vmulq_f32(vdivq_f32(g, denom), u);
}

void swiglu_neon(const float* gate, const float* up, int64_t n, float* out) {
  int64_t i = 0;
  for (; i + 4 <= n; i += 4) vst1q_f32(out + i, swiglu4(vld1q_f32(gate + i), vld1q_f32(up + i)));
  if (i < n) {
    float g[4] = {0, 0, 0, 0};
    float u[4] = {0, 0, 0, 0};
    for (int64_t t = i; t < n; ++t) {
      g[t - i] = gate[t];
      u[t - i] = up[t];
    }
    vst1q_f32(g, swiglu4(vld1q_f32(g), vld1q_f32(u)));
    for (int64_t t = i; t < n; ++t) out[t] = g[t - i];
  }
}

void add_neon(const float* a, const float* b, int64_t n, float* out) {
  int64_t i = 0;
  for (; i + 4 <= n; i += 4) vst1q_f32(out + i, vaddq_f32(vld1q_f32(a + i), vld1q_f32(b + i)));
  for (; i < n; ++i) out[i] = a[i] + b[i];
}

inline float dot_neon(const float* a, const float* b, int64_t full, int64_t len) {
  float32x4_t acc0 = vdupq_n_f32(0.0f);
  float32x4_t acc1 = vdupq_n_f32(0.0f);
  int64_t d = 0;
  for (; d + 8 <= full; d += 8) {
    acc0 = vfmaq_f32(acc0, vld1q_f32(a + d), vld1q_f32(b + d));
    acc1 = vfmaq_f32(acc1, vld1q_f32(a + d + 4), vld1q_f32(b + d + 4));
  }
  for (; d < full; d += 4) acc0 = vfmaq_f32(acc0, vld1q_f32(a + d), vld1q_f32(b + d));
  float s = vaddvq_f32(vaddq_f32(acc0, acc1));
  for (; d < len; ++d) s += a[d] * b[d];
  return s;
}

void scores_neon(const float* q, const float* k, int64_t stride, int64_t n, int head_dim, float scale,
                 float* out) {
  const int64_t full = head_dim / 4 * 4;
  for (int64_t j = 0; j < n; ++j) out[j] = dot_neon(q, k + j * stride, full, head_dim) * scale;
}

// NV vectors of out (4*NV floats) plus the sum over all n rows, kept in registers.
template <int NV>
void weighted_chunk(const float* p, const float* v, int64_t stride, int64_t n, float* out) {
  float32x4_t acc[NV];
  for (int u = 0; u < NV; ++u) acc[u] = vld1q_f32(out + 4 * u);
  for (int64_t j = 0; j < n; ++j) {
    const float32x4_t w = vdupq_n_f32(p[j]);
    const float* vj = v + j * stride;
    for (int u = 0; u < NV; ++u) acc[u] = vfmaq_f32(acc[u], w, vld1q_f32(vj + 4 * u));
  }
  for (int u = 0; u < NV; ++u) vst1q_f32(out + 4 * u, acc[u]);
}

void weighted_sum_neon(const float* p, const float* v, int64_t stride, int64_t n, int head_dim, float* out) {
  int d = 0;
  for (; d + 32 <= head_dim; d += 32) weighted_chunk<8>(p, v + d, stride, n, out + d);
  for (; d + 4 <= head_dim; d += 4) weighted_chunk<1>(p, v + d, stride, n, out + d);
  for (; d < head_dim; ++d) {
    float acc = out[d];
    for (int64_t j = 0; j < n; ++j) acc += p[j] * v[j * stride + d];
    out[d] = acc;
  }
}

}  // namespace

OpsTable neon_ops() {
  return {rms_norm_neon, softmax_neon, swiglu_neon, add_neon, scores_neon, weighted_sum_neon};
}

}  // namespace navee::ops_detail
