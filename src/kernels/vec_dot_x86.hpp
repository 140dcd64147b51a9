#pragma once
// x86 dot-product kernels shared by vec_dot_avx2.cpp and vec_dot_avx512.cpp. Each of those files includes
// this header once, compiled with its own ISA flags; everything here has internal linkage so the two
// copies never merge (an AVX-512 instruction must not leak into the AVX2 path).
//
// A kernel K describes one weight type: decode() unpacks a weight block into registers/stack once, dot()
// adds that block's product with one activation block to an f32 accumulator. tile() runs a tile of rows
// against up to kMaxTileTokens tokens, so a decoded block is reused for every token of the tile.

#if !defined(__AVX2__) || !defined(__FMA__) || !defined(__F16C__)
#error "vec_dot_x86.hpp needs AVX2, FMA and F16C"
#endif

#include <immintrin.h>

#include <algorithm>
#include <vector>

#include "act_quant.hpp"
#include "core/quant_blocks.hpp"
#include "vec_dot_common.hpp"

namespace navee::kernels {
namespace {  // NOLINT(google-build-namespaces): one private copy per ISA translation unit

using namespace navee::blocks;

inline float hsum(__m256 v) {
  __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_add_ps(s, _mm_movehl_ps(s, s));
  s = _mm_add_ss(s, _mm_movehdup_ps(s));
  return _mm_cvtss_f32(s);
}

inline float h2f(uint16_t h) { return _cvtsh_ss(h); }

// Sum over groups of 4 of u8 x s8 products, as 8 i32 (exact: no saturation for |s| <= 127 or u <= 128).
inline __m256i dot_u8s8(__m256i u, __m256i s) {
#if defined(__AVX512VNNI__) && defined(__AVX512VL__)
  return _mm256_dpbusd_epi32(_mm256_setzero_si256(), u, s);
#else
  return _mm256_madd_epi16(_mm256_maddubs_epi16(u, s), _mm256_set1_epi16(1));
#endif
}

inline __m256i load256(const void* p) { return _mm256_loadu_si256(static_cast<const __m256i*>(p)); }

// Decode streams each weight byte once; the hardware prefetchers stop at 4 KiB pages, so the one-token
// kernels ask for the lines kPrefetchBytes ahead of the block they are on (rows of a tile are contiguous,
// so "ahead" runs into the next rows). Measured on the Vicuna-7B shape, Q4_K_M, Zen 5: +25-40% tokens/s at
// 1 thread, +10-30% at 2. Prefetching past the end of a mapping is harmless (no fault).
constexpr int64_t kPrefetchBytes = 8192;
template <size_t BlockBytes>
inline void prefetch_block_ahead(const void* block) {
  const char* ahead = static_cast<const char*>(block) + kPrefetchBytes;
  for (size_t off = 0; off < BlockBytes; off += 64) _mm_prefetch(ahead + off, _MM_HINT_T0);
}

// ---- Q8_0 x Q8_0 and Q4_0 x Q8_0: signed weights via |w| and sign(w) applied to the activations.
struct SignedBlock {
  __m256i abs_w, w;
  float d;
};

inline void signed_dot(const SignedBlock& x, const block_q8_0& y, __m256& acc) {
  const __m256i p = dot_u8s8(x.abs_w, _mm256_sign_epi8(load256(y.qs), x.w));
  acc = _mm256_fmadd_ps(_mm256_set1_ps(x.d * h2f(y.d)), _mm256_cvtepi32_ps(p), acc);
}

struct KQ8_0 {
  using WBlock = block_q8_0;
  using ABlock = block_q8_0;
  using Decoded = SignedBlock;
  static void decode(const WBlock& b, Decoded& out) {
    out.w = load256(b.qs);
    out.abs_w = _mm256_sign_epi8(out.w, out.w);
    out.d = h2f(b.d);
  }
  static void dot(const Decoded& x, const ABlock& y, __m256& acc) { signed_dot(x, y, acc); }
};

struct KQ4_0 {
  using WBlock = block_q4_0;
  using ABlock = block_q8_0;
  using Decoded = SignedBlock;
  static void decode(const WBlock& b, Decoded& out) {
    // Bytes j hold elements j (low nibble) and j + 16 (high nibble): low nibbles form the first 16 lanes.
    const __m128i q = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b.qs));
    const __m128i mask = _mm_set1_epi8(0x0F);
    const __m256i v = _mm256_set_m128i(_mm_and_si128(_mm_srli_epi16(q, 4), mask), _mm_and_si128(q, mask));
    out.w = _mm256_sub_epi8(v, _mm256_set1_epi8(8));
    out.abs_w = _mm256_sign_epi8(out.w, out.w);
    out.d = h2f(b.d);
  }
  static void dot(const Decoded& x, const ABlock& y, __m256& acc) { signed_dot(x, y, acc); }
};

