// ggml's reference quantizers for the K-quant super-blocks (quantize_row_q{2..6}_K_ref, q8_K). Without an
// importance matrix llama.cpp makes Q2_K..Q6_K files with exactly these, so the bytes can be reproduced;
// Q8_K is the activation format the K-quant dot products pair with.

#include "core/quant_kscales.hpp"
#include "core/quant_rows.hpp"
#include "core/quantize_ksearch.hpp"

#include <navee/core/dtype.hpp>

#include <algorithm>

namespace navee::quant {

using namespace navee::blocks;

namespace {

// Packs four 2-bit planes of 32 elements each (elements l, l+32, l+64, l+96) into 32 bytes.
void pack_2bit_planes(const uint8_t* L, uint8_t* qs) {
  for (int j = 0; j < QK_K; j += 128) {
    for (int l = 0; l < 32; ++l) {
      qs[j / 4 + l] = static_cast<uint8_t>(L[j + l] | (L[j + l + 32] << 2) | (L[j + l + 64] << 4) |
                                           (L[j + l + 96] << 6));
    }
  }
}

// Q4_K/Q5_K 6-bit scale and min of sub-block j (see k4_scale_min for the layout).
void pack_k4_scale_min(int j, uint8_t ls, uint8_t lm, uint8_t* scales) {
  if (j < 4) {
    scales[j] = ls;
    scales[j + 4] = lm;
  } else {
    scales[j + 4] = static_cast<uint8_t>((ls & 0xf) | ((lm & 0xf) << 4));
    scales[j - 4] = static_cast<uint8_t>(scales[j - 4] | ((ls >> 4) << 6));
    scales[j] = static_cast<uint8_t>(scales[j] | ((lm >> 4) << 6));
  }
}

// Shared by Q4_K and Q5_K: 8 sub-blocks of 32 with an asymmetric search each, their scales and mins
// quantized to 6 bits against the super-block's d and dmin, then every element re-quantized against the
// rounded scales. Fills d, dmin, scales and the levels L (0..nmax).
struct KBlockHeader {
  uint16_t d;
  uint16_t dmin;
  uint8_t scales[K_SCALE_SIZE];
};

KBlockHeader quantize_k4_levels(const float* x, int nmax, float rmin, int nstep, uint8_t* L) {
  uint8_t Laux[32];
  float weights[32];
  float mins[QK_K / 32];
  float scales[QK_K / 32];
  float max_scale = 0;  // the min is subtracted, so scales are positive
  float max_min = 0;
  for (int j = 0; j < QK_K / 32; ++j) {
    float sum_x2 = 0;
    for (int l = 0; l < 32; ++l) sum_x2 += x[32 * j + l] * x[32 * j + l];
    const float av_x = std::sqrt(sum_x2 / 32);
    for (int l = 0; l < 32; ++l) weights[l] = av_x + std::fabs(x[32 * j + l]);
    scales[j] = make_qkx2_quants(32, nmax, x + 32 * j, weights, L + 32 * j, &mins[j], Laux, rmin, 0.1f, nstep,
                                 false);
    if (scales[j] > max_scale) max_scale = scales[j];
    if (mins[j] > max_min) max_min = mins[j];
  }

  KBlockHeader h{};
  const float inv_scale = max_scale > 0 ? 63.f / max_scale : 0.f;
  const float inv_min = max_min > 0 ? 63.f / max_min : 0.f;
  for (int j = 0; j < QK_K / 32; ++j) {
    // ggml converts to uint8_t before clamping (modulo 256); kept for identical bytes.
    const auto ls = std::min<uint8_t>(63, static_cast<uint8_t>(nearest_int(inv_scale * scales[j])));
    const auto lm = std::min<uint8_t>(63, static_cast<uint8_t>(nearest_int(inv_min * mins[j])));
    pack_k4_scale_min(j, ls, lm, h.scales);
  }
  h.d = f32_to_f16(max_scale / 63.f);
  h.dmin = f32_to_f16(max_min / 63.f);

  for (int j = 0; j < QK_K / 32; ++j) {
    const ScaleMin sm = k4_scale_min(j, h.scales);
    const float d = f16_to_f32(h.d) * static_cast<float>(sm.scale);
    if (d == 0.0f) continue;
    const float dm = f16_to_f32(h.dmin) * static_cast<float>(sm.min);
    for (int ii = 0; ii < 32; ++ii) {
      const int l = nearest_int((x[32 * j + ii] + dm) / d);
      L[32 * j + ii] = static_cast<uint8_t>(std::max(0, std::min(nmax, l)));
    }
  }
  return h;
}

}  // namespace

void quantize_q2_k(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  constexpr float q4scale = 15.f;
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const float* x = src + i * QK_K;
    uint8_t L[QK_K];
    uint8_t Laux[16];
    float weights[16];
    float mins[QK_K / 16];
    float scales[QK_K / 16];
    float max_scale = 0;
    float max_min = 0;
    for (int j = 0; j < QK_K / 16; ++j) {
      for (int l = 0; l < 16; ++l) weights[l] = std::fabs(x[16 * j + l]);
      scales[j] = make_qkx2_quants(16, 3, x + 16 * j, weights, L + 16 * j, &mins[j], Laux, -0.5f, 0.1f, 15, true);
      if (scales[j] > max_scale) max_scale = scales[j];
      if (mins[j] > max_min) max_min = mins[j];
    }

    block_q2_K b{};
    if (max_scale > 0) {
      const float iscale = q4scale / max_scale;
      for (int j = 0; j < QK_K / 16; ++j) b.scales[j] = static_cast<uint8_t>(nearest_int(iscale * scales[j]));
      b.d = f32_to_f16(max_scale / q4scale);
    } else {
      b.d = f32_to_f16(0.f);
    }
    if (max_min > 0) {
      const float iscale = q4scale / max_min;
      for (int j = 0; j < QK_K / 16; ++j)
        b.scales[j] = static_cast<uint8_t>(b.scales[j] | (nearest_int(iscale * mins[j]) << 4));
      b.dmin = f32_to_f16(max_min / q4scale);
    } else {
      b.dmin = f32_to_f16(0.f);
    }
    for (int j = 0; j < QK_K / 16; ++j) {
      const float d = f16_to_f32(b.d) * static_cast<float>(b.scales[j] & 0xf);
      if (d == 0.0f) continue;
      const float dm = f16_to_f32(b.dmin) * static_cast<float>(b.scales[j] >> 4);
      for (int ii = 0; ii < 16; ++ii) {
        const int l = nearest_int((x[16 * j + ii] + dm) / d);
        L[16 * j + ii] = static_cast<uint8_t>(std::max(0, std::min(3, l)));
      }
    }
    pack_2bit_planes(L, b.qs);
    store(bytes, i, b);
  }
}

