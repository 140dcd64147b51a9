// Rotary position embedding as ggml computes it (ggml_rope_cache_init + rope_yarn with ext_factor 0 and
// attn_factor 1): pair i rotates by theta_i = freq_scale * pos * base^(-2i/n_rot), where the powers are
// built by repeated multiplication with theta_scale = powf(base, -2/n_rot) exactly as ggml does, so the
// angles round the same way. One cos/sin table per call serves every head of the token.

#include <navee/core/error.hpp>
#include <navee/kernels/ops.hpp>

#include <cmath>
#include <vector>

namespace navee {

void rope(float* x, int n_heads, int head_dim, int64_t pos, const RopeParams& p) {
  if (p.n_rot <= 0 || p.n_rot % 2 != 0 || p.n_rot > head_dim)
    fail("rope: n_rot {} must be even, positive and at most head_dim {}", p.n_rot, head_dim);
  if (n_heads <= 0) fail("rope: n_heads {} must be positive", n_heads);
  if (!(p.freq_base > 0.0f)) fail("rope: freq_base {} must be positive", p.freq_base);

  const int n_pairs = p.n_rot / 2;
  std::vector<float> cos_t(static_cast<size_t>(n_pairs));
  std::vector<float> sin_t(static_cast<size_t>(n_pairs));
  const float theta_scale = std::pow(p.freq_base, -2.0f / static_cast<float>(p.n_rot));
  float theta = static_cast<float>(pos);
  for (int i = 0; i < n_pairs; ++i) {
    const float angle = p.freq_scale * theta;
    cos_t[static_cast<size_t>(i)] = std::cos(angle);
    sin_t[static_cast<size_t>(i)] = std::sin(angle);
    theta *= theta_scale;
  }

  for (int h = 0; h < n_heads; ++h) {
    float* head = x + static_cast<int64_t>(h) * head_dim;
    for (int i = 0; i < n_pairs; ++i) {
      // Adjacent: (2i, 2i+1). NeoX: (i, i + n_rot/2). Dimensions >= n_rot pass through.
      float* a = p.style == RopeStyle::Adjacent ? head + 2 * i : head + i;
      float* b = p.style == RopeStyle::Adjacent ? head + 2 * i + 1 : head + i + n_pairs;
      const float c = cos_t[static_cast<size_t>(i)];
      const float s = sin_t[static_cast<size_t>(i)];
      const float x0 = *a;
      const float x1 = *b;
      *a = x0 * c - x1 * s;
      *b = x0 * s + x1 * c;
    }
  }
}

}  // namespace navee
