#pragma once
// Matrix products of many token rows against F16, BF16 or F32 weights (the vision encoder's linear
// layers: 577 rows per CLIP tile) as a cache-blocked, packed GEMM: weight panels converted to f32 once
// per panel and reused for every token, activations packed once per call, an MR x NR register-blocked
// FMA micro-kernel (12 x 32 on AVX-512F, 6 x 16 on AVX2; bf16 pairs through vdpbf16ps where the CPU has
// AVX-512 BF16, see GemmPrecision), threads over output columns.
//
// Same contract and the same activation rounding as matmul() (f16 for F16 weights, bf16 for BF16, none for
// F32); on the f32 kernels each output is one FMA chain over the columns in order, so the result does not
// depend on the ISA path or the thread count (the bf16 pair kernel: see GemmPrecision). Other weight types, few tokens,
// and CPUs without a SIMD GEMM path (NEON, NAVEE_ISA=scalar) take matmul() itself.

#include <navee/core/thread_pool.hpp>
#include <navee/kernels/matmul.hpp>

#include <cstdint>

namespace navee {

// How much precision the products may give up for speed.
//   Exact: the weights as stored, the activations rounded as above. On CPUs with AVX-512 BF16 (navee's
//     `avx512` path) BF16 weights run on vdpbf16ps: the same products, each output's two adds per pair of
//     columns in the instruction's order and denormals as zero, so within f32 rounding of the FMA chain.
//   Bf16: F16 weights too are rounded to bf16 and run on vdpbf16ps, with activations rounded to bf16,
//     where the CPU has AVX-512 BF16 (twice the products per instruction); elsewhere as Exact, which would
//     not be faster in bf16. Results then depend on the CPU, by about bf16's rounding (2^-9 relative per
//     operand): docs/numerics.md gives the measured effect on the CLIP golden tiles.
enum class GemmPrecision { Exact, Bf16 };

// out[t * out_stride + r] = sum_c W[r][c] * round(x[t * cols + c]) for t < n_tokens, r < rows.
void gemm(const WeightMatrix& w, const float* x, int64_t n_tokens, float* out, int64_t out_stride, ThreadPool& pool,
          GemmPrecision precision = GemmPrecision::Exact);

// Whether gemm() takes the packed path for this weight and token count on the active ISA.
bool gemm_packed_path(const WeightMatrix& w, int64_t n_tokens);
// Whether gemm() runs products against `type` weights on bf16 pairs at `precision` on this CPU.
bool gemm_runs_bf16(DType type, GemmPrecision precision);

}  // namespace navee
