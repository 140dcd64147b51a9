#pragma once
// Internal: the inner loops of attention_llamacpp (attention_llamacpp.cpp explains the rounding they
// reproduce). The bodies are compiled twice, portably and with FMA/AVX2 code generation
// (attention_llamacpp_avx2.cpp), from this one text, so that the two cannot drift apart; they live in
// an anonymous namespace so that each translation unit keeps its own copy.
//
// Every fused multiply-add ggml performs is an explicit std::fma here, and contraction is switched off
// below, so the compiler cannot fuse a product into a later sum that ggml rounds separately (e.g. the
// score scaling and the max subtraction). Loops are written so that they vectorize across positions
// (scores) or the head dimension (V) without changing any element's order of operations.

#include <navee/kernels/ops.hpp>

#include "kernels/attention_kv.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace navee::attention_detail {

// One KV head of the f16 cache: position j's row starts at k + j * stride (v likewise).
struct KvHead {
  const uint16_t* k = nullptr;
  const uint16_t* v = nullptr;
  int64_t stride = 0;
  int dim = 0;
  float scale = 0.0f;
};

// Queries [i_begin, i_end) of one head; query i sees positions [0, visible(i)).
struct QueryBlock {
  const float* q = nullptr;  // row of query i: q + i * stride
  float* out = nullptr;      // row of output i: out + i * stride
  int64_t stride = 0;
  int64_t i_begin = 0, i_end = 0;
  int64_t pos0 = 0;
  int64_t n_kv = 0;
  bool causal = true;
  int64_t visible(int64_t i) const { return causal ? pos0 + i + 1 : n_kv; }
};

constexpr int kMaxHeadDim = 256;
constexpr int64_t kTileQ = 64;   // GGML_FA_TILE_Q: ggml's tiled path needs at least this many queries
constexpr int64_t kTileKV = 64;  // GGML_FA_TILE_KV: positions per tile
constexpr int kBlockQueries = 16;

struct LlamaCppRows {
  void (*per_query_f16)(const QueryBlock& b, const KvHead& h);  // ..._f16_one_chunk
  void (*tiled_f32)(const QueryBlock& b, const KvHead& h);      // ..._tiled
  // ggml_vec_swiglu_f32 (AVX-512): out = x / (1 + ggml_v_expf(-x)) * up, 16 lanes at a time
  void (*swiglu)(const float* gate, const float* up, int64_t n, float* out);
  // Rows [r0, r1) of an F16 weight times n_tokens activation rows already rounded to f16 (held as f32),
  // summed in llamafile tinyBLAS's AVX-512 order; cols must be a multiple of 16.
  // row_scratch holds cols floats.
  void (*f16_rows)(const uint16_t* w, int64_t cols, int64_t r0, int64_t r1, const float* x, int64_t n_tokens,
                   float* out, int64_t out_stride, float* row_scratch);
  float (*round_f16)(float x);  // exposed for the kernel test
};

LlamaCppRows llamacpp_rows_portable();
#if defined(__x86_64__)
LlamaCppRows llamacpp_rows_avx2();
#endif

}  // namespace navee::attention_detail

#ifdef NAVEE_ATTENTION_LLAMACPP_ROWS_BODY

// Every fused operation below is an explicit std::fma; nothing else may be contracted (the build also
// passes -ffp-contract=off for these files, src/CMakeLists.txt).
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#else
#pragma GCC optimize("fp-contract=off")
#endif

