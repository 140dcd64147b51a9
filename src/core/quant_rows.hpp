#pragma once
// Per-format row converters behind navee::dequantize_row / quantize_row (core/quant.cpp dispatches).
// Rows are byte streams: blocks are copied in and out with memcpy because a GGUF tensor or a caller's
// buffer need not be aligned for the block struct.

#include "core/quant_blocks.hpp"

#include <bit>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace navee::quant {

template <typename T>
inline T load(const unsigned char* base, int64_t index) {
  T value;
  std::memcpy(&value, base + static_cast<size_t>(index) * sizeof(T), sizeof(T));
  return value;
}

template <typename T>
inline void store(unsigned char* base, int64_t index, const T& value) {
  std::memcpy(base + static_cast<size_t>(index) * sizeof(T), &value, sizeof(T));
}

// ggml's nearest_int: round to nearest, ties to even, by adding 1.5 * 2^23 so that the float adder does the
// rounding. Exact for |x| <= 4194303 (every finite input of the quantizers stays there); beyond that, and
// for NaN, it yields some int without undefined behaviour, as ggml's does.
inline int nearest_int(float x) {
  const float shifted = x + 12582912.f;
  return static_cast<int>(std::bit_cast<uint32_t>(shifted) & 0x007fffffu) - 0x00400000;
}

// The C casts float -> int in ggml's quantizers truncate toward zero. NaN and out-of-range values (from
// inf or NaN weights) give INT32_MIN, as x86's cvttss2si does, instead of undefined behaviour.
inline int32_t truncate_to_int(float v) {
  if (!(v > -2147483648.f && v < 2147483648.f)) return INT32_MIN;
  return static_cast<int32_t>(v);
}

// n is a multiple of the format's block size (the caller checked).
void dequantize_f32(const void* src, float* dst, int64_t n);
void dequantize_f16(const void* src, float* dst, int64_t n);
void dequantize_bf16(const void* src, float* dst, int64_t n);
void dequantize_q4_0(const void* src, float* dst, int64_t n);
void dequantize_q4_1(const void* src, float* dst, int64_t n);
void dequantize_q5_0(const void* src, float* dst, int64_t n);
void dequantize_q5_1(const void* src, float* dst, int64_t n);
void dequantize_q8_0(const void* src, float* dst, int64_t n);
void dequantize_q8_1(const void* src, float* dst, int64_t n);
void dequantize_q2_k(const void* src, float* dst, int64_t n);
void dequantize_q3_k(const void* src, float* dst, int64_t n);
void dequantize_q4_k(const void* src, float* dst, int64_t n);
void dequantize_q5_k(const void* src, float* dst, int64_t n);
void dequantize_q6_k(const void* src, float* dst, int64_t n);
void dequantize_q8_k(const void* src, float* dst, int64_t n);

void quantize_f32(const float* src, void* dst, int64_t n);
void quantize_f16(const float* src, void* dst, int64_t n);
void quantize_bf16(const float* src, void* dst, int64_t n);
void quantize_q4_0(const float* src, void* dst, int64_t n);
void quantize_q4_1(const float* src, void* dst, int64_t n);
void quantize_q5_0(const float* src, void* dst, int64_t n);
void quantize_q5_1(const float* src, void* dst, int64_t n);
void quantize_q8_0(const float* src, void* dst, int64_t n);
void quantize_q8_1(const float* src, void* dst, int64_t n);
void quantize_q2_k(const float* src, void* dst, int64_t n);
void quantize_q3_k(const float* src, void* dst, int64_t n);
void quantize_q4_k(const float* src, void* dst, int64_t n);
void quantize_q5_k(const float* src, void* dst, int64_t n);
void quantize_q6_k(const float* src, void* dst, int64_t n);
void quantize_q8_k(const float* src, void* dst, int64_t n);

}  // namespace navee::quant
