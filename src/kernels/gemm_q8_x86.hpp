#pragma once
// x86 parts of the Q8 GEMM (gemm_q8.hpp), included once by each ISA file (gemm_q8_avx2.cpp,
// gemm_q8_avx512bw.cpp, gemm_q8_avx512.cpp) and compiled with that file's flags; internal linkage so
// that no wider instruction leaks into a narrower path.
//
// Packing (AVX2 instructions only): each block of 8 source rows is unpacked to 32 int8 per row, then
// transposed as an 8 x 8 matrix of 4-byte groups, so that group g of all 8 rows is one 256-bit vector.
// A 16-row group stores rows 0-7 and 8-15 of each g side by side (one 512-bit vector).

#if !defined(__AVX2__) || !defined(__FMA__) || !defined(__F16C__)
#error "gemm_q8_x86.hpp needs AVX2, FMA and F16C"
#endif

#include <immintrin.h>

#include <cstring>
#include <type_traits>
#include <utility>

#include "core/quant_blocks.hpp"
#include "gemm_q8.hpp"
#include "vec_dot_common.hpp"

namespace navee::kernels {
namespace {  // NOLINT(google-build-namespaces): one private copy per ISA translation unit

using namespace navee::blocks;

// Source formats: one block of one row -> 32 int8 values in element order, and its scale.
struct SrcQ8_0 {
  using Block = block_q8_0;
  static __m256i values(const Block& b) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.qs)); }
};
struct SrcQ4_0 {
  using Block = block_q4_0;
  static __m256i values(const Block& b) {
    // Byte j holds element j (low nibble) and j + 16 (high nibble).
    const __m128i q = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b.qs));
    const __m128i mask = _mm_set1_epi8(0x0F);
    const __m256i v = _mm256_set_m128i(_mm_and_si128(_mm_srli_epi16(q, 4), mask), _mm_and_si128(q, mask));
    return _mm256_sub_epi8(v, _mm256_set1_epi8(8));
  }
};

// r[i] = 8 int32 of row i  ->  r[g] = int32 g of rows 0..7.
inline void transpose8x8(__m256i r[8]) {
  const __m256i t0 = _mm256_unpacklo_epi32(r[0], r[1]), t1 = _mm256_unpackhi_epi32(r[0], r[1]);
  const __m256i t2 = _mm256_unpacklo_epi32(r[2], r[3]), t3 = _mm256_unpackhi_epi32(r[2], r[3]);
  const __m256i t4 = _mm256_unpacklo_epi32(r[4], r[5]), t5 = _mm256_unpackhi_epi32(r[4], r[5]);
  const __m256i t6 = _mm256_unpacklo_epi32(r[6], r[7]), t7 = _mm256_unpackhi_epi32(r[6], r[7]);
  const __m256i u0 = _mm256_unpacklo_epi64(t0, t2), u1 = _mm256_unpackhi_epi64(t0, t2);
  const __m256i u2 = _mm256_unpacklo_epi64(t1, t3), u3 = _mm256_unpackhi_epi64(t1, t3);
  const __m256i u4 = _mm256_unpacklo_epi64(t4, t6), u5 = _mm256_unpackhi_epi64(t4, t6);
  const __m256i u6 = _mm256_unpacklo_epi64(t5, t7), u7 = _mm256_unpackhi_epi64(t5, t7);
  r[0] = _mm256_permute2x128_si256(u0, u4, 0x20);
  r[4] = _mm256_permute2x128_si256(u0, u4, 0x31);
  r[1] = _mm256_permute2x128_si256(u1, u5, 0x20);
  r[5] = _mm256_permute2x128_si256(u1, u5, 0x31);
  r[2] = _mm256_permute2x128_si256(u2, u6, 0x20);
  r[6] = _mm256_permute2x128_si256(u2, u6, 0x31);
  r[3] = _mm256_permute2x128_si256(u3, u7, 0x20);
  r[7] = _mm256_permute2x128_si256(u3, u7, 0x31);
}