namespace navee::attention_detail {
namespace {

constexpr float kNegInf = -std::numeric_limits<float>::infinity();

// 2^n for an integral n in -126 .. 127, built from its bits.
[[gnu::always_inline]] inline float pow2(float n) { return std::bit_cast<float>(static_cast<int32_t>(n + 127.0f) << 23); }

// The nearest f16 value (ties to even), as f32; the same as f16_to_f32(f32_to_f16(x)) for finite x,
// without leaving float arithmetic. Normal f16 range: round away the low 13 mantissa bits. Below 2^-14
// f16 is fixed point with step 2^-24: scaling by 2^24 is exact, rint rounds ties to even.
[[gnu::always_inline]] inline float round_f16_value(float x) {
  const float ax = std::fabs(x);
  if (ax >= 65520.0f) return std::copysign(std::numeric_limits<float>::infinity(), x);  // rounds past 65504
  if (ax < 0x1p-14f) return std::rint(x * 0x1p24f) * 0x1p-24f;
  uint32_t u = std::bit_cast<uint32_t>(x);
  u += 0x0FFFu + ((u >> 13) & 1u);
  return std::bit_cast<float>(u & ~0x1FFFu);
}

// ggml_v_expf, AVX-512 variant (ARM optimized-routines expf): the same fused steps lane by lane, then
// _mm512_scalef_ps(j, n) = j * 2^n. This is the common case, branch-free so that it vectorizes; it
// needs -87 <= x <= 0 (the softmax's arguments, max subtracted), where -126 <= n <= 0 and 2^n is a
// normal float, so the product is exact as scalef's.
[[gnu::always_inline]] inline float v_expf_normal(float x) {
  const float r = 0x1.8p23f;
  const float z = std::fma(x, 0x1.715476p+0f, r);
  const float n = z - r;
  const float b = std::fma(-n, 0x1.7f7d1cp-20f, std::fma(-n, 0x1.62e4p-1f, x));
  const float u = b * b;
  const float j = std::fma(std::fma(std::fma(0x1.0e4020p-7f, b, 0x1.573e2ep-5f), u, std::fma(0x1.555e66p-3f, b, 0x1.fffdb6p-2f)),
                           u, std::fma(0x1.ffffecp-1f, b, 1.0f));
  return j * pow2(n);
}

// The rest of ggml_v_expf's range: |n| > 192 saturates to 0 or infinity as ggml's mask blend does;
// otherwise 2^n is applied in two halves that are each normal floats: the first product is exact, so
// the one rounding (into the subnormal range, or overflow to infinity) is scalef's.
float v_expf(float x) {
  if (x >= -87.0f && x <= 0.0f) return v_expf_normal(x);
  const float n = std::fma(x, 0x1.715476p+0f, 0x1.8p23f) - 0x1.8p23f;
  if (std::fabs(n) > 192.0f) return n <= 0.0f ? 0.0f : std::numeric_limits<float>::infinity();
  const float b = std::fma(-n, 0x1.7f7d1cp-20f, std::fma(-n, 0x1.62e4p-1f, x));
  const float u = b * b;
  const float j = std::fma(std::fma(std::fma(0x1.0e4020p-7f, b, 0x1.573e2ep-5f), u, std::fma(0x1.555e66p-3f, b, 0x1.fffdb6p-2f)),
                           u, std::fma(0x1.ffffecp-1f, b, 1.0f));
  const float lo = std::floor(n * 0.5f);
  return (j * pow2(lo)) * pow2(n - lo);
}

// p[t] = ggml_v_expf(p[t] - max) over a tile; vectorized unless a lane falls outside the common case.
void exp_minus_max(float* p, float max) {
  int far_below = 0;
  for (int t = 0; t < kTileKV; ++t) {
    p[t] -= max;
    far_below |= p[t] < -87.0f ? 1 : 0;
  }
  if (far_below != 0) {
    for (int t = 0; t < kTileKV; ++t) p[t] = v_expf(p[t]);
  } else {
    for (int t = 0; t < kTileKV; ++t) p[t] = v_expf_normal(p[t]);
  }
}

// ggml_v_silu(x) * up. ggml_v_expf's argument is unrestricted here, so lanes outside the vectorized
// range take the general version.
void swiglu(const float* gate, const float* up, int64_t n, float* out) {
  constexpr int64_t kChunk = 64;
  float e[kChunk];
  for (int64_t i0 = 0; i0 < n; i0 += kChunk) {
    const int64_t m = std::min(kChunk, n - i0);
    int outside = 0;
    for (int64_t i = 0; i < m; ++i) {
      e[i] = 0.0f - gate[i0 + i];
      outside |= (e[i] >= -87.0f && e[i] <= 0.0f) ? 0 : 1;
    }
    if (outside != 0) {
      for (int64_t i = 0; i < m; ++i) e[i] = v_expf(e[i]);
    } else {
      for (int64_t i = 0; i < m; ++i) e[i] = v_expf_normal(e[i]);
    }
    for (int64_t i = 0; i < m; ++i) out[i0 + i] = (gate[i0 + i] / (1.0f + e[i])) * up[i0 + i];
  }
}

// _mm512_reduce_add_ps as GCC expands it: halves, quarters, then (0+2) + (1+3).
float reduce_add_16(const float* v) {
  float t3[8];
  for (int i = 0; i < 8; ++i) t3[i] = v[i + 8] + v[i];
  float t6[4];
  for (int i = 0; i < 4; ++i) t6[i] = t3[i + 4] + t3[i];
  return (t6[0] + t6[2]) + (t6[1] + t6[3]);
}

// llamafile's tinyBLAS<16, __m512, __m512, ggml_fp16_t, ggml_fp16_t> (the F16 x F16 product llama.cpp
// runs after rounding activations to f16): output (r, t) keeps 16 lanes, lane l an FMA chain over columns
// l, l + 16, l + 32, ..., and ends with hsum = _mm512_reduce_add_ps.
void f16_rows(const uint16_t* w, int64_t cols, int64_t r0, int64_t r1, const float* x, int64_t n_tokens, float* out,
              int64_t out_stride, float* row) {
  for (int64_t r = r0; r < r1; ++r) {
    const uint16_t* wr = w + r * cols;
    for (int64_t c = 0; c < cols; ++c) row[c] = half_to_float(wr[c]);
    // Four tokens at a time: independent FMA chains keep the units busy; each output's order is unchanged.
    int64_t t = 0;
    for (; t + 4 <= n_tokens; t += 4) {
      alignas(64) float acc[4][16] = {};
      for (int64_t c = 0; c < cols; c += 16)
        for (int k = 0; k < 4; ++k)
          for (int l = 0; l < 16; ++l) acc[k][l] = std::fma(row[c + l], x[(t + k) * cols + c + l], acc[k][l]);
      for (int k = 0; k < 4; ++k) out[(t + k) * out_stride + r] = reduce_add_16(acc[k]);
    }
    for (; t < n_tokens; ++t) {
      const float* xt = x + t * cols;
      alignas(64) float acc[16] = {};
      for (int64_t c = 0; c < cols; c += 16)
        for (int l = 0; l < 16; ++l) acc[l] = std::fma(row[c + l], xt[c + l], acc[l]);
      out[t * out_stride + r] = reduce_add_16(acc);
    }
  }
}

void per_query_f16(const QueryBlock& b, const KvHead& h) {
  const int dn = h.dim;
  float q16[kMaxHeadDim];
  float acc[kMaxHeadDim];
  float kj[kMaxHeadDim];
  float vj[kMaxHeadDim];
  for (int64_t i = b.i_begin; i < b.i_end; ++i) {
    const float* q = b.q + i * b.stride;
    for (int d = 0; d < dn; ++d) q16[d] = round_f16_value(q[d]);
    std::fill_n(acc, dn, 0.0f);
    float m = kNegInf;
    float sum = 0.0f;
    const int64_t n = b.visible(i);
    for (int64_t j = 0; j < n; ++j) {
      // ggml_vec_dot_f16 with head_dim < 64 on AVX-512: products (exact in f32) summed in double.
      for (int d = 0; d < dn; ++d) kj[d] = half_to_float(h.k[j * h.stride + d]);
      double dot = 0.0;
      for (int d = 0; d < dn; ++d) dot += static_cast<double>(kj[d] * q16[d]);
      const float s = static_cast<float>(dot) * h.scale;
      float ms = 1.0f;
      float vs = 1.0f;
      if (s > m) {
        ms = std::exp(m - s);
        m = s;
        for (int d = 0; d < dn; ++d) acc[d] = round_f16_value(acc[d] * ms);  // ggml_vec_scale_f16
      } else {
        vs = std::exp(s - m);
      }
      for (int d = 0; d < dn; ++d) vj[d] = half_to_float(h.v[j * h.stride + d]);
      for (int d = 0; d < dn; ++d) acc[d] = round_f16_value(std::fma(vj[d], vs, acc[d]));  // ggml_vec_mad_f16
      sum = std::fma(sum, ms, vs);
    }
    const float inv = sum == 0.0f ? 0.0f : 1.0f / sum;
    float* out = b.out + i * b.stride;
    for (int d = 0; d < dn; ++d) out[d] = acc[d] * inv;
  }
}

void tiled_f32(const QueryBlock& b, const KvHead& h) {
  const int dn = h.dim;
  const int64_t nq = b.i_end - b.i_begin;
  float m[kBlockQueries];
  float sum[kBlockQueries];
  std::fill_n(m, nq, kNegInf);
  std::fill_n(sum, nq, 0.0f);
  for (int64_t i = b.i_begin; i < b.i_end; ++i) std::fill_n(b.out + i * b.stride, dn, 0.0f);
  alignas(64) float kt[kMaxHeadDim * kTileKV];  // the K tile transposed: kt[d * kTileKV + t]
  alignas(64) float vt[kTileKV * kMaxHeadDim];  // the V tile widened: vt[t * dn + d]
  alignas(64) float p[kTileKV];
  const int64_t width = b.visible(b.i_end - 1);
  for (int64_t j0 = 0; j0 < width; j0 += kTileKV) {
    const int64_t nt = std::min(kTileKV, width - j0);
    for (int64_t t = 0; t < nt; ++t)
      for (int d = 0; d < dn; ++d) kt[d * kTileKV + t] = half_to_float(h.k[(j0 + t) * h.stride + d]);
    for (int64_t t = nt; t < kTileKV; ++t)
      for (int d = 0; d < dn; ++d) kt[d * kTileKV + t] = 0.0f;
    for (int64_t t = 0; t < nt; ++t)
      for (int d = 0; d < dn; ++d) vt[t * dn + d] = half_to_float(h.v[(j0 + t) * h.stride + d]);
    for (int64_t i = b.i_begin; i < b.i_end; ++i) {
      const int64_t n = std::min(kTileKV, b.visible(i) - j0);
      if (n <= 0) continue;  // the whole tile is masked for this query
      const float* q = b.q + i * b.stride;
      // simd_gemm: one fused multiply-add chain over the head dimension per score, from zero.
      for (int64_t t = 0; t < kTileKV; ++t) p[t] = 0.0f;
      for (int d = 0; d < dn; ++d) {
        const float qd = q[d];
        const float* row = kt + d * kTileKV;
        for (int64_t t = 0; t < kTileKV; ++t) p[t] = std::fma(row[t], qd, p[t]);
      }
      for (int t = 0; t < kTileKV; ++t) p[t] *= h.scale;
      for (int t = static_cast<int>(n); t < kTileKV; ++t) p[t] = kNegInf;
      float tile_max = kNegInf;
      for (int t = 0; t < kTileKV; ++t) tile_max = p[t] > tile_max ? p[t] : tile_max;
      const int64_t qi = i - b.i_begin;
      float* out = b.out + i * b.stride;
      const float m_new = std::fmax(m[qi], tile_max);
      if (m_new > m[qi]) {
        const float ms = std::exp(m[qi] - m_new);
        for (int d = 0; d < dn; ++d) out[d] *= ms;
        sum[qi] *= ms;
      }
      m[qi] = m_new;
      // ggml_vec_soft_max_f32: 16 lanes at a time, each group reduced in f32, the groups in double.
      exp_minus_max(p, m_new);
      double tile_sum = 0.0;
      for (int64_t l = 0; l < kTileKV; l += 16) tile_sum += static_cast<double>(reduce_add_16(p + l));
      sum[qi] = static_cast<float>(static_cast<double>(sum[qi]) + tile_sum);
      // simd_gemm: out[d] takes p[t] * v[t][d] as an FMA chain over t; masked t have p = 0 and would
      // leave out[d] as it is, so they are skipped.
      for (int64_t t = 0; t < n; ++t) {
        const float pt = p[t];
        const float* vrow = vt + t * dn;
        for (int d = 0; d < dn; ++d) out[d] = std::fma(pt, vrow[d], out[d]);
      }
    }
  }
  for (int64_t i = b.i_begin; i < b.i_end; ++i) {
    const int64_t qi = i - b.i_begin;
    const float inv = sum[qi] == 0.0f ? 0.0f : 1.0f / sum[qi];
    float* out = b.out + i * b.stride;
    for (int d = 0; d < dn; ++d) out[d] *= inv;
  }
}

}  // namespace
}  // namespace navee::attention_detail

#endif  // NAVEE_ATTENTION_LLAMACPP_ROWS_BODY
