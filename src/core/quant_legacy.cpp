// Dequantization of ggml's 32-element block formats (Q4_0, Q4_1, Q5_0, Q5_1, Q8_0, Q8_1), written in
// the same order of float operations as ggml's dequantize_row_* so that results are bit-identical.

#include "core/quant_rows.hpp"

#include <navee/core/dtype.hpp>

namespace navee::quant {

using namespace navee::blocks;

void dequantize_q4_0(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  for (int64_t i = 0; i < n / QK4_0; ++i) {
    const auto b = load<block_q4_0>(bytes, i);
    const float d = f16_to_f32(b.d);
    float* y = dst + i * QK4_0;
    for (int j = 0; j < QK4_0 / 2; ++j) {
      const int x0 = (b.qs[j] & 0x0f) - 8;
      const int x1 = (b.qs[j] >> 4) - 8;
      y[j] = static_cast<float>(x0) * d;
      y[j + QK4_0 / 2] = static_cast<float>(x1) * d;
    }
  }
}

void dequantize_q4_1(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  for (int64_t i = 0; i < n / QK4_1; ++i) {
    const auto b = load<block_q4_1>(bytes, i);
    const float d = f16_to_f32(b.d);
    const float m = f16_to_f32(b.m);
    float* y = dst + i * QK4_1;
    for (int j = 0; j < QK4_1 / 2; ++j) {
      y[j] = static_cast<float>(b.qs[j] & 0x0f) * d + m;
      y[j + QK4_1 / 2] = static_cast<float>(b.qs[j] >> 4) * d + m;
    }
  }
}

namespace {
// The fifth bits of Q5_0/Q5_1: bit j of qh belongs to element j (low nibbles, j < 16) and bit j + 16 to
// element j + 16 (high nibbles).
uint32_t fifth_bits(const uint8_t (&qh)[4]) {
  uint32_t bits;
  std::memcpy(&bits, qh, sizeof(bits));
  return bits;
}
}  // namespace

void dequantize_q5_0(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  for (int64_t i = 0; i < n / QK5_0; ++i) {
    const auto b = load<block_q5_0>(bytes, i);
    const float d = f16_to_f32(b.d);
    const uint32_t qh = fifth_bits(b.qh);
    float* y = dst + i * QK5_0;
    for (int j = 0; j < QK5_0 / 2; ++j) {
      const uint32_t h0 = ((qh >> j) << 4) & 0x10u;
      const uint32_t h1 = (qh >> (j + 12)) & 0x10u;
      const int x0 = static_cast<int>((b.qs[j] & 0x0fu) | h0) - 16;
      const int x1 = static_cast<int>((b.qs[j] >> 4) | h1) - 16;
      y[j] = static_cast<float>(x0) * d;
      y[j + QK5_0 / 2] = static_cast<float>(x1) * d;
    }
  }
}

void dequantize_q5_1(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  for (int64_t i = 0; i < n / QK5_1; ++i) {
    const auto b = load<block_q5_1>(bytes, i);
    const float d = f16_to_f32(b.d);
    const float m = f16_to_f32(b.m);
    const uint32_t qh = fifth_bits(b.qh);
    float* y = dst + i * QK5_1;
    for (int j = 0; j < QK5_1 / 2; ++j) {
      const uint32_t h0 = ((qh >> j) << 4) & 0x10u;
      const uint32_t h1 = (qh >> (j + 12)) & 0x10u;
      y[j] = static_cast<float>((b.qs[j] & 0x0fu) | h0) * d + m;
      y[j + QK5_1 / 2] = static_cast<float>((b.qs[j] >> 4) | h1) * d + m;
    }
  }
}

void dequantize_q8_0(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  for (int64_t i = 0; i < n / QK8_0; ++i) {
    const auto b = load<block_q8_0>(bytes, i);
    const float d = f16_to_f32(b.d);
    for (int j = 0; j < QK8_0; ++j) dst[i * QK8_0 + j] = static_cast<float>(b.qs[j]) * d;
  }
}

// ggml has no dequantizer for Q8_1 (it is only an activation format); this one reads it like Q8_0, the
// stored sum s being redundant.
void dequantize_q8_1(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  for (int64_t i = 0; i < n / QK8_1; ++i) {
    const auto b = load<block_q8_1>(bytes, i);
    const float d = f16_to_f32(b.d);
    for (int j = 0; j < QK8_1; ++j) dst[i * QK8_1 + j] = static_cast<float>(b.qs[j]) * d;
  }
}

}  // namespace navee::quant
