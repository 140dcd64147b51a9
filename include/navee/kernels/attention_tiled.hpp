#pragma once
// Full (non-causal) attention for vision encoders, tiled like flash attention: per head and block of
// queries, K and V are walked in tiles of 64 positions with an online softmax, and both products run on
// the packed GEMM's micro-kernel (gemm.hpp). Memory is a few tiles per thread, linear in nothing but the
// head width; no score matrix of the whole sequence is kept.
//
// The result is attention()'s (softmax(scale q k^T) v) up to f32 rounding: the softmax is online rather
// than two-pass, exp is a polynomial good to about 2 ulp. Without a SIMD GEMM path (NEON, NAVEE_ISA=scalar)
// or for a causal shape it is attention() itself.

#include <navee/core/thread_pool.hpp>
#include <navee/kernels/ops.hpp>

namespace navee {

// q: [n_q][n_heads * head_dim], k, v: [n_kv][n_kv_heads * head_dim], out: like q.
void attention_tiled(const float* q, const float* k, const float* v, float* out, const AttentionShape& s,
                     ThreadPool& pool);

}  // namespace navee
