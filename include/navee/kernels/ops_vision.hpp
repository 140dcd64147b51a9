#pragma once
// Element-wise operations of a ViT (CLIP) block and the LLaVA projector: LayerNorm with weight and bias,
// the GELU family, bias adds. Scalar code: these run once per image tile, far from the decode loop.

#include <cstdint>

namespace navee {

// out = (x - mean(x)) / sqrt(var(x) + eps) * weight + bias over one row of n (biased variance, as
// torch.nn.LayerNorm and ggml_norm). weight or bias may be null (then 1 resp. 0). out may alias x.
void layer_norm(const float* x, const float* weight, const float* bias, int64_t n, float eps, float* out);

// out[i] = 0.5 x (1 + erf(x / sqrt(2)))   — the exact GELU (torch's default, HF "gelu")
void gelu(const float* x, int64_t n, float* out);
// out[i] = 0.5 x (1 + tanh(sqrt(2/pi) (x + 0.044715 x^3)))   — ggml_gelu, HF "gelu_new"
void gelu_tanh(const float* x, int64_t n, float* out);
// out[i] = x * sigmoid(1.702 x)   — OpenAI CLIP's activation (HF "quick_gelu")
void quick_gelu(const float* x, int64_t n, float* out);
// out[i] = x * sigmoid(x)
void silu(const float* x, int64_t n, float* out);

// x[r * n + i] += bias[i] for r < rows, i < n.
void add_bias(float* x, const float* bias, int64_t rows, int64_t n);

}  // namespace navee
