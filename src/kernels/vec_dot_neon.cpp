// NEON dot products with the ARMv8.2 dot-product instructions (sdot): signed weights times Q8
// activations straight into i32 lanes. Same structure as vec_dot_x86.hpp: decode() a weight block once,
// dot() it with each token of the tile (prefill unpacks a whole row once for all tokens). Types without a NEON kernel keep the scalar one:
// Q4_1, Q5_0, Q5_1, Q2_K, Q3_K, Q5_K.

#include <arm_neon.h>

#include <algorithm>
#include <vector>

#include "act_quant.hpp"
#include "core/quant_blocks.hpp"
#include "vec_dot_common.hpp"

namespace navee::kernels {
namespace {

using namespace navee::blocks;

inline float h2f(uint16_t h) { return vgetq_lane_f32(vcvt_f32_f16(vreinterpret_f16_u16(vdup_n_u16(h))), 0); }

// ---- Q8_0 / Q4_0 x Q8_0: 32 signed values per block.
struct SignedBlock {
  int8x16_t lo, hi;  // elements 0..15, 16..31
  float d;
};

inline void signed_dot(const SignedBlock& x, const block_q8_0& y, float32x4_t& acc) {
  const int32x4_t p = vdotq_s32(vdotq_s32(vdupq_n_s32(0), x.lo, vld1q_s8(y.qs)), x.hi, vld1q_s8(y.qs + 16));
  acc = vfmaq_n_f32(acc, vcvtq_f32_s32(p), x.d * h2f(y.d));
}

struct KQ8_0 {
  using WBlock = block_q8_0;
  using ABlock = block_q8_0;
  using Decoded = SignedBlock;
  static void decode(const WBlock& b, Decoded& out) {
    out.lo = vld1q_s8(b.qs);
    out.hi = vld1q_s8(b.qs + 16);
    out.d = h2f(b.d);
  }
  static void dot(const Decoded& x, const ABlock& y, float32x4_t& acc) { signed_dot(x, y, acc); }
};

struct KQ4_0 {
  using WBlock = block_q4_0;
  using ABlock = block_q8_0;
  using Decoded = SignedBlock;
  static void decode(const WBlock& b, Decoded& out) {
    const uint8x16_t q = vld1q_u8(b.qs);
    const int8x16_t eight = vdupq_n_s8(8);
    out.lo = vsubq_s8(vreinterpretq_s8_u8(vandq_u8(q, vdupq_n_u8(0x0F))), eight);
    out.hi = vsubq_s8(vreinterpretq_s8_u8(vshrq_n_u8(q, 4)), eight);
    out.d = h2f(b.d);
  }
  static void dot(const Decoded& x, const ABlock& y, float32x4_t& acc) { signed_dot(x, y, acc); }
};

// ---- Q4_K x Q8_K.
struct KQ4_K {
  using WBlock = block_q4_K;
  using ABlock = block_q8_K;
  struct Decoded {
    int8x16_t q[16];  // sub-block j = q[2j], q[2j+1]: values 0..15
    int32_t scale[8];
    int16x8_t mins;   // one per sub-block (pairs of bsums)
    float d, dmin;
  };
  static void decode(const WBlock& b, Decoded& out) {
    uint8_t sm[16];
    unpack_scales_k4(b.scales, sm);
    int16_t mins[8];
    for (int j = 0; j < 8; ++j) {
      out.scale[j] = sm[j];
      mins[j] = sm[8 + j];
    }
    out.mins = vld1q_s16(mins);
    const uint8x16_t m4 = vdupq_n_u8(0x0F);
    for (int j = 0; j < 4; ++j) {
      for (int h = 0; h < 2; ++h) {
        const uint8x16_t bits = vld1q_u8(b.qs + 32 * j + 16 * h);
        out.q[4 * j + h] = vreinterpretq_s8_u8(vandq_u8(bits, m4));
        out.q[4 * j + 2 + h] = vreinterpretq_s8_u8(vshrq_n_u8(bits, 4));
      }
    }
    out.d = h2f(b.d);
    out.dmin = h2f(b.dmin);
  }
  static void dot(const Decoded& x, const ABlock& y, float32x4_t& acc) {
    int32x4_t sumi = vdupq_n_s32(0);
    for (int j = 0; j < 8; ++j) {
      const int32x4_t p = vdotq_s32(vdotq_s32(vdupq_n_s32(0), x.q[2 * j], vld1q_s8(y.qs + 32 * j)), x.q[2 * j + 1],
                                    vld1q_s8(y.qs + 32 * j + 16));
      sumi = vmlaq_n_s32(sumi, p, x.scale[j]);
    }
    const int16x8_t pair_sums = vpaddq_s16(vld1q_s16(y.bsums), vld1q_s16(y.bsums + 8));
    const int32x4_t mins =
        vaddq_s32(vmull_s16(vget_low_s16(x.mins), vget_low_s16(pair_sums)), vmull_high_s16(x.mins, pair_sums));
    acc = vfmaq_n_f32(acc, vcvtq_f32_s32(sumi), x.d * y.d);
    acc = vfmaq_n_f32(acc, vcvtq_f32_s32(mins), -x.dmin * y.d);
  }
};

// ---- Q6_K x Q8_K: values decoded to signed -32..31, so sdot needs no offset correction.
struct KQ6_K {
  using WBlock = block_q6_K;
  using ABlock = block_q8_K;
  struct Decoded {
    int8x16_t q[16];  // group g of 16 elements
    int32_t scale[16];
    float d;
  };
  static void decode(const WBlock& b, Decoded& out) {
    const uint8x16_t m4 = vdupq_n_u8(0x0F), m3 = vdupq_n_u8(0x03);
    const int8x16_t offset = vdupq_n_s8(32);
    for (int h = 0; h < 2; ++h) {
      for (int s = 0; s < 2; ++s) {  // 16-byte halves of the 32-element runs
        const uint8x16_t ql0 = vld1q_u8(b.ql + 64 * h + 16 * s);
        const uint8x16_t ql1 = vld1q_u8(b.ql + 64 * h + 32 + 16 * s);
        const uint8x16_t qh = vld1q_u8(b.qh + 32 * h + 16 * s);
        const uint8x16_t v[4] = {
            vorrq_u8(vandq_u8(ql0, m4), vshlq_n_u8(vandq_u8(qh, m3), 4)),
            vorrq_u8(vandq_u8(ql1, m4), vshlq_n_u8(vandq_u8(vshrq_n_u8(qh, 2), m3), 4)),
            vorrq_u8(vshrq_n_u8(ql0, 4), vshlq_n_u8(vandq_u8(vshrq_n_u8(qh, 4), m3), 4)),
            vorrq_u8(vshrq_n_u8(ql1, 4), vshlq_n_u8(vshrq_n_u8(qh, 6), 4)),
        };
        // Run k (32 elements) of half h covers groups 8h + 2k (first 16) and 8h + 2k + 1.
        for (int k = 0; k < 4; ++k) out.q[8 * h + 2 * k + s] = vsubq_s8(vreinterpretq_s8_u8(v[k]), offset);
      }
    }
    for (int g = 0; g < 16; ++g) out.scale[g] = b.scales[g];
    out.d = h2f(b.d);
  }
  static void dot(const Decoded& x, const ABlock& y, float32x4_t& acc) {
    int32x4_t sumi = vdupq_n_s32(0);
    for (int g = 0; g < 16; ++g) {
      sumi = vmlaq_n_s32(sumi, vdotq_s32(vdupq_n_s32(0), x.q[g], vld1q_s8(y.qs + 16 * g)), x.scale[g]);
    }
    acc = vfmaq_n_f32(acc, vcvtq_f32_s32(sumi), x.d * y.d);
  }
};

template <class K, int NT>
void tile_nt(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a, size_t a_stride,
             float* out, int64_t out_stride) {
  constexpr int64_t block = sizeof(typename K::ABlock) == sizeof(block_q8_K) ? QK_K : 32;
  constexpr int NA = NT == 1 ? 2 : 1;  // two chains for one token: short blocks would wait on the FMA
  const int64_t nb = n / block;
  const typename K::ABlock* act[NT];
  for (int t = 0; t < NT; ++t) act[t] = reinterpret_cast<const typename K::ABlock*>(a + static_cast<size_t>(t) * a_stride);
  for (int r = 0; r < n_rows; ++r) {
    const auto* wb = reinterpret_cast<const typename K::WBlock*>(w + static_cast<size_t>(r) * w_stride);
    float32x4_t acc[NA][NT];
    for (auto& row : acc)
      for (auto& v : row) v = vdupq_n_f32(0.0f);
    typename K::Decoded dec;
    int64_t i = 0;
    for (; i + NA <= nb; i += NA) {
      for (int u = 0; u < NA; ++u) {
        K::decode(wb[i + u], dec);
        for (int t = 0; t < NT; ++t) K::dot(dec, act[t][i + u], acc[u][t]);
      }
    }
    for (; i < nb; ++i) {
      K::decode(wb[i], dec);
      for (int t = 0; t < NT; ++t) K::dot(dec, act[t][i], acc[0][t]);
    }
    for (int t = 0; t < NT; ++t) {
      float32x4_t s = acc[0][t];
      for (int u = 1; u < NA; ++u) s = vaddq_f32(s, acc[u][t]);
      out[t * out_stride + r] = vaddvq_f32(s);
    }
  }
}

// Prefill: each row's blocks are unpacked once into a buffer, then every group of up to four tokens runs
// over the unpacked row.
template <class K, int NT>
void unpacked_row_dot(const typename K::Decoded* dec, int64_t nb, const std::byte* a, size_t a_stride, float* out,
                      int64_t out_stride) {
  const typename K::ABlock* act[NT];
  for (int t = 0; t < NT; ++t) act[t] = reinterpret_cast<const typename K::ABlock*>(a + static_cast<size_t>(t) * a_stride);
  float32x4_t acc[NT];
  for (auto& v : acc) v = vdupq_n_f32(0.0f);
  for (int64_t i = 0; i < nb; ++i) {
    for (int t = 0; t < NT; ++t) K::dot(dec[i], act[t][i], acc[t]);
  }
  for (int t = 0; t < NT; ++t) out[t * out_stride] = vaddvq_f32(acc[t]);
}

template <class K>
void tile(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a, size_t a_stride, int n_tok,
          float* out, int64_t out_stride) {
  if (n_tok <= 0) return;
  if (n_tok <= kMaxTileTokens) {
    with_token_count(n_tok, [&](auto nt) {
      tile_nt<K, decltype(nt)::value>(n, w, w_stride, n_rows, a, a_stride, out, out_stride);
    });
    return;
  }
  constexpr int64_t block = sizeof(typename K::ABlock) == sizeof(block_q8_K) ? QK_K : 32;
  const int64_t nb = n / block;
  std::vector<typename K::Decoded> dec(static_cast<size_t>(nb));
  for (int r = 0; r < n_rows; ++r) {
    const auto* wb = reinterpret_cast<const typename K::WBlock*>(w + static_cast<size_t>(r) * w_stride);
    for (int64_t i = 0; i < nb; ++i) K::decode(wb[i], dec[static_cast<size_t>(i)]);
    for_each_token_group(n_tok, [&](auto nt, int t0) {
      unpacked_row_dot<K, decltype(nt)::value>(dec.data(), nb, a + static_cast<size_t>(t0) * a_stride, a_stride,
                                               out + t0 * out_stride + r, out_stride);
    });
  }
}

// ---- Plain float types, 4 lanes per step, 8 per iteration; scalar tail.
struct LoadF32 {
  using T = float;
  static float32x4_t lo(const T* p) { return vld1q_f32(p); }
  static float32x4_t hi(const T* p) { return vld1q_f32(p + 4); }
  static float one(T v) { return v; }
};
struct LoadF16 {
  using T = uint16_t;
  static float32x4_t lo(const T* p) { return vcvt_f32_f16(vreinterpret_f16_u16(vld1_u16(p))); }
  static float32x4_t hi(const T* p) { return vcvt_f32_f16(vreinterpret_f16_u16(vld1_u16(p + 4))); }
  static float one(T v) { return half_to_float(v); }
};
struct LoadBF16 {
  using T = uint16_t;
  static float32x4_t lo(const T* p) { return vreinterpretq_f32_u32(vshll_n_u16(vld1_u16(p), 16)); }
  static float32x4_t hi(const T* p) { return vreinterpretq_f32_u32(vshll_n_u16(vld1_u16(p + 4), 16)); }
  static float one(T v) { return bf16_to_float(v); }
};

// Weights of type L against activations already rounded to L's precision and stored as f32.
template <class L, int NT>
void float_tile_nt(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a, size_t a_stride,
                   float* out, int64_t out_stride) {
  using T = typename L::T;
  const float* act[NT];
  for (int t = 0; t < NT; ++t) act[t] = reinterpret_cast<const float*>(a + static_cast<size_t>(t) * a_stride);
  for (int r = 0; r < n_rows; ++r) {
    const T* x = reinterpret_cast<const T*>(w + static_cast<size_t>(r) * w_stride);
    float32x4_t acc0[NT], acc1[NT];
    for (int t = 0; t < NT; ++t) acc0[t] = acc1[t] = vdupq_n_f32(0.0f);
    int64_t i = 0;
    for (; i + 8 <= n; i += 8) {
      const float32x4_t w0 = L::lo(x + i), w1 = L::hi(x + i);
      for (int t = 0; t < NT; ++t) {
        acc0[t] = vfmaq_f32(acc0[t], w0, vld1q_f32(act[t] + i));
        acc1[t] = vfmaq_f32(acc1[t], w1, vld1q_f32(act[t] + i + 4));
      }
    }
    for (int t = 0; t < NT; ++t) {
      float sum = vaddvq_f32(vaddq_f32(acc0[t], acc1[t]));
      for (int64_t j = i; j < n; ++j) sum += L::one(x[j]) * act[t][j];
      out[t * out_stride + r] = sum;
    }
  }
}

template <class L>
void float_tile(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a, size_t a_stride,
                int n_tok, float* out, int64_t out_stride) {
  // Token groups of four: each weight vector is converted once per group.
  for_each_token_group(n_tok, [&](auto nt, int t0) {
    float_tile_nt<L, decltype(nt)::value>(n, w, w_stride, n_rows, a + static_cast<size_t>(t0) * a_stride, a_stride,
                                          out + t0 * out_stride, out_stride);
  });
}

}  // namespace

void register_neon_kernels(DType type, TypeKernels& out) {
  switch (type) {
    case DType::F32: out.dot_tile = float_tile<LoadF32>; break;
    case DType::F16: out = {DType::F32, act_quant_f16_as_f32, float_tile<LoadF16>}; break;
    case DType::BF16: out = {DType::F32, act_quant_bf16_as_f32, float_tile<LoadBF16>}; break;
    case DType::Q8_0: out.dot_tile = tile<KQ8_0>; break;
    case DType::Q4_0: out.dot_tile = tile<KQ4_0>; break;
    case DType::Q4_K: out.dot_tile = tile<KQ4_K>; break;
    case DType::Q6_K: out.dot_tile = tile<KQ6_K>; break;
    default: break;
  }
}

}  // namespace navee::kernels