// ---- Q4_K x Q8_K: unsigned nibbles times 6-bit scales, minus mins times activation group sums.
struct KQ4_K {
  using WBlock = block_q4_K;
  using ABlock = block_q8_K;
  struct Decoded {
    __m256i q[8];            // sub-block j: 32 values 0..15
    alignas(32) int16_t scale[16];  // scales of sub-blocks 0..7, then their mins
    float d, dmin;
  };
  static void decode(const WBlock& b, Decoded& out) {
    alignas(16) uint8_t sm[16];
    unpack_scales_k4(b.scales, sm);
    _mm256_store_si256(reinterpret_cast<__m256i*>(out.scale),
                       _mm256_cvtepu8_epi16(_mm_load_si128(reinterpret_cast<const __m128i*>(sm))));
    const __m256i mask = _mm256_set1_epi8(0x0F);
    for (int j = 0; j < 4; ++j) {
      const __m256i bits = load256(b.qs + 32 * j);
      out.q[2 * j] = _mm256_and_si256(bits, mask);
      out.q[2 * j + 1] = _mm256_and_si256(_mm256_srli_epi16(bits, 4), mask);
    }
    out.d = h2f(b.d);
    out.dmin = h2f(b.dmin);
  }
  static void dot(const Decoded& x, const ABlock& y, __m256& acc) {
    __m256i sumi = _mm256_setzero_si256();
    for (int j = 0; j < 8; ++j) {
      const __m256i p = _mm256_maddubs_epi16(x.q[j], load256(y.qs + 32 * j));
      sumi = _mm256_add_epi32(sumi, _mm256_madd_epi16(p, _mm256_set1_epi16(x.scale[j])));
    }
    // Sub-block j covers bsums 2j and 2j + 1: add those pairs, then weight them by the mins.
    const __m256i bs = load256(y.bsums);
    const __m128i pairs = _mm_hadd_epi16(_mm256_castsi256_si128(bs), _mm256_extracti128_si256(bs, 1));
    const __m128i mins = _mm_madd_epi16(_mm_load_si128(reinterpret_cast<const __m128i*>(x.scale + 8)), pairs);
    acc = _mm256_fmadd_ps(_mm256_set1_ps(x.d * y.d), _mm256_cvtepi32_ps(sumi), acc);
    acc = _mm256_fmadd_ps(_mm256_set1_ps(-x.dmin * y.d), _mm256_cvtepi32_ps(_mm256_zextsi128_si256(mins)), acc);
  }
};