template <class Src, int R>
void pack_rows(int64_t n, const std::byte* const* rows, int n_rows, std::byte* packed) {
  static_assert(R == 8 || R == 16);
  constexpr size_t stride = q8_gemm_block_stride(R);
  const int64_t nb = n / 32;
  const __m256i ones8 = _mm256_set1_epi8(1), ones16 = _mm256_set1_epi16(1);
  for (int64_t b = 0; b < nb; ++b) {
    std::byte* blk = packed + static_cast<size_t>(b) * stride;
    float* d = reinterpret_cast<float*>(blk + R * 32);
    int32_t* wsum = reinterpret_cast<int32_t*>(blk + R * 36);
    for (int h = 0; h < R / 8; ++h) {
      __m256i v[8];
      for (int i = 0; i < 8; ++i) {
        const int r = 8 * h + i;
        if (r < n_rows) {
          const auto& src = reinterpret_cast<const typename Src::Block*>(rows[r])[b];
          v[i] = Src::values(src);
          d[r] = _cvtsh_ss(src.d);
        } else {
          v[i] = _mm256_setzero_si256();
          d[r] = 0.0f;
        }
      }
      transpose8x8(v);
      __m256i s = _mm256_setzero_si256();
      for (int g = 0; g < 8; ++g) {
        // |w| <= 128 and the pairs of 1 * w fit int16: exact row sums, one per lane.
        s = _mm256_add_epi32(s, _mm256_madd_epi16(_mm256_maddubs_epi16(ones8, v[g]), ones16));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(blk + g * R * 4 + h * 32), v[g]);
      }
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(wsum + 8 * h), _mm256_slli_epi32(s, 7));
    }
  }
}

template <int R>
size_t q8_bytes(int64_t n) {
  return q8_gemm_packed_bytes(R, n);
}
template <int R>
size_t q4k_bytes(int64_t n) {
  return q4k_gemm_packed_bytes(R, n);
}

template <int R>
size_t q6k_bytes(int64_t n) {
  return q6k_gemm_packed_bytes(R, n);
}

inline int32_t load4(const int8_t* p) {
  int32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// Calls run(std::integral_constant<int, c>{}, t0) for consecutive column groups of at most Max columns.
template <int Max, typename Run>
inline void for_each_column_group(int n_tok, Run&& run) {
  int t0 = 0;
  for (; t0 + Max <= n_tok; t0 += Max) run(std::integral_constant<int, Max>{}, t0);
  const int left = n_tok - t0;
  if constexpr (Max > 1) {
    if (left > 0) {
      [&]<int... I>(std::integer_sequence<int, I...>) {
        ((left == I + 1 ? (run(std::integral_constant<int, I + 1>{}, t0), 0) : 0), ...);
      }(std::make_integer_sequence<int, Max - 1>{});
    }
  }
}

// ---- AVX2: 8 rows; maddubs needs one unsigned operand, so |w| times the activations with w's sign.
template <int NC>
void run8_avx2_cols(int64_t nb, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride,
                    float* out, int64_t out_stride) {
  constexpr size_t stride = q8_gemm_block_stride(8);
  const block_q8_0* act[NC];
  for (int c = 0; c < NC; ++c) act[c] = reinterpret_cast<const block_q8_0*>(a + static_cast<size_t>(c) * a_stride);
  __m256 acc[NC];
  for (auto& v : acc) v = _mm256_setzero_ps();
  const __m256i ones = _mm256_set1_epi16(1);
  for (int64_t b = 0; b < nb; ++b) {
    const std::byte* blk = packed + static_cast<size_t>(b) * stride;
    __m256i sumi[NC];
    for (auto& v : sumi) v = _mm256_setzero_si256();
    for (int g = 0; g < 8; ++g) {
      const __m256i wv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(blk + 32 * g));
      const __m256i aw = _mm256_sign_epi8(wv, wv);
      for (int c = 0; c < NC; ++c) {
        const __m256i av = _mm256_set1_epi32(load4(act[c][b].qs + 4 * g));
        const __m256i p = _mm256_maddubs_epi16(aw, _mm256_sign_epi8(av, wv));
        sumi[c] = _mm256_add_epi32(sumi[c], _mm256_madd_epi16(p, ones));
      }
    }
    const __m256 dw = _mm256_loadu_ps(reinterpret_cast<const float*>(blk + 8 * 32));
    for (int c = 0; c < NC; ++c) {
      const __m256 scale = _mm256_mul_ps(dw, _mm256_set1_ps(_cvtsh_ss(act[c][b].d)));
      acc[c] = _mm256_fmadd_ps(_mm256_cvtepi32_ps(sumi[c]), scale, acc[c]);
    }
  }
  for (int c = 0; c < NC; ++c) {
    float* o = out + c * out_stride;
    if (n_rows == 8) {
      _mm256_storeu_ps(o, acc[c]);
    } else {
      alignas(32) float tmp[8];
      _mm256_store_ps(tmp, acc[c]);
      std::memcpy(o, tmp, static_cast<size_t>(n_rows) * sizeof(float));
    }
  }
}

inline void run8_avx2(int64_t n, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride, int n_tok,
               float* out, int64_t out_stride) {
  for_each_column_group<3>(n_tok, [&](auto nc, int t0) {
    run8_avx2_cols<decltype(nc)::value>(n / 32, packed, n_rows, a + static_cast<size_t>(t0) * a_stride, a_stride,
                                        out + t0 * out_stride, out_stride);
  });
}


