#pragma once
// The packed 6-bit scales of the K-quant super-blocks, shared by their dequantizers and quantizers.

#include <array>
#include <cstdint>
#include <cstring>

namespace navee::quant {

struct ScaleMin {
  uint8_t scale;
  uint8_t min;
};

// Q4_K/Q5_K: 8 scales and 8 mins of 6 bits in 12 bytes. Sub-blocks 0-3 keep theirs in the low 6 bits of
// bytes 0-3 (scales) and 4-7 (mins); sub-blocks 4-7 use the nibbles of bytes 8-11 plus the two top bits
// of bytes 0-7.
inline ScaleMin k4_scale_min(int j, const uint8_t* q) {
  if (j < 4) return {static_cast<uint8_t>(q[j] & 63), static_cast<uint8_t>(q[j + 4] & 63)};
  return {static_cast<uint8_t>((q[j + 4] & 0xf) | ((q[j - 4] >> 6) << 4)),
          static_cast<uint8_t>((q[j + 4] >> 4) | ((q[j] >> 6) << 4))};
}

// Q3_K: 16 scales of 6 bits (stored +32) in 12 bytes: low nibbles in bytes 0-7 (scales 0-7 low nibble,
// 8-15 high nibble), the two top bits of scale j at bits 2*(j/4) of byte 8 + j%4.
inline std::array<int8_t, 16> unpack_q3_k_scales(const uint8_t* packed) {
  uint32_t aux[4];
  std::memcpy(aux, packed, 12);
  constexpr uint32_t kmask1 = 0x03030303u;
  constexpr uint32_t kmask2 = 0x0f0f0f0fu;
  const uint32_t tmp = aux[2];
  aux[2] = ((aux[0] >> 4) & kmask2) | (((tmp >> 4) & kmask1) << 4);
  aux[3] = ((aux[1] >> 4) & kmask2) | (((tmp >> 6) & kmask1) << 4);
  aux[0] = (aux[0] & kmask2) | (((tmp >> 0) & kmask1) << 4);
  aux[1] = (aux[1] & kmask2) | (((tmp >> 2) & kmask1) << 4);
  std::array<int8_t, 16> scales;
  std::memcpy(scales.data(), aux, 16);
  return scales;
}

}  // namespace navee::quant
