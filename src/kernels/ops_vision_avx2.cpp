// AVX2/FMA versions of the sigmoid-type ViT activations (ops_vision.cpp dispatches here): CLIP's quick_gelu
// runs over every MLP row of every block, and libm's expf per value was a visible share of a tile.

#include "kernels/ops_vision_isa.hpp"
#include "kernels/simd_exp_x86.hpp"

#include <cmath>

namespace navee::kernels {

namespace {

// out[i] = x[i] / (1 + exp(-k x[i])), 8 at a time; the tail through libm.
void sigmoid_scaled(const float* x, int64_t n, float k, float* out) {
  const __m256 vk = _mm256_set1_ps(-k), one = _mm256_set1_ps(1.0f);
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 v = _mm256_loadu_ps(x + i);
    _mm256_storeu_ps(out + i, _mm256_div_ps(v, _mm256_add_ps(one, exp256_ps(_mm256_mul_ps(vk, v)))));
  }
  for (; i < n; ++i) out[i] = x[i] / (1.0f + std::exp(-k * x[i]));
}

}  // namespace

void quick_gelu_avx2(const float* x, int64_t n, float* out) { sigmoid_scaled(x, n, 1.702f, out); }
void silu_avx2(const float* x, int64_t n, float* out) { sigmoid_scaled(x, n, 1.0f, out); }

}  // namespace navee::kernels