// ---- Q4_K packing: per superblock, the nibbles of each 64-element chunk give two sub-blocks of 32
// values 0..15; each sub-block is transposed like a Q8 block. Scales and mins come unpacked.
template <int R>
void pack_q4k(int64_t n, const std::byte* const* rows, int n_rows, std::byte* packed) {
  static_assert(R == 8 || R == 16);
  constexpr size_t stride = q4k_gemm_block_stride(R);
  const int64_t nb = n / QK_K;
  const __m256i m4 = _mm256_set1_epi8(0x0F);
  for (int64_t b = 0; b < nb; ++b) {
    std::byte* blk = packed + static_cast<size_t>(b) * stride;
    auto* scale = reinterpret_cast<int32_t*>(blk + 256 * R);
    auto* mins = reinterpret_cast<int32_t*>(blk + 288 * R);
    auto* d = reinterpret_cast<float*>(blk + 304 * R);
    auto* dmin = reinterpret_cast<float*>(blk + 308 * R);
    for (int r = 0; r < R; ++r) {
      if (r < n_rows) {
        const auto& src = reinterpret_cast<const block_q4_K*>(rows[r])[b];
        uint8_t sm[16];
        unpack_scales_k4(src.scales, sm);
        for (int s = 0; s < 8; ++s) scale[s * R + r] = sm[s];
        for (int p = 0; p < 4; ++p) mins[p * R + r] = static_cast<int32_t>(sm[8 + 2 * p] | (sm[9 + 2 * p] << 16));
        d[r] = _cvtsh_ss(src.d);
        dmin[r] = _cvtsh_ss(src.dmin);
      } else {
        for (int s = 0; s < 8; ++s) scale[s * R + r] = 0;
        for (int p = 0; p < 4; ++p) mins[p * R + r] = 0;
        d[r] = 0.0f;
        dmin[r] = 0.0f;
      }
    }
    for (int h = 0; h < R / 8; ++h) {
      for (int j = 0; j < 4; ++j) {
        __m256i lo[8], hi[8];
        for (int i = 0; i < 8; ++i) {
          const int r = 8 * h + i;
          if (r < n_rows) {
            const auto& src = reinterpret_cast<const block_q4_K*>(rows[r])[b];
            const __m256i bits = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src.qs + 32 * j));
            lo[i] = _mm256_and_si256(bits, m4);
            hi[i] = _mm256_and_si256(_mm256_srli_epi16(bits, 4), m4);
          } else {
            lo[i] = hi[i] = _mm256_setzero_si256();
          }
        }
        transpose8x8(lo);
        transpose8x8(hi);
        for (int g = 0; g < 8; ++g) {
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(blk + ((2 * j) * 8 + g) * R * 4 + h * 32), lo[g]);
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(blk + ((2 * j + 1) * 8 + g) * R * 4 + h * 32), hi[g]);
        }
      }
    }
  }
}

// Pair sums of a Q8_K block's bsums (sub-block s of the weights covers bsums 2s and 2s + 1), as int16
// pairs (sub-blocks 2p, 2p + 1) in int32 p = 0..3 of the result.
inline __m128i ysum_pairs(const block_q8_K& y) {
  const __m256i bs = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(y.bsums));
  return _mm_hadd_epi16(_mm256_castsi256_si128(bs), _mm256_extracti128_si256(bs, 1));
}

