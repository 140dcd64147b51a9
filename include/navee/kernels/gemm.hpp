#pragma once
// Matrix products of many token rows against F16, BF16 or F32 weights (the vision encoder's linear
// layers: 577 rows per CLIP tile) as a cache-blocked, packed GEMM: weight panels converted to f32 once
// per panel and reused for every token, activations packed once per call, an MR x NR register-blocked
// FMA micro-kernel (12 x 32 on AVX-512F, 6 x 16 on AVX2), threads over output columns.
//
// Same contract and the same activation rounding as matmul() (f16 for F16 weights, bf16 for BF16, none for
// F32); each output is one FMA chain over the columns in order, so the result does not depend on the ISA
// path or the thread count. Other weight types, few tokens, and CPUs without a SIMD GEMM path (NEON,
// NAVEE_ISA=scalar) take matmul() itself.

#include <navee/core/thread_pool.hpp>
#include <navee/kernels/matmul.hpp>

#include <cstdint>

namespace navee {

// out[t * out_stride + r] = sum_c W[r][c] * round(x[t * cols + c]) for t < n_tokens, r < rows.
void gemm(const WeightMatrix& w, const float* x, int64_t n_tokens, float* out, int64_t out_stride, ThreadPool& pool);

// Whether gemm() takes the packed path for this weight and token count on the active ISA.
bool gemm_packed_path(const WeightMatrix& w, int64_t n_tokens);

}  // namespace navee