void quantize_q3_k(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const float* x = src + i * QK_K;
    int8_t L[QK_K];
    float scales[QK_K / 16];
    float max_scale = 0;
    float amax = 0;
    for (int j = 0; j < QK_K / 16; ++j) {
      scales[j] = make_q3_quants(16, 4, x + 16 * j, L + 16 * j, true);
      const float scale = std::fabs(scales[j]);
      if (scale > amax) {
        amax = scale;
        max_scale = scales[j];
      }
    }

    block_q3_K b{};
    if (max_scale != 0.0f) {
      const float iscale = -32.f / max_scale;
      for (int j = 0; j < QK_K / 16; ++j) {
        int l = static_cast<int8_t>(nearest_int(iscale * scales[j]));
        l = std::max(-32, std::min(31, l)) + 32;
        if (j < 8) {
          b.scales[j] = static_cast<uint8_t>(l & 0xf);
        } else {
          b.scales[j - 8] = static_cast<uint8_t>(b.scales[j - 8] | ((l & 0xf) << 4));
        }
        l >>= 4;
        b.scales[j % 4 + 8] = static_cast<uint8_t>(b.scales[j % 4 + 8] | (l << (2 * (j / 4))));
      }
      b.d = f32_to_f16(1 / iscale);
    } else {
      b.d = f32_to_f16(0.f);
    }

    const auto unpacked = unpack_q3_k_scales(b.scales);
    for (int j = 0; j < QK_K / 16; ++j) {
      const float d = f16_to_f32(b.d) * static_cast<float>(unpacked[j] - 32);
      if (d == 0.0f) continue;
      for (int ii = 0; ii < 16; ++ii) {
        const int l = nearest_int(x[16 * j + ii] / d);
        L[16 * j + ii] = static_cast<int8_t>(std::max(-4, std::min(3, l)) + 4);
      }
    }

    // High bit of element j goes to bit j / 32 of hmask[j % 32]; the low two bits to the 2-bit planes.
    uint8_t low[QK_K];
    for (int j = 0; j < QK_K; ++j) {
      if (L[j] > 3) {
        b.hmask[j % 32] = static_cast<uint8_t>(b.hmask[j % 32] | (1u << (j / 32)));
        L[j] = static_cast<int8_t>(L[j] - 4);
      }
      low[j] = static_cast<uint8_t>(L[j]);
    }
    pack_2bit_planes(low, b.qs);
    store(bytes, i, b);
  }
}

void quantize_q4_k(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK_K; ++i) {
    uint8_t L[QK_K];
    const KBlockHeader h = quantize_k4_levels(src + i * QK_K, 15, -1.f, 20, L);
    block_q4_K b{};
    b.d = h.d;
    b.dmin = h.dmin;
    std::memcpy(b.scales, h.scales, sizeof(b.scales));
    for (int j = 0; j < QK_K; j += 64) {
      for (int l = 0; l < 32; ++l) b.qs[j / 2 + l] = static_cast<uint8_t>(L[j + l] | (L[j + l + 32] << 4));
    }
    store(bytes, i, b);
  }
}