// ---- Q4_K, AVX2: 8 rows. maddubs of nibbles (0..15) by int8 sums to at most 3840 per int16 pair, so a
// whole sub-block (8 groups) adds up in int16 before the scale is applied with one madd.
template <int NC>
void run8_q4k_avx2_cols(int64_t nb, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride,
                        float* out, int64_t out_stride) {
  constexpr int R = 8;
  constexpr size_t stride = q4k_gemm_block_stride(R);
  const block_q8_K* act[NC];
  for (int c = 0; c < NC; ++c) act[c] = reinterpret_cast<const block_q8_K*>(a + static_cast<size_t>(c) * a_stride);
  __m256 acc[NC];
  for (auto& v : acc) v = _mm256_setzero_ps();
  for (int64_t b = 0; b < nb; ++b) {
    const std::byte* blk = packed + static_cast<size_t>(b) * stride;
    __m256i isum[NC];
    for (auto& v : isum) v = _mm256_setzero_si256();
    for (int s = 0; s < 8; ++s) {
      const __m256i sc32 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(blk + 256 * R + s * R * 4));
      const __m256i sc = _mm256_or_si256(sc32, _mm256_slli_epi32(sc32, 16));  // scale in both int16 halves
      __m256i p[NC];
      for (auto& v : p) v = _mm256_setzero_si256();
      for (int g = 0; g < 8; ++g) {
        const __m256i q = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(blk + (s * 8 + g) * R * 4));
        for (int c = 0; c < NC; ++c) {
          const __m256i av = _mm256_set1_epi32(load4(act[c][b].qs + 32 * s + 4 * g));
          p[c] = _mm256_add_epi16(p[c], _mm256_maddubs_epi16(q, av));
        }
      }
      for (int c = 0; c < NC; ++c) isum[c] = _mm256_add_epi32(isum[c], _mm256_madd_epi16(p[c], sc));
    }
    const __m256 d = _mm256_loadu_ps(reinterpret_cast<const float*>(blk + 304 * R));
    const __m256 dmin = _mm256_loadu_ps(reinterpret_cast<const float*>(blk + 308 * R));
    for (int c = 0; c < NC; ++c) {
      const __m256i ys = _mm256_castsi128_si256(ysum_pairs(act[c][b]));
      __m256i summ = _mm256_setzero_si256();
      for (int q = 0; q < 4; ++q) {
        const __m256i mv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(blk + 288 * R + q * R * 4));
        summ = _mm256_add_epi32(summ, _mm256_madd_epi16(mv, _mm256_permutevar8x32_epi32(ys, _mm256_set1_epi32(q))));
      }
      const __m256 yd = _mm256_set1_ps(act[c][b].d);
      acc[c] = _mm256_fmadd_ps(_mm256_mul_ps(d, yd), _mm256_cvtepi32_ps(isum[c]), acc[c]);
      acc[c] = _mm256_fnmadd_ps(_mm256_mul_ps(dmin, yd), _mm256_cvtepi32_ps(summ), acc[c]);
    }
  }
  for (int c = 0; c < NC; ++c) {
    float* o = out + c * out_stride;
    if (n_rows == 8) {
      _mm256_storeu_ps(o, acc[c]);
    } else {
      alignas(32) float tmp[8];
      _mm256_store_ps(tmp, acc[c]);
      std::memcpy(o, tmp, static_cast<size_t>(n_rows) * sizeof(float));
    }
  }
}

inline void run8_q4k_avx2(int64_t n, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride,
                          int n_tok, float* out, int64_t out_stride) {
  for_each_column_group<3>(n_tok, [&](auto nc, int t0) {
    run8_q4k_avx2_cols<decltype(nc)::value>(n / QK_K, packed, n_rows, a + static_cast<size_t>(t0) * a_stride,
                                            a_stride, out + t0 * out_stride, out_stride);
  });
}

// ---- Q6_K packing: sub-block 4 h + k (h = 0, 1; k = 0..3) of a superblock is the 32 values
// ql (low 4 bits, low or high nibble) | qh (2 bits) of vec_dot_x86.hpp's KQ6_K decode.
inline __m256i q6k_values(const block_q6_K& b, int h, int k) {
  const __m256i m4 = _mm256_set1_epi8(0x0F), m30 = _mm256_set1_epi8(0x30);
  const __m256i ql = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.ql + 64 * h + 32 * (k & 1)));
  const __m256i qh = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.qh + 32 * h));
  const __m256i lo = k < 2 ? _mm256_and_si256(ql, m4) : _mm256_and_si256(_mm256_srli_epi16(ql, 4), m4);
  __m256i hi;
  switch (k) {
    case 0: hi = _mm256_slli_epi16(qh, 4); break;
    case 1: hi = _mm256_slli_epi16(qh, 2); break;
    case 2: hi = qh; break;
    default: hi = _mm256_srli_epi16(qh, 2); break;
  }
  return _mm256_or_si256(lo, _mm256_and_si256(hi, m30));
}