// ---- Q6_K x Q8_K: 6-bit values kept unsigned (0..63); the -32 offset comes from the bsums.
struct KQ6_K {
  using WBlock = block_q6_K;
  using ABlock = block_q8_K;
  struct Decoded {
    __m256i q[8];       // 32 values 0..63 each, elements 32k..32k+31
    __m256i scale[8];   // i16 scale of group 2k in the low 128 bits, of group 2k+1 in the high
    __m256i scale16;    // the 16 group scales as i16 (for the offset term)
    float d;
  };
  static void decode(const WBlock& b, Decoded& out) {
    const __m256i m4 = _mm256_set1_epi8(0x0F), m30 = _mm256_set1_epi8(0x30);
    for (int h = 0; h < 2; ++h) {
      const __m256i ql0 = load256(b.ql + 64 * h), ql1 = load256(b.ql + 64 * h + 32);
      const __m256i qh = load256(b.qh + 32 * h);
      __m256i* q = out.q + 4 * h;
      q[0] = _mm256_or_si256(_mm256_and_si256(ql0, m4), _mm256_and_si256(_mm256_slli_epi16(qh, 4), m30));
      q[1] = _mm256_or_si256(_mm256_and_si256(ql1, m4), _mm256_and_si256(_mm256_slli_epi16(qh, 2), m30));
      q[2] = _mm256_or_si256(_mm256_and_si256(_mm256_srli_epi16(ql0, 4), m4), _mm256_and_si256(qh, m30));
      q[3] = _mm256_or_si256(_mm256_and_si256(_mm256_srli_epi16(ql1, 4), m4),
                             _mm256_and_si256(_mm256_srli_epi16(qh, 2), m30));
    }
    const __m128i s8 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b.scales));
    out.scale16 = _mm256_cvtepi8_epi16(s8);
    alignas(32) int16_t s[16];
    _mm256_store_si256(reinterpret_cast<__m256i*>(s), out.scale16);
    for (int k = 0; k < 8; ++k) {
      out.scale[k] = _mm256_set_m128i(_mm_set1_epi16(s[2 * k + 1]), _mm_set1_epi16(s[2 * k]));
    }
    out.d = h2f(b.d);
  }
  static void dot(const Decoded& x, const ABlock& y, __m256& acc) {
    __m256i sumi = _mm256_setzero_si256();
    for (int k = 0; k < 8; ++k) {
      const __m256i p = _mm256_maddubs_epi16(x.q[k], load256(y.qs + 32 * k));
      sumi = _mm256_add_epi32(sumi, _mm256_madd_epi16(p, x.scale[k]));
    }
    const __m256i offset = _mm256_madd_epi16(x.scale16, load256(y.bsums));  // x 32 below
    sumi = _mm256_sub_epi32(sumi, _mm256_slli_epi32(offset, 5));
    acc = _mm256_fmadd_ps(_mm256_set1_ps(x.d * y.d), _mm256_cvtepi32_ps(sumi), acc);
  }
};

// Rows of the tile one by one; each decoded block is dotted with NT tokens. For a single token two
// accumulators alternate between blocks so that the FMA latency does not serialize short blocks.
template <class K, int NT>
void tile_nt(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a, size_t a_stride,
             float* out, int64_t out_stride) {
  constexpr int64_t block = static_cast<int64_t>(sizeof(typename K::ABlock) == sizeof(block_q8_K) ? QK_K : 32);
  constexpr int NA = NT == 1 ? 2 : 1;
  const int64_t nb = n / block;
  const typename K::ABlock* act[NT];
  for (int t = 0; t < NT; ++t) act[t] = reinterpret_cast<const typename K::ABlock*>(a + static_cast<size_t>(t) * a_stride);
  for (int r = 0; r < n_rows; ++r) {
    const auto* wb = reinterpret_cast<const typename K::WBlock*>(w + static_cast<size_t>(r) * w_stride);
    __m256 acc[NA][NT];
    for (auto& row : acc)
      for (auto& v : row) v = _mm256_setzero_ps();
    typename K::Decoded dec;
    int64_t i = 0;
    for (; i + NA <= nb; i += NA) {
      for (int u = 0; u < NA; ++u) {
        if constexpr (NT == 1) prefetch_block_ahead<sizeof(typename K::WBlock)>(wb + i + u);
        K::decode(wb[i + u], dec);
        for (int t = 0; t < NT; ++t) K::dot(dec, act[t][i + u], acc[u][t]);
      }
    }
    for (; i < nb; ++i) {
      K::decode(wb[i], dec);
      for (int t = 0; t < NT; ++t) K::dot(dec, act[t][i], acc[0][t]);
    }
    for (int t = 0; t < NT; ++t) {
      __m256 s = acc[0][t];
      for (int u = 1; u < NA; ++u) s = _mm256_add_ps(s, acc[u][t]);
      out[t * out_stride + r] = hsum(s);
    }
  }
}

