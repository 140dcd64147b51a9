#pragma once
// Internal: reading an f16 KV cache. The decoder stores K and V rows as IEEE half (what llama.cpp's
// cache holds, half the memory of f32); the attention kernels widen a tile of rows into f32 scratch and
// run their f32 loops on it. Widening is exact, so the results equal those over an f32 cache holding the
// same values, bit for bit.

#include <bit>
#include <cstdint>

namespace navee::attention_detail {

// IEEE half to float, branch-free so that it vectorizes: the 15 magnitude bits moved into float position
// are the value times 2^-112 (subnormal halves too), so one exact multiply rescales; infinities and NaNs
// keep their class.
[[gnu::always_inline]] inline float half_to_float(uint16_t h) {
  const uint32_t mag = static_cast<uint32_t>(h & 0x7FFFu) << 13;
  const float f = std::bit_cast<float>(mag) * 0x1p112f;
  const float special = std::bit_cast<float>(mag | 0x7F800000u);
  const float v = (h & 0x7C00u) == 0x7C00u ? special : f;
  return (h & 0x8000u) != 0 ? -v : v;
}

// dst[r * dim + d] = src[r * src_stride + d] as f32, for r < n_rows, d < dim (F16C where the CPU has it).
void widen_f16_rows(const uint16_t* src, int64_t src_stride, int64_t n_rows, int64_t dim, float* dst);

void widen_f16_rows_portable(const uint16_t* src, int64_t src_stride, int64_t n_rows, int64_t dim, float* dst);
#if defined(__x86_64__)
void widen_f16_rows_f16c(const uint16_t* src, int64_t src_stride, int64_t n_rows, int64_t dim, float* dst);
#endif

}  // namespace navee::attention_detail