template <int R>
void pack_q6k(int64_t n, const std::byte* const* rows, int n_rows, std::byte* packed) {
  static_assert(R == 8 || R == 16);
  constexpr size_t stride = q6k_gemm_block_stride(R);
  const int64_t nb = n / QK_K;
  for (int64_t b = 0; b < nb; ++b) {
    std::byte* blk = packed + static_cast<size_t>(b) * stride;
    auto* scale = reinterpret_cast<int32_t*>(blk + 256 * R);
    auto* offpair = reinterpret_cast<int32_t*>(blk + 320 * R);
    auto* d = reinterpret_cast<float*>(blk + 352 * R);
    for (int r = 0; r < R; ++r) {
      if (r < n_rows) {
        const auto& src = reinterpret_cast<const block_q6_K*>(rows[r])[b];
        for (int j = 0; j < 16; ++j) {
          const auto s16 = static_cast<uint16_t>(static_cast<int16_t>(src.scales[j]));
          scale[j * R + r] = static_cast<int32_t>(s16 | (static_cast<uint32_t>(s16) << 16));
        }
        for (int p = 0; p < 8; ++p) {
          const auto lo = static_cast<uint16_t>(static_cast<int16_t>(src.scales[2 * p]));
          const auto hi = static_cast<uint16_t>(static_cast<int16_t>(src.scales[2 * p + 1]));
          offpair[p * R + r] = static_cast<int32_t>(lo | (static_cast<uint32_t>(hi) << 16));
        }
        d[r] = _cvtsh_ss(src.d);
      } else {
        for (int j = 0; j < 16; ++j) scale[j * R + r] = 0;
        for (int p = 0; p < 8; ++p) offpair[p * R + r] = 0;
        d[r] = 0.0f;
      }
    }
    for (int half = 0; half < R / 8; ++half) {
      for (int sb = 0; sb < 8; ++sb) {
        __m256i v[8];
        for (int i = 0; i < 8; ++i) {
          const int r = 8 * half + i;
          v[i] = r < n_rows ? q6k_values(reinterpret_cast<const block_q6_K*>(rows[r])[b], sb / 4, sb % 4)
                            : _mm256_setzero_si256();
        }
        transpose8x8(v);
        for (int g = 0; g < 8; ++g) {
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(blk + (sb * 8 + g) * R * 4 + half * 32), v[g]);
        }
      }
    }
  }
}

// ---- Q6_K, AVX2: 8 rows. maddubs of 6-bit values (0..63) by int8 reaches 16002 per int16 pair, so two
// groups add up in int16 before their scale (one per 16 elements = 4 groups) is applied with madd.
template <int NC>
void run8_q6k_avx2_cols(int64_t nb, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride,
                        float* out, int64_t out_stride) {
  constexpr int R = 8;
  constexpr size_t stride = q6k_gemm_block_stride(R);
  const block_q8_K* act[NC];
  for (int c = 0; c < NC; ++c) act[c] = reinterpret_cast<const block_q8_K*>(a + static_cast<size_t>(c) * a_stride);
  __m256 acc[NC];
  for (auto& v : acc) v = _mm256_setzero_ps();
  for (int64_t b = 0; b < nb; ++b) {
    const std::byte* blk = packed + static_cast<size_t>(b) * stride;
    __m256i isum[NC];
    for (auto& v : isum) v = _mm256_setzero_si256();
    for (int s = 0; s < 8; ++s) {
      for (int hq = 0; hq < 4; ++hq) {  // pairs of groups: 8 elements, half of a scale's 16
        const std::byte* q = blk + (s * 8 + 2 * hq) * R * 4;
        const __m256i sc = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(blk + 256 * R + (2 * s + hq / 2) * R * 4));
        const __m256i q0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q));
        const __m256i q1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + R * 4));
        for (int c = 0; c < NC; ++c) {
          const int8_t* y = act[c][b].qs + 32 * s + 8 * hq;
          const __m256i p = _mm256_add_epi16(_mm256_maddubs_epi16(q0, _mm256_set1_epi32(load4(y))),
                                             _mm256_maddubs_epi16(q1, _mm256_set1_epi32(load4(y + 4))));
          isum[c] = _mm256_add_epi32(isum[c], _mm256_madd_epi16(p, sc));
        }
      }
    }
    const __m256 d = _mm256_loadu_ps(reinterpret_cast<const float*>(blk + 352 * R));
    for (int c = 0; c < NC; ++c) {
      __m256i off = _mm256_setzero_si256();
      for (int q = 0; q < 8; ++q) {
        const __m256i sp = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(blk + 320 * R + q * R * 4));
        int32_t bs;
        std::memcpy(&bs, act[c][b].bsums + 2 * q, 4);
        off = _mm256_add_epi32(off, _mm256_madd_epi16(sp, _mm256_set1_epi32(bs)));
      }
      const __m256i sumi = _mm256_sub_epi32(isum[c], _mm256_slli_epi32(off, 5));
      acc[c] = _mm256_fmadd_ps(_mm256_mul_ps(d, _mm256_set1_ps(act[c][b].d)), _mm256_cvtepi32_ps(sumi), acc[c]);
    }
  }
  for (int c = 0; c < NC; ++c) {
    float* o = out + c * out_stride;
    if (n_rows == 8) {
      _mm256_storeu_ps(o, acc[c]);
    } else {
      alignas(32) float tmp[8];
      _mm256_store_ps(tmp, acc[c]);
      std::memcpy(o, tmp, static_cast<size_t>(n_rows) * sizeof(float));
    }
  }
}

inline void run8_q6k_avx2(int64_t n, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride,
                          int n_tok, float* out, int64_t out_stride) {
  for_each_column_group<3>(n_tok, [&](auto nc, int t0) {
    run8_q6k_avx2_cols<decltype(nc)::value>(n / QK_K, packed, n_rows, a + static_cast<size_t>(t0) * a_stride,
                                            a_stride, out + t0 * out_stride, out_stride);
  });
}

