// Dequantization of ggml's 256-element super-block formats (Q2_K..Q6_K, Q8_K), in the same order of float
// operations as ggml's dequantize_row_*: the results are bit-identical.

#include "core/quant_rows.hpp"
#include "core/quant_kscales.hpp"

#include <navee/core/dtype.hpp>

namespace navee::quant {

using namespace navee::blocks;

void dequantize_q2_k(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  float* y = dst;
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const auto b = load<block_q2_K>(bytes, i);
    const float d = f16_to_f32(b.d);
    const float min = f16_to_f32(b.dmin);
    const uint8_t* q = b.qs;
    int is = 0;
    // 128 elements per 32 bytes of qs: four 2-bit planes, each split in two groups of 16 with their own
    // 4-bit scale (low nibble) and min (high nibble).
    for (int half = 0; half < QK_K; half += 128) {
      for (int shift = 0; shift < 8; shift += 2) {
        for (int group = 0; group < 2; ++group) {
          const uint8_t sc = b.scales[is++];
          const float dl = d * static_cast<float>(sc & 0xf);
          const float ml = min * static_cast<float>(sc >> 4);
          for (int l = 0; l < 16; ++l)
            *y++ = dl * static_cast<float>((q[l + 16 * group] >> shift) & 3) - ml;
        }
      }
      q += 32;
    }
  }
}

void dequantize_q3_k(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  float* y = dst;
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const auto b = load<block_q3_K>(bytes, i);
    const float d_all = f16_to_f32(b.d);
    const auto scales = unpack_q3_k_scales(b.scales);
    const uint8_t* q = b.qs;
    const uint8_t* hm = b.hmask;
    uint8_t m = 1;
    int is = 0;
    for (int half = 0; half < QK_K; half += 128) {
      for (int shift = 0; shift < 8; shift += 2) {
        for (int group = 0; group < 2; ++group) {
          const float dl = d_all * static_cast<float>(scales[is++] - 32);
          for (int l = 0; l < 16; ++l) {
            const int low = (q[l + 16 * group] >> shift) & 3;
            // The high bit is stored inverted: clear means "subtract 4".
            const int value = low - ((hm[l + 16 * group] & m) != 0 ? 0 : 4);
            *y++ = dl * static_cast<float>(value);
          }
        }
        m = static_cast<uint8_t>(m << 1);
      }
      q += 32;
    }
  }
}

void dequantize_q4_k(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  float* y = dst;
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const auto b = load<block_q4_K>(bytes, i);
    const float d = f16_to_f32(b.d);
    const float min = f16_to_f32(b.dmin);
    const uint8_t* q = b.qs;
    for (int is = 0; is < QK_K / 32; is += 2) {
      const ScaleMin s1 = k4_scale_min(is, b.scales);
      const ScaleMin s2 = k4_scale_min(is + 1, b.scales);
      const float d1 = d * static_cast<float>(s1.scale);
      const float m1 = min * static_cast<float>(s1.min);
      const float d2 = d * static_cast<float>(s2.scale);
      const float m2 = min * static_cast<float>(s2.min);
      for (int l = 0; l < 32; ++l) *y++ = d1 * static_cast<float>(q[l] & 0xf) - m1;
      for (int l = 0; l < 32; ++l) *y++ = d2 * static_cast<float>(q[l] >> 4) - m2;
      q += 32;
    }
  }
}

void dequantize_q5_k(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  float* y = dst;
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const auto b = load<block_q5_K>(bytes, i);
    const float d = f16_to_f32(b.d);
    const float min = f16_to_f32(b.dmin);
    const uint8_t* ql = b.qs;
    const uint8_t* qh = b.qh;
    unsigned u1 = 1;
    unsigned u2 = 2;
    for (int is = 0; is < QK_K / 32; is += 2) {
      const ScaleMin s1 = k4_scale_min(is, b.scales);
      const ScaleMin s2 = k4_scale_min(is + 1, b.scales);
      const float d1 = d * static_cast<float>(s1.scale);
      const float m1 = min * static_cast<float>(s1.min);
      const float d2 = d * static_cast<float>(s2.scale);
      const float m2 = min * static_cast<float>(s2.min);
      for (int l = 0; l < 32; ++l)
        *y++ = d1 * static_cast<float>((ql[l] & 0xf) + ((qh[l] & u1) != 0 ? 16 : 0)) - m1;
      for (int l = 0; l < 32; ++l)
        *y++ = d2 * static_cast<float>((ql[l] >> 4) + ((qh[l] & u2) != 0 ? 16 : 0)) - m2;
      ql += 32;
      u1 <<= 2;
      u2 <<= 2;
    }
  }
}

void dequantize_q6_k(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  float* y = dst;
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const auto b = load<block_q6_K>(bytes, i);
    const float d = f16_to_f32(b.d);
    const uint8_t* ql = b.ql;
    const uint8_t* qh = b.qh;
    const int8_t* sc = b.scales;
    for (int half = 0; half < QK_K; half += 128) {
      for (int l = 0; l < 32; ++l) {
        const int is = l / 16;
        const int q1 = ((ql[l] & 0xf) | (((qh[l] >> 0) & 3) << 4)) - 32;
        const int q2 = ((ql[l + 32] & 0xf) | (((qh[l] >> 2) & 3) << 4)) - 32;
        const int q3 = ((ql[l] >> 4) | (((qh[l] >> 4) & 3) << 4)) - 32;
        const int q4 = ((ql[l + 32] >> 4) | (((qh[l] >> 6) & 3) << 4)) - 32;
        y[l] = d * static_cast<float>(sc[is]) * static_cast<float>(q1);
        y[l + 32] = d * static_cast<float>(sc[is + 2]) * static_cast<float>(q2);
        y[l + 64] = d * static_cast<float>(sc[is + 4]) * static_cast<float>(q3);
        y[l + 96] = d * static_cast<float>(sc[is + 6]) * static_cast<float>(q4);
      }
      y += 128;
      ql += 64;
      qh += 32;
      sc += 8;
    }
  }
}

void dequantize_q8_k(const void* src, float* dst, int64_t n) {
  const auto* bytes = static_cast<const unsigned char*>(src);
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const auto b = load<block_q8_K>(bytes, i);
    for (int j = 0; j < QK_K; ++j) dst[i * QK_K + j] = b.d * static_cast<float>(b.qs[j]);
  }
}

}  // namespace navee::quant