// Prefill: each row's blocks are unpacked once into a buffer, then every group of up to four tokens runs
// over the unpacked row (the unpacking costs about as much as one token's dot, so this matters).
template <class K, int NT>
void unpacked_row_dot(const typename K::Decoded* dec, int64_t nb, const std::byte* a, size_t a_stride, float* out,
                      int64_t out_stride) {
  const typename K::ABlock* act[NT];
  for (int t = 0; t < NT; ++t) act[t] = reinterpret_cast<const typename K::ABlock*>(a + static_cast<size_t>(t) * a_stride);
  __m256 acc[NT];
  for (auto& v : acc) v = _mm256_setzero_ps();
  for (int64_t i = 0; i < nb; ++i) {
    for (int t = 0; t < NT; ++t) K::dot(dec[i], act[t][i], acc[t]);
  }
  for (int t = 0; t < NT; ++t) out[t * out_stride] = hsum(acc[t]);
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

// ---- Plain float types: 8 elements per step, converted to f32 and FMA'd; scalar tail.
struct LoadF32 {
  using T = float;
  static __m256 load8(const T* p) { return _mm256_loadu_ps(p); }
  static float one(T v) { return v; }
};
struct LoadF16 {
  using T = uint16_t;
  static __m256 load8(const T* p) { return _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))); }
  static float one(T v) { return h2f(v); }
};
struct LoadBF16 {
  using T = uint16_t;
  static __m256 load8(const T* p) {
    const __m256i v = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
    return _mm256_castsi256_ps(_mm256_slli_epi32(v, 16));
  }
  static float one(T v) { return bf16_to_float(v); }
};

// Weights of type L against activations already rounded to L's precision and stored as f32.
template <class L, int NT>
void float_tile_nt(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a, size_t a_stride,
                   float* out, int64_t out_stride) {
  using T = typename L::T;
  constexpr int NA = NT == 1 ? 4 : (NT == 2 ? 2 : 1);  // independent FMA chains per token
  const float* act[NT];
  for (int t = 0; t < NT; ++t) act[t] = reinterpret_cast<const float*>(a + static_cast<size_t>(t) * a_stride);
  for (int r = 0; r < n_rows; ++r) {
    const T* x = reinterpret_cast<const T*>(w + static_cast<size_t>(r) * w_stride);
    __m256 acc[NA][NT];
    for (auto& row : acc)
      for (auto& v : row) v = _mm256_setzero_ps();
    int64_t i = 0;
    for (; i + 8 * NA <= n; i += 8 * NA) {
      for (int u = 0; u < NA; ++u) {
        const __m256 wv = L::load8(x + i + 8 * u);
        for (int t = 0; t < NT; ++t) acc[u][t] = _mm256_fmadd_ps(wv, _mm256_loadu_ps(act[t] + i + 8 * u), acc[u][t]);
      }
    }
    for (; i + 8 <= n; i += 8) {
      const __m256 wv = L::load8(x + i);
      for (int t = 0; t < NT; ++t) acc[0][t] = _mm256_fmadd_ps(wv, _mm256_loadu_ps(act[t] + i), acc[0][t]);
    }
    for (int t = 0; t < NT; ++t) {
      __m256 s = acc[0][t];
      for (int u = 1; u < NA; ++u) s = _mm256_add_ps(s, acc[u][t]);
      float sum = hsum(s);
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

// Registers the kernels above (same set for AVX2 and AVX-512 builds of this header).
inline void register_x86_common(DType type, TypeKernels& out) {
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
  // The activation formats' SIMD quantizers (same bytes as the scalar ones; act_quant_avx2.cpp).
  if (out.act_type == DType::Q8_0) out.act_quant = act_quant_q8_0_avx2;
  if (out.act_type == DType::Q8_K) out.act_quant = act_quant_q8_K_avx2;
}

}  // namespace
}  // namespace navee::kernels