#if defined(__AVX512BW__) && defined(__AVX512VL__)
inline void store16(float* o, __m512 v, int n_rows) {
  if (n_rows == 16) {
    _mm512_storeu_ps(o, v);
  } else {
    _mm512_mask_storeu_ps(o, static_cast<__mmask16>((1u << n_rows) - 1u), v);
  }
}

// ---- AVX-512 BW without VNNI: 16 rows, maddubs on |w| with w's sign moved onto the activations by a
// masked negation (AVX-512 has no vpsignb).
template <int NC>
void run16_bw_cols(int64_t nb, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride,
                   float* out, int64_t out_stride) {
  constexpr size_t stride = q8_gemm_block_stride(16);
  const block_q8_0* act[NC];
  for (int c = 0; c < NC; ++c) act[c] = reinterpret_cast<const block_q8_0*>(a + static_cast<size_t>(c) * a_stride);
  __m512 acc[NC];
  for (auto& v : acc) v = _mm512_setzero_ps();
  const __m512i ones = _mm512_set1_epi16(1), zero = _mm512_setzero_si512();
  for (int64_t b = 0; b < nb; ++b) {
    const std::byte* blk = packed + static_cast<size_t>(b) * stride;
    __m512i sumi[NC];
    for (auto& v : sumi) v = _mm512_setzero_si512();
    for (int g = 0; g < 8; ++g) {
      const __m512i wv = _mm512_loadu_si512(blk + 64 * g);
      const __m512i aw = _mm512_abs_epi8(wv);
      const __mmask64 neg = _mm512_movepi8_mask(wv);
      for (int c = 0; c < NC; ++c) {
        const __m512i av = _mm512_set1_epi32(load4(act[c][b].qs + 4 * g));
        const __m512i p = _mm512_maddubs_epi16(aw, _mm512_mask_sub_epi8(av, neg, zero, av));
        sumi[c] = _mm512_add_epi32(sumi[c], _mm512_madd_epi16(p, ones));
      }
    }
    const __m512 dw = _mm512_loadu_ps(blk + 16 * 32);
    for (int c = 0; c < NC; ++c) {
      const __m512 scale = _mm512_mul_ps(dw, _mm512_set1_ps(_cvtsh_ss(act[c][b].d)));
      acc[c] = _mm512_fmadd_ps(_mm512_cvtepi32_ps(sumi[c]), scale, acc[c]);
    }
  }
  for (int c = 0; c < NC; ++c) store16(out + c * out_stride, acc[c], n_rows);
}

inline void run16_bw(int64_t n, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride, int n_tok,
              float* out, int64_t out_stride) {
  for_each_column_group<6>(n_tok, [&](auto nc, int t0) {
    run16_bw_cols<decltype(nc)::value>(n / 32, packed, n_rows, a + static_cast<size_t>(t0) * a_stride, a_stride,
                                       out + t0 * out_stride, out_stride);
  });
}

