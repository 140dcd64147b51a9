#pragma once
// Small helpers every dot-product kernel needs, inline so that the hot loops do not call out:
// IEEE half / bfloat16 conversions (bit-exact with ggml's reference conversions), ggml's nearest_int and
// the K-quant 6-bit scale unpacking, and a tile adapter for kernels that only have a one-row dot.

#include "vec_dot.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace navee::kernels {

// The tile kernels are instantiated for 1 .. kMaxTileTokens tokens so that their token loops unroll;
// these pick the instantiation at run time. with_token_count(n, run) calls
// run(std::integral_constant<int, n>{}) for 1 <= n <= kMaxTileTokens.
template <typename Run>
inline void with_token_count(int n, Run&& run) {
  static_assert(kMaxTileTokens == 4);
  switch (n) {
    case 1: run(std::integral_constant<int, 1>{}); break;
    case 2: run(std::integral_constant<int, 2>{}); break;
    case 3: run(std::integral_constant<int, 3>{}); break;
    default: run(std::integral_constant<int, 4>{}); break;
  }
}

// Calls run(count, t0) for consecutive groups of tokens [t0, t0 + count), count <= kMaxTileTokens.
template <typename Run>
inline void for_each_token_group(int n_tok, Run&& run) {
  for (int t0 = 0; t0 < n_tok; t0 += kMaxTileTokens)
    with_token_count(std::min(kMaxTileTokens, n_tok - t0), [&](auto count) { run(count, t0); });
}

inline float half_to_float(uint16_t h) {
  // Exponent re-biasing by multiplication handles normals, infinities and NaNs; subnormals go through
  // the magic-number subtraction (the classic branch-free FP16 conversion).
  const uint32_t w = static_cast<uint32_t>(h) << 16;
  const uint32_t sign = w & 0x80000000u;
  const uint32_t two_w = w + w;
  const float normalized = std::bit_cast<float>((two_w >> 4) + (0xE0u << 23)) * 0x1.0p-112f;
  const float denormalized = std::bit_cast<float>((two_w >> 17) | (126u << 23)) - 0.5f;
  const uint32_t bits =
      two_w < (1u << 27) ? std::bit_cast<uint32_t>(denormalized) : std::bit_cast<uint32_t>(normalized);
  return std::bit_cast<float>(sign | bits);
}

inline uint16_t float_to_half(float f) {
  // Round to nearest even, as F16C's vcvtps2ph with immediate 0 and ggml's portable fallback.
  float base = (std::fabs(f) * 0x1.0p+112f) * 0x1.0p-110f;
  const uint32_t w = std::bit_cast<uint32_t>(f);
  const uint32_t shl1_w = w + w;
  const uint32_t sign = w & 0x80000000u;
  uint32_t bias = shl1_w & 0xFF000000u;
  if (bias < 0x71000000u) bias = 0x71000000u;
  base = std::bit_cast<float>((bias >> 1) + 0x07800000u) + base;
  const uint32_t bits = std::bit_cast<uint32_t>(base);
  const uint32_t exp_bits = (bits >> 13) & 0x00007C00u;
  const uint32_t mantissa_bits = bits & 0x00000FFFu;
  const uint32_t nonsign = exp_bits + mantissa_bits;
  return static_cast<uint16_t>((sign >> 16) | (shl1_w > 0xFF000000u ? 0x7E00u : nonsign));
}

inline float bf16_to_float(uint16_t h) { return std::bit_cast<float>(static_cast<uint32_t>(h) << 16); }

inline uint16_t float_to_bf16(float f) {
  const uint32_t u = std::bit_cast<uint32_t>(f);
  if ((u & 0x7fffffffu) > 0x7f800000u) return static_cast<uint16_t>((u >> 16) | 64u);  // quiet NaN
  return static_cast<uint16_t>((u + (0x7fffu + ((u >> 16) & 1u))) >> 16);
}

// ggml's nearest_int: round half to even via the 1.5 * 2^23 trick (valid for |x| < 2^22).
inline int nearest_int(float x) {
  const float v = x + 12582912.f;
  return static_cast<int>(std::bit_cast<uint32_t>(v) & 0x007fffffu) - 0x00400000;
}

// Unpacks the 8 six-bit scales then the 8 six-bit mins of a Q4_K/Q5_K block into 16 bytes. Sub-blocks
// 0..3 keep their low 6 bits in bytes 0..3 (scales) and 4..7 (mins); sub-blocks 4..7 take 4 bits from
// bytes 8..11 and their top 2 bits from the top of bytes 0..7. Done with 32-bit masks, no branches.
inline void unpack_scales_k4(const uint8_t* packed, uint8_t out[16]) {
  constexpr uint32_t kmask1 = 0x3f3f3f3fu, kmask2 = 0x0f0f0f0fu, kmask3 = 0x03030303u;
  uint32_t u[4];
  std::memcpy(u, packed, 12);
  u[3] = ((u[2] >> 4) & kmask2) | (((u[1] >> 6) & kmask3) << 4);
  const uint32_t mins_lo = u[1] & kmask1;
  u[1] = (u[2] & kmask2) | (((u[0] >> 6) & kmask3) << 4);
  u[2] = mins_lo;
  u[0] &= kmask1;
  std::memcpy(out, u, 16);
}

// Q3_K: the 16 six-bit scales, minus 32.
inline void unpack_scales_q3k(const uint8_t* packed, int8_t out[16]) {
  uint32_t aux[4];
  std::memcpy(aux, packed, 12);
  const uint32_t kmask1 = 0x03030303u, kmask2 = 0x0f0f0f0fu;
  const uint32_t tmp = aux[2];
  aux[2] = ((aux[0] >> 4) & kmask2) | (((tmp >> 4) & kmask1) << 4);
  aux[3] = ((aux[1] >> 4) & kmask2) | (((tmp >> 6) & kmask1) << 4);
  aux[0] = (aux[0] & kmask2) | (((tmp >> 0) & kmask1) << 4);
  aux[1] = (aux[1] & kmask2) | (((tmp >> 2) & kmask1) << 4);
  uint8_t bytes[16];
  std::memcpy(bytes, aux, 16);
  for (int j = 0; j < 16; ++j) out[j] = static_cast<int8_t>(bytes[j] - 32);
}

// One weight row against one activation row.
using VecDotFn = float (*)(int64_t n, const std::byte* w, const std::byte* a);

// A tile kernel built from a one-row dot: loops over rows and tokens.
template <VecDotFn Dot>
void tile_from_dot(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a,
                   size_t a_stride, int n_tok, float* out, int64_t out_stride) {
  for (int t = 0; t < n_tok; ++t) {
    for (int r = 0; r < n_rows; ++r) {
      out[t * out_stride + r] = Dot(n, w + static_cast<size_t>(r) * w_stride, a + static_cast<size_t>(t) * a_stride);
    }
  }
}

}  // namespace navee::kernels
