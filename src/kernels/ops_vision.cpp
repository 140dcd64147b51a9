// ViT element-wise ops. Sums are accumulated in double: a row of LayerNorm is at most a few thousand
// values, and the reference (torch, numpy) is at least this exact. quick_gelu and silu take an AVX2 version
// (ops_vision_avx2.cpp, polynomial exp) on x86 SIMD paths; the rest is scalar.
#include <navee/kernels/cpu_features.hpp>
#include <navee/kernels/ops_vision.hpp>

#include "kernels/ops_vision_isa.hpp"

#include <cmath>

namespace navee {

void layer_norm(const float* x, const float* weight, const float* bias, int64_t n, float eps, float* out) {
  if (n <= 0) return;
  double sum = 0;
  for (int64_t i = 0; i < n; ++i) sum += x[i];
  const double mean = sum / static_cast<double>(n);
  double sq = 0;
  for (int64_t i = 0; i < n; ++i) {
    const double d = x[i] - mean;
    sq += d * d;
  }
  const double inv = 1.0 / std::sqrt(sq / static_cast<double>(n) + static_cast<double>(eps));
  for (int64_t i = 0; i < n; ++i) {
    float v = static_cast<float>((x[i] - mean) * inv);
    if (weight != nullptr) v *= weight[i];
    if (bias != nullptr) v += bias[i];
    out[i] = v;
  }
}

void gelu(const float* x, int64_t n, float* out) {
  const float inv_sqrt2 = 0.70710678118654752f;
  for (int64_t i = 0; i < n; ++i) out[i] = 0.5f * x[i] * (1.0f + std::erf(x[i] * inv_sqrt2));
}

void gelu_tanh(const float* x, int64_t n, float* out) {
  const float sqrt_2_over_pi = 0.79788456080286536f;
  for (int64_t i = 0; i < n; ++i) {
    const float v = x[i];
    out[i] = 0.5f * v * (1.0f + std::tanh(sqrt_2_over_pi * v * (1.0f + 0.044715f * v * v)));
  }
}

#if defined(__x86_64__)
namespace {

bool x86_simd() {
  const Isa isa = active_isa();
  return isa == Isa::Avx2 || isa == Isa::Avx512;
}

}  // namespace
#endif

void quick_gelu(const float* x, int64_t n, float* out) {
#if defined(__x86_64__)
  if (x86_simd()) return kernels::quick_gelu_avx2(x, n, out);
#endif
  for (int64_t i = 0; i < n; ++i) out[i] = x[i] / (1.0f + std::exp(-1.702f * x[i]));
}

void silu(const float* x, int64_t n, float* out) {
#if defined(__x86_64__)
  if (x86_simd()) return kernels::silu_avx2(x, n, out);
#endif
  for (int64_t i = 0; i < n; ++i) out[i] = x[i] / (1.0f + std::exp(-x[i]));
}

void add_bias(float* x, const float* bias, int64_t rows, int64_t n) {
  for (int64_t r = 0; r < rows; ++r) {
    float* row = x + r * n;
    for (int64_t i = 0; i < n; ++i) row[i] += bias[i];
  }
}

}  // namespace navee