// ---- Q4_K, 16 rows of 512 bits: maddubs (BW) or vpdpbusd (VNNI: the nibbles are the unsigned operand,
// the activations stay signed; the sub-block's int32 sum is scaled with one 32-bit multiply).
template <int NC, bool Vnni>
void run16_q4k_cols(int64_t nb, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride,
                    float* out, int64_t out_stride) {
#if !defined(__AVX512VNNI__)
  static_assert(!Vnni, "the VNNI kernel needs a VNNI build");
#endif
  constexpr int R = 16;
  constexpr size_t stride = q4k_gemm_block_stride(R);
  const block_q8_K* act[NC];
  for (int c = 0; c < NC; ++c) act[c] = reinterpret_cast<const block_q8_K*>(a + static_cast<size_t>(c) * a_stride);
  __m512 acc[NC];
  for (auto& v : acc) v = _mm512_setzero_ps();
  for (int64_t b = 0; b < nb; ++b) {
    const std::byte* blk = packed + static_cast<size_t>(b) * stride;
    __m512i isum[NC];
    for (auto& v : isum) v = _mm512_setzero_si512();
    for (int s = 0; s < 8; ++s) {
      const __m512i sc32 = _mm512_loadu_si512(blk + 256 * R + s * R * 4);
      __m512i p[NC];
      for (auto& v : p) v = _mm512_setzero_si512();
      for (int g = 0; g < 8; ++g) {
        const __m512i q = _mm512_loadu_si512(blk + (s * 8 + g) * R * 4);
        for (int c = 0; c < NC; ++c) {
          const __m512i av = _mm512_set1_epi32(load4(act[c][b].qs + 32 * s + 4 * g));
#if defined(__AVX512VNNI__)
          if constexpr (Vnni) {
            p[c] = _mm512_dpbusd_epi32(p[c], q, av);
          } else
#endif
          {
            p[c] = _mm512_add_epi16(p[c], _mm512_maddubs_epi16(q, av));
          }
        }
      }
      if constexpr (Vnni) {
        for (int c = 0; c < NC; ++c) isum[c] = _mm512_add_epi32(isum[c], _mm512_mullo_epi32(p[c], sc32));
      } else {
        const __m512i sc = _mm512_or_si512(sc32, _mm512_slli_epi32(sc32, 16));
        for (int c = 0; c < NC; ++c) isum[c] = _mm512_add_epi32(isum[c], _mm512_madd_epi16(p[c], sc));
      }
    }
    const __m512 d = _mm512_loadu_ps(blk + 304 * R);
    const __m512 dmin = _mm512_loadu_ps(blk + 308 * R);
    for (int c = 0; c < NC; ++c) {
      const __m512i ys = _mm512_castsi128_si512(ysum_pairs(act[c][b]));
      __m512i summ = _mm512_setzero_si512();
      for (int q = 0; q < 4; ++q) {
        const __m512i mv = _mm512_loadu_si512(blk + 288 * R + q * R * 4);
        summ = _mm512_add_epi32(summ, _mm512_madd_epi16(mv, _mm512_permutexvar_epi32(_mm512_set1_epi32(q), ys)));
      }
      const __m512 yd = _mm512_set1_ps(act[c][b].d);
      acc[c] = _mm512_fmadd_ps(_mm512_mul_ps(d, yd), _mm512_cvtepi32_ps(isum[c]), acc[c]);
      acc[c] = _mm512_fnmadd_ps(_mm512_mul_ps(dmin, yd), _mm512_cvtepi32_ps(summ), acc[c]);
    }
  }
  for (int c = 0; c < NC; ++c) store16(out + c * out_stride, acc[c], n_rows);
}

template <bool Vnni>
void run16_q4k(int64_t n, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride, int n_tok,
               float* out, int64_t out_stride) {
  for_each_column_group<6>(n_tok, [&](auto nc, int t0) {
    run16_q4k_cols<decltype(nc)::value, Vnni>(n / QK_K, packed, n_rows, a + static_cast<size_t>(t0) * a_stride,
                                              a_stride, out + t0 * out_stride, out_stride);
  });
}

// ---- Q6_K, 16 rows of 512 bits: maddubs pairs (BW) or vpdpbusd over a scale's 4 groups (VNNI, the
// 6-bit values as the unsigned operand) scaled with one 32-bit multiply.
template <int NC, bool Vnni>
void run16_q6k_cols(int64_t nb, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride,
                    float* out, int64_t out_stride) {
#if !defined(__AVX512VNNI__)
  static_assert(!Vnni, "the VNNI kernel needs a VNNI build");
#endif
  constexpr int R = 16;
  constexpr size_t stride = q6k_gemm_block_stride(R);
  const block_q8_K* act[NC];
  for (int c = 0; c < NC; ++c) act[c] = reinterpret_cast<const block_q8_K*>(a + static_cast<size_t>(c) * a_stride);
  __m512 acc[NC];
  for (auto& v : acc) v = _mm512_setzero_ps();
  for (int64_t b = 0; b < nb; ++b) {
    const std::byte* blk = packed + static_cast<size_t>(b) * stride;
    __m512i isum[NC];
    for (auto& v : isum) v = _mm512_setzero_si512();
    for (int j = 0; j < 16; ++j) {  // one scale: 16 elements, 4 groups
      const __m512i sc = _mm512_loadu_si512(blk + 256 * R + j * R * 4);
      const std::byte* q = blk + (j * 4) * R * 4;
      const __m512i q0 = _mm512_loadu_si512(q), q1 = _mm512_loadu_si512(q + R * 4);
      const __m512i q2 = _mm512_loadu_si512(q + 2 * R * 4), q3 = _mm512_loadu_si512(q + 3 * R * 4);
      for (int c = 0; c < NC; ++c) {
        const int8_t* y = act[c][b].qs + 16 * j;
        const __m512i y0 = _mm512_set1_epi32(load4(y)), y1 = _mm512_set1_epi32(load4(y + 4));
        const __m512i y2 = _mm512_set1_epi32(load4(y + 8)), y3 = _mm512_set1_epi32(load4(y + 12));
#if defined(__AVX512VNNI__)
        if constexpr (Vnni) {
          __m512i p = _mm512_dpbusd_epi32(_mm512_setzero_si512(), q0, y0);
          p = _mm512_dpbusd_epi32(p, q1, y1);
          p = _mm512_dpbusd_epi32(p, q2, y2);
          p = _mm512_dpbusd_epi32(p, q3, y3);
          isum[c] = _mm512_add_epi32(isum[c], _mm512_mullo_epi32(p, _mm512_srai_epi32(sc, 16)));
        } else
#endif
        {
          const __m512i p01 = _mm512_add_epi16(_mm512_maddubs_epi16(q0, y0), _mm512_maddubs_epi16(q1, y1));
          const __m512i p23 = _mm512_add_epi16(_mm512_maddubs_epi16(q2, y2), _mm512_maddubs_epi16(q3, y3));
          isum[c] = _mm512_add_epi32(isum[c], _mm512_add_epi32(_mm512_madd_epi16(p01, sc), _mm512_madd_epi16(p23, sc)));
        }
      }
    }
    const __m512 d = _mm512_loadu_ps(blk + 352 * R);
    for (int c = 0; c < NC; ++c) {
      __m512i off = _mm512_setzero_si512();
      for (int q = 0; q < 8; ++q) {
        int32_t bs;
        std::memcpy(&bs, act[c][b].bsums + 2 * q, 4);
        off = _mm512_add_epi32(off, _mm512_madd_epi16(_mm512_loadu_si512(blk + 320 * R + q * R * 4), _mm512_set1_epi32(bs)));
      }
      const __m512i sumi = _mm512_sub_epi32(isum[c], _mm512_slli_epi32(off, 5));
      acc[c] = _mm512_fmadd_ps(_mm512_mul_ps(d, _mm512_set1_ps(act[c][b].d)), _mm512_cvtepi32_ps(sumi), acc[c]);
    }
  }
  for (int c = 0; c < NC; ++c) store16(out + c * out_stride, acc[c], n_rows);
}