void quantize_q5_k(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK_K; ++i) {
    uint8_t L[QK_K];
    const KBlockHeader h = quantize_k4_levels(src + i * QK_K, 31, -0.5f, 15, L);
    block_q5_K b{};
    b.d = h.d;
    b.dmin = h.dmin;
    std::memcpy(b.scales, h.scales, sizeof(b.scales));
    // Low nibbles as in Q4_K; the fifth bit of elements n + j and n + j + 32 (n = 0, 64, ..) goes to
    // bits 2n/64 and 2n/64 + 1 of qh[j].
    uint8_t m1 = 1;
    uint8_t m2 = 2;
    for (int base = 0; base < QK_K; base += 64) {
      for (int j = 0; j < 32; ++j) {
        int l1 = L[base + j];
        if (l1 > 15) {
          l1 -= 16;
          b.qh[j] = static_cast<uint8_t>(b.qh[j] | m1);
        }
        int l2 = L[base + j + 32];
        if (l2 > 15) {
          l2 -= 16;
          b.qh[j] = static_cast<uint8_t>(b.qh[j] | m2);
        }
        b.qs[base / 2 + j] = static_cast<uint8_t>(l1 | (l2 << 4));
      }
      m1 = static_cast<uint8_t>(m1 << 2);
      m2 = static_cast<uint8_t>(m2 << 2);
    }
    store(bytes, i, b);
  }
}

void quantize_q6_k(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const float* x = src + i * QK_K;
    int8_t L[QK_K];
    float scales[QK_K / 16];
    float max_scale = 0;
    float max_abs_scale = 0;
    for (int ib = 0; ib < QK_K / 16; ++ib) {
      const float scale = make_qx_quants(16, 32, x + 16 * ib, L + 16 * ib, 1, nullptr);
      scales[ib] = scale;
      const float abs_scale = std::fabs(scale);
      if (abs_scale > max_abs_scale) {
        max_abs_scale = abs_scale;
        max_scale = scale;
      }
    }

    block_q6_K b{};  // an all-zero block is the encoding of an all-zero super-block (d = 0)
    if (max_abs_scale >= kGroupMaxEps) {
      const float iscale = -128.f / max_scale;
      b.d = f32_to_f16(1 / iscale);
      for (int ib = 0; ib < QK_K / 16; ++ib)
        b.scales[ib] = static_cast<int8_t>(std::min(127, nearest_int(iscale * scales[ib])));
      for (int j = 0; j < QK_K / 16; ++j) {
        const float d = f16_to_f32(b.d) * static_cast<float>(b.scales[j]);
        if (d == 0.0f) continue;
        for (int ii = 0; ii < 16; ++ii) {
          const int l = nearest_int(x[16 * j + ii] / d);
          L[16 * j + ii] = static_cast<int8_t>(std::max(-32, std::min(31, l)) + 32);
        }
      }
      uint8_t* ql = b.ql;
      uint8_t* qh = b.qh;
      for (int j = 0; j < QK_K; j += 128) {
        for (int l = 0; l < 32; ++l) {
          const int q1 = L[j + l] & 0xf;
          const int q2 = L[j + l + 32] & 0xf;
          const int q3 = L[j + l + 64] & 0xf;
          const int q4 = L[j + l + 96] & 0xf;
          ql[l] = static_cast<uint8_t>(q1 | (q3 << 4));
          ql[l + 32] = static_cast<uint8_t>(q2 | (q4 << 4));
          qh[l] = static_cast<uint8_t>((L[j + l] >> 4) | ((L[j + l + 32] >> 4) << 2) | ((L[j + l + 64] >> 4) << 4) |
                                       ((L[j + l + 96] >> 4) << 6));
        }
        ql += 64;
        qh += 32;
      }
    }
    store(bytes, i, b);
  }
}

void quantize_q8_k(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const float* x = src + i * QK_K;
    float max = 0;
    float amax = 0;
    for (int j = 0; j < QK_K; ++j) {
      const float ax = std::fabs(x[j]);
      if (ax > amax) {
        amax = ax;
        max = x[j];
      }
    }
    block_q8_K b{};  // all-zero input: d = 0, qs = 0 and (unlike ggml, which leaves them) bsums = 0
    if (amax != 0.0f) {
      // -127 rather than -128 keeps the levels symmetric, which ggml's SIMD dot products rely on.
      const float iscale = -127.f / max;
      for (int j = 0; j < QK_K; ++j) b.qs[j] = static_cast<int8_t>(std::min(127, nearest_int(iscale * x[j])));
      for (int j = 0; j < QK_K / 16; ++j) {
        int sum = 0;
        for (int ii = 0; ii < 16; ++ii) sum += b.qs[j * 16 + ii];
        b.bsums[j] = static_cast<int16_t>(sum);
      }
      b.d = 1 / iscale;
    }
    store(bytes, i, b);
  }
}

}  // namespace navee::quant
