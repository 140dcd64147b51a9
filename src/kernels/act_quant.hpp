#pragma once
// Rounding of an activation row into a weight type's vec_dot format (see vec_dot.hpp). The scalar
// versions reproduce ggml's reference quantizers (quantize_row_q8_0_ref, _q8_1_ref, _q8_K_ref) byte for
// byte; the SIMD versions must give the same bytes (tests compare them).

#include <cstdint>

namespace navee::kernels {

void act_quant_q8_0_scalar(const float* x, void* dst, int64_t n);
void act_quant_q8_1_scalar(const float* x, void* dst, int64_t n);
void act_quant_q8_K_scalar(const float* x, void* dst, int64_t n);
void act_quant_f16_scalar(const float* x, void* dst, int64_t n);
void act_quant_bf16_scalar(const float* x, void* dst, int64_t n);
void act_quant_f32_copy(const float* x, void* dst, int64_t n);
// f32 values rounded to f16 / bf16 precision but kept as f32: the same numbers as act_quant_f16/bf16,
// so SIMD kernels need not convert the activations again for every weight row.
void act_quant_f16_as_f32(const float* x, void* dst, int64_t n);
void act_quant_bf16_as_f32(const float* x, void* dst, int64_t n);

#if defined(__x86_64__)
void act_quant_q8_0_avx2(const float* x, void* dst, int64_t n);
void act_quant_q8_K_avx2(const float* x, void* dst, int64_t n);
void act_quant_f16_avx2(const float* x, void* dst, int64_t n);
#endif
#if defined(__aarch64__)
void act_quant_q8_0_neon(const float* x, void* dst, int64_t n);
void act_quant_q8_K_neon(const float* x, void* dst, int64_t n);
void act_quant_f16_neon(const float* x, void* dst, int64_t n);
#endif

}  // namespace navee::kernels