template <bool Vnni>
void run16_q6k(int64_t n, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride, int n_tok,
               float* out, int64_t out_stride) {
  for_each_column_group<6>(n_tok, [&](auto nc, int t0) {
    run16_q6k_cols<decltype(nc)::value, Vnni>(n / QK_K, packed, n_rows, a + static_cast<size_t>(t0) * a_stride,
                                              a_stride, out + t0 * out_stride, out_stride);
  });
}
#endif

#if defined(__AVX512VNNI__) && defined(__AVX512BW__)
// ---- AVX-512 VNNI: 16 rows; the activations are made unsigned (a + 128, an XOR of the sign bit) so
// that vpdpbusd takes the signed weights as they are; 128 * sum(w) per row comes off per block.
template <int NC>
void run16_vnni_cols(int64_t nb, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride,
                     float* out, int64_t out_stride) {
  constexpr size_t stride = q8_gemm_block_stride(16);
  const block_q8_0* act[NC];
  for (int c = 0; c < NC; ++c) act[c] = reinterpret_cast<const block_q8_0*>(a + static_cast<size_t>(c) * a_stride);
  __m512 acc[NC];
  for (auto& v : acc) v = _mm512_setzero_ps();
  constexpr int32_t kFlip = static_cast<int32_t>(0x80808080u);
  for (int64_t b = 0; b < nb; ++b) {
    const std::byte* blk = packed + static_cast<size_t>(b) * stride;
    const __m512i wsum = _mm512_loadu_si512(blk + 16 * 36);
    __m512i sumi[NC];
    for (auto& v : sumi) v = _mm512_setzero_si512();
    for (int g = 0; g < 8; ++g) {
      const __m512i wv = _mm512_loadu_si512(blk + 64 * g);
      for (int c = 0; c < NC; ++c) {
        sumi[c] = _mm512_dpbusd_epi32(sumi[c], _mm512_set1_epi32(load4(act[c][b].qs + 4 * g) ^ kFlip), wv);
      }
    }
    const __m512 dw = _mm512_loadu_ps(blk + 16 * 32);
    for (int c = 0; c < NC; ++c) {
      const __m512 scale = _mm512_mul_ps(dw, _mm512_set1_ps(_cvtsh_ss(act[c][b].d)));
      acc[c] = _mm512_fmadd_ps(_mm512_cvtepi32_ps(_mm512_sub_epi32(sumi[c], wsum)), scale, acc[c]);
    }
  }
  for (int c = 0; c < NC; ++c) store16(out + c * out_stride, acc[c], n_rows);
}

inline void run16_vnni(int64_t n, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride, int n_tok,
                float* out, int64_t out_stride) {
  for_each_column_group<8>(n_tok, [&](auto nc, int t0) {
    run16_vnni_cols<decltype(nc)::value>(n / 32, packed, n_rows, a + static_cast<size_t>(t0) * a_stride, a_stride,
                                         out + t0 * out_stride, out_stride);
  });
}
#endif

}  // namespace
}  // namespace navee::kernels
