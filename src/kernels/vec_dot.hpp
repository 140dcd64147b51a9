#pragma once
// Internal interface between the matrix-product driver (matmul.cpp) and the per-ISA dot-product kernels.
//
// Every weight type has a "vec_dot type" for the activations, as ggml's CPU backend does: a token row of
// x is rounded once into that format (act_quant), then each weight row is dotted with it in integer
// arithmetic where the format allows. The scalar kernels (vec_dot_scalar.cpp) are the specification: they
// follow ggml's generic ggml_vec_dot_*_q8_* integer arithmetic; SIMD kernels must give the same integer
// sums and differ only in the order of the f32 accumulation.

#include <navee/core/dtype.hpp>
#include <navee/kernels/cpu_features.hpp>

#include <cstddef>
#include <cstdint>

namespace navee::kernels {

// Rounds n floats into the activation format (n is a multiple of that format's block size).
using ActQuantFn = void (*)(const float* x, void* dst, int64_t n);

// Dot products of n_rows weight rows (row r at w + r * w_stride) with n_tok activation rows (token t at
// a + t * a_stride): out[t * out_stride + r]. Any n_tok: SIMD kernels unpack each weight block once and
// reuse it for the tokens in groups of kMaxTileTokens (one accumulator per token); the scalar kernels loop.
inline constexpr int kMaxTileTokens = 4;
using VecDotTileFn = void (*)(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a,
                              size_t a_stride, int n_tok, float* out, int64_t out_stride);

struct TypeKernels {
  DType act_type = DType::F32;       // ggml's vec_dot_type for this weight type
  ActQuantFn act_quant = nullptr;    // f32 -> act_type
  VecDotTileFn dot_tile = nullptr;   // weight rows x activation rows
};

// The kernels for `type` on `isa`; an ISA without its own kernel for a type falls back to the next
// narrower path (AVX-512 -> AVX2 -> scalar). Returns false for a type navee cannot multiply.
bool type_kernels(DType type, Isa isa, TypeKernels& out);

// Per-ISA tables: each fills `out` for the types it accelerates and leaves the rest untouched.
// (Declared always; defined only where the ISA's files are built.)
void register_scalar_kernels(DType type, TypeKernels& out);
void register_avx2_kernels(DType type, TypeKernels& out);
void register_avx512_kernels(DType type, TypeKernels& out);
void register_neon_kernels(DType type, TypeKernels& out);

}  // namespace navee::kernels
