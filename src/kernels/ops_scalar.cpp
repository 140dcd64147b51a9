// The scalar reference for the element-wise ops and the attention building blocks. The arithmetic
// follows ggml's CPU backend (ggml-cpu ops.cpp / vec.h) so that results match llama.cpp:
//   rms_norm: sum of float squares accumulated in double, scale = 1/sqrtf(mean + eps), then y = x*scale
//             and y*weight as two float multiplies (llama.cpp builds it from ggml_rms_norm + ggml_mul);
//   softmax:  max subtracted, expf, the sum in double, then one multiply by (float)(1/sum);
//   silu:     x / (1 + expf(-x)).
// The SIMD files are tested against these functions.

#include "kernels/ops_isa.hpp"

#include <cmath>
#include <limits>

namespace navee::ops_detail {

namespace {

void rms_norm_scalar(const float* x, const float* weight, int64_t n, float eps, float* out) {
  double sum = 0.0;
  for (int64_t i = 0; i < n; ++i) sum += static_cast<double>(x[i] * x[i]);
  const float mean = static_cast<float>(sum / static_cast<double>(n));
  const float scale = 1.0f / std::sqrt(mean + eps);
  for (int64_t i = 0; i < n; ++i) out[i] = (x[i] * scale) * weight[i];
}

void softmax_scalar(float* x, int64_t n) {
  if (n <= 0) return;
  float max = -std::numeric_limits<float>::infinity();
  for (int64_t i = 0; i < n; ++i) max = std::fmax(max, x[i]);
  if (max == -std::numeric_limits<float>::infinity()) {
    // Every entry masked: there is no distribution; return zeros rather than NaNs.
    for (int64_t i = 0; i < n; ++i) x[i] = 0.0f;
    return;
  }
  double sum = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    x[i] = std::exp(x[i] - max);
    sum += static_cast<double>(x[i]);
  }
  const float inv = static_cast<float>(1.0 / sum);
  for (int64_t i = 0; i < n; ++i) x[i] *= inv;
}

void swiglu_scalar(const float* gate, const float* up, int64_t n, float* out) {
  for (int64_t i = 0; i < n; ++i) {
    const float g = gate[i];
    out[i] = g / (1.0f + std::exp(-g)) * up[i];
  }
}

void add_scalar(const float* a, const float* b, int64_t n, float* out) {
  for (int64_t i = 0; i < n; ++i) out[i] = a[i] + b[i];
}

void scores_scalar(const float* q, const float* k, int64_t stride, int64_t n, int head_dim, float scale,
                   float* out) {
  for (int64_t j = 0; j < n; ++j) {
    const float* kj = k + j * stride;
    float dot = 0.0f;
    for (int d = 0; d < head_dim; ++d) dot += q[d] * kj[d];
    out[j] = dot * scale;
  }
}

void weighted_sum_scalar(const float* p, const float* v, int64_t stride, int64_t n, int head_dim, float* out) {
  for (int64_t j = 0; j < n; ++j) {
    const float* vj = v + j * stride;
    const float w = p[j];
    for (int d = 0; d < head_dim; ++d) out[d] += w * vj[d];
  }
}

}  // namespace

OpsTable scalar_ops() {
  return {rms_norm_scalar, softmax_scalar, swiglu_scalar, add_scalar, scores_scalar, weighted_sum_scalar};
}

}  // namespace navee::ops_detail
