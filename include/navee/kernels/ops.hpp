#pragma once
// The element-wise and attention operations of a llama-family block. Each has a scalar reference and,
// where it pays, SIMD paths selected by cpu_features (tested against the reference).

#include <navee/core/thread_pool.hpp>
#include <navee/kernels/matmul.hpp>

#include <cstdint>
#include <span>

namespace navee {

// out = x / sqrt(mean(x^2) + eps) * weight   (one row of n; out may alias x)
void rms_norm(const float* x, const float* weight, int64_t n, float eps, float* out);

enum class RopeStyle {
  Adjacent,  // llama: rotate pairs (2i, 2i+1)        — ggml LLAMA_ROPE_TYPE_NORM
  NeoX,      // GPT-NeoX: rotate pairs (i, i + n_rot/2) — ggml LLAMA_ROPE_TYPE_NEOX
};

struct RopeParams {
  RopeStyle style = RopeStyle::Adjacent;
  int n_rot = 0;             // rotated dimensions per head (<= head_dim; the rest pass through)
  float freq_base = 10000.0f;
  float freq_scale = 1.0f;   // linear position scaling: angle = pos * freq_scale * base^(-2i/n_rot)
};

// Rotates every head of one token's q or k in place. x has n_heads * head_dim values.
void rope(float* x, int n_heads, int head_dim, int64_t pos, const RopeParams& p);

// x = softmax(x) over n values, numerically stable (max subtracted).
void softmax(float* x, int64_t n);

// out[i] = silu(gate[i]) * up[i]
void swiglu(const float* gate, const float* up, int64_t n, float* out);

// swiglu rounded as llama.cpp's CPU backend computes it (ggml_vec_swiglu_f32 on AVX-512: ggml_v_silu's
// polynomial expf); Numerics::LlamaCpp sessions use it. out may alias gate.
void swiglu_llamacpp(const float* gate, const float* up, int64_t n, float* out);

// matmul() for an F16 weight, summed as llama.cpp's CPU backend sums it (llamafile tinyBLAS, AVX-512:
// 16 lanes, each an FMA chain over every 16th column, then one horizontal sum) after the same f16
// rounding of the activations; cols must be a multiple of 16. Numerics::LlamaCpp sessions use it.
void matmul_f16_llamacpp(const WeightMatrix& w, const float* x, int64_t n_tokens, float* out, int64_t out_stride,
                         ThreadPool& pool);

// out[i] = a[i] + b[i]   (residual adds; out may alias a)
void add(const float* a, const float* b, int64_t n, float* out);

// Causal multi-head attention with grouped KV heads (GQA; MQA when n_kv_heads == 1).
// q:   [n_q][n_heads][head_dim], the new tokens at positions pos0 .. pos0 + n_q - 1
// k,v: [n_kv][n_kv_heads][head_dim] cache rows for positions 0 .. n_kv - 1 (n_kv >= pos0 + n_q)
// out: [n_q][n_heads][head_dim]
// Query i attends to cache positions 0 .. pos0 + i (every position 0 .. n_kv - 1 when causal is false,
// as in a ViT encoder). Head h reads KV head h / (n_heads / n_kv_heads).
struct AttentionShape {
  int64_t n_q = 0;
  int64_t pos0 = 0;
  int64_t n_kv = 0;
  int n_heads = 0;
  int n_kv_heads = 0;
  int head_dim = 0;
  float scale = 0.0f;  // usually 1/sqrt(head_dim)
  bool causal = true;  // false: full attention over all n_kv positions (vision encoders)
};
void attention(const float* q, const float* k, const float* v, float* out, const AttentionShape& s,
               ThreadPool& pool);
// The same over an f16 cache (IEEE half bits, the decoder's KV cache): equal, bit for bit, to the f32
// version over the widened values.
void attention(const float* q, const uint16_t* k, const uint16_t* v, float* out, const AttentionShape& s,
               ThreadPool& pool);

// The same attention rounded exactly as llama.cpp's CPU flash attention rounds it for an f16 KV cache,
// for one llama.cpp ubatch: fewer than 64 queries take ggml's per-query path (q in f16, V summed in an
// f16 buffer), 64 or more its tiled f32 path. Slower than
// attention(); used by Numerics::LlamaCpp sessions (docs/numerics.md).
void attention_llamacpp(const float* q, const uint16_t* k, const uint16_t* v, float* out, const AttentionShape& s,
                        ThreadPool& pool);
// For f32 rows that hold f16 values (tests): stored as f16, which is exact for them, then as above.
void attention_llamacpp(const float* q, const float* k, const float* v, float* out, const AttentionShape& s,
                        ThreadPool& pool);

}  // namespace navee
