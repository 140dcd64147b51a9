// AVX-512 build of the x86 kernels: the same code compiled with AVX-512 VL/VNNI, so the u8 x s8 sums use
// vpdpbusd and the compiler gets 32 vector registers; F16 and F32 weights get 512-bit kernels. Types
// without a kernel here or in vec_dot_x86.hpp keep the scalar one.

// GCC 12 reports its own _mm512_undefined_* placeholders as maybe-uninitialized under -O3.
#if defined(__GNUC__) && !defined(__clang__)  // GCC 12 only: false positives in its AVX-512 headers
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include "vec_dot_x86.hpp"

#include <cstring>
#include <vector>

namespace navee::kernels {
namespace {

struct Load16F32 {
  using T = float;
  static __m512 load16(const T* p) { return _mm512_loadu_ps(p); }
  static float one(T v) { return v; }
};
struct Load16F16 {
  using T = uint16_t;
  static __m512 load16(const T* p) {
    return _mm512_cvtph_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
  }
  static float one(T v) { return h2f(v); }
};

// Weights of type L against f32 activations (already rounded to L's precision), 16 lanes per step.
template <class L, int NT>
void float_tile512_nt(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a,
                      size_t a_stride, float* out, int64_t out_stride) {
  using T = typename L::T;
  constexpr int NA = NT == 1 ? 4 : (NT == 2 ? 2 : 1);  // independent FMA chains per token
  const float* act[NT];
  for (int t = 0; t < NT; ++t) act[t] = reinterpret_cast<const float*>(a + static_cast<size_t>(t) * a_stride);
  for (int r = 0; r < n_rows; ++r) {
    const T* x = reinterpret_cast<const T*>(w + static_cast<size_t>(r) * w_stride);
    __m512 acc[NA][NT];
    for (auto& row : acc)
      for (auto& v : row) v = _mm512_setzero_ps();
    int64_t i = 0;
    for (; i + 16 * NA <= n; i += 16 * NA) {
      for (int u = 0; u < NA; ++u) {
        const __m512 wv = L::load16(x + i + 16 * u);
        for (int t = 0; t < NT; ++t) acc[u][t] = _mm512_fmadd_ps(wv, _mm512_loadu_ps(act[t] + i + 16 * u), acc[u][t]);
      }
    }
    for (; i + 16 <= n; i += 16) {
      const __m512 wv = L::load16(x + i);
      for (int t = 0; t < NT; ++t) acc[0][t] = _mm512_fmadd_ps(wv, _mm512_loadu_ps(act[t] + i), acc[0][t]);
    }
    for (int t = 0; t < NT; ++t) {
      __m512 s = acc[0][t];
      for (int u = 1; u < NA; ++u) s = _mm512_add_ps(s, acc[u][t]);
      float sum = _mm512_reduce_add_ps(s);
      for (int64_t j = i; j < n; ++j) sum += L::one(x[j]) * act[t][j];
      out[t * out_stride + r] = sum;
    }
  }
}

template <class L>
void float_tile512(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a, size_t a_stride,
                   int n_tok, float* out, int64_t out_stride) {
  for_each_token_group(n_tok, [&](auto nt, int t0) {
    float_tile512_nt<L, decltype(nt)::value>(n, w, w_stride, n_rows, a + static_cast<size_t>(t0) * a_stride, a_stride,
                                             out + t0 * out_stride, out_stride);
  });
}

// ---- Q4_K x Q8_K for one token (decode), two sub-blocks per 512-bit register. Sub-blocks 2p and 2p + 1
// share the bytes qs[32 p .. 32 p + 31] (low and high nibbles), so one 64-byte load holds the low nibbles
// of sub-blocks (0, 2) or (4, 6) and the high nibbles of (1, 3) or (5, 7). The token's activations are
// regrouped into those pairs once per call (every row of the tile reads them), with the sums of each
// sub-block for the mins. maddubs gives i16 pair sums, vpdpwssd multiplies them by the sub-block scale and
// adds into i32 lanes: 3 instructions per 64 weights where the 256-bit kernel needs 5 per 32. The integer
// sums are exact and the f32 steps are the 256-bit kernel's, one superblock at a time.
struct Q4kPairedActs {
  __m512i q[4];  // sub-blocks (0, 2), (1, 3), (4, 6), (5, 7): 32 int8 each
  __m128i sums;  // i16 sums of sub-blocks 0 .. 7
  float d;
};

void pair_q4k_acts(const block_q8_K* y, int64_t nb, Q4kPairedActs* out) {
  for (int64_t i = 0; i < nb; ++i) {
    const auto both = [&](int lo, int hi) {
      return _mm512_inserti64x4(_mm512_castsi256_si512(load256(y[i].qs + 32 * lo)), load256(y[i].qs + 32 * hi), 1);
    };
    out[i].q[0] = both(0, 2);
    out[i].q[1] = both(1, 3);
    out[i].q[2] = both(4, 6);
    out[i].q[3] = both(5, 7);
    const __m256i bs = load256(y[i].bsums);
    out[i].sums = _mm_hadd_epi16(_mm256_castsi256_si128(bs), _mm256_extracti128_si256(bs, 1));
    out[i].d = y[i].d;
  }
}

// The 8 scales then the 8 mins of a Q4_K superblock as i16 (unpack_scales_k4's bytes, without the round
// trip through memory). 32-bit lanes: (u0 & 0x3f.., (u2 & 0x0f..) | ((u0 >> 6) & 3..) << 4, u1 & 0x3f..,
// ((u2 >> 4) & 0x0f..) | ((u1 >> 6) & 3..) << 4) where u0..u2 are the 12 packed bytes.
__m256i q4k_scales_mins(const uint8_t* packed) {
  uint32_t u[3];
  std::memcpy(u, packed, 12);
  const __m128i v = _mm_setr_epi32(static_cast<int>(u[0]), static_cast<int>(u[1]), static_cast<int>(u[2]), 0);
  const __m128i x = _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 1, 0, 0));  // u0 u0 u1 u1
  const __m128i z = _mm_shuffle_epi32(v, _MM_SHUFFLE(2, 2, 2, 2));  // u2 x 4
  const __m128i k6 = _mm_setr_epi32(0x3f3f3f3f, 0x03030303, 0x3f3f3f3f, 0x03030303);
  const __m128i k4 = _mm_setr_epi32(0, 0x0f0f0f0f, 0, 0x0f0f0f0f);
  const __m128i hi2 =
      _mm_sllv_epi32(_mm_and_si128(_mm_srlv_epi32(x, _mm_setr_epi32(0, 6, 0, 6)), k6), _mm_setr_epi32(0, 4, 0, 4));
  const __m128i lo4 = _mm_and_si128(_mm_srlv_epi32(z, _mm_setr_epi32(0, 0, 0, 4)), k4);
  return _mm256_cvtepu8_epi16(_mm_or_si128(hi2, lo4));
}

float q4k_dot512(int64_t nb, const block_q4_K* w, const Q4kPairedActs* act, const __m512i (&pair_idx)[4]) {
  const __m512i m4 = _mm512_set1_epi8(0x0F);
  __m512 acc[2] = {_mm512_setzero_ps(), _mm512_setzero_ps()};
  __m128 acc_min = _mm_setzero_ps();
  for (int64_t i = 0; i < nb; ++i) {
    const block_q4_K& b = w[i];
    const Q4kPairedActs& a = act[i];
    prefetch_block_ahead<sizeof(block_q4_K)>(&b);
    const __m256i s16 = q4k_scales_mins(b.scales);
    // The 8 i16 scales fill one 128-bit lane: copied to all four, an in-lane byte shuffle spreads them.
    const __m512i sc = _mm512_broadcast_i32x4(_mm256_castsi256_si128(s16));
    const __m512i q0 = _mm512_loadu_si512(b.qs), q1 = _mm512_loadu_si512(b.qs + 64);
    const __m512i nib[4] = {_mm512_and_si512(q0, m4), _mm512_and_si512(_mm512_srli_epi16(q0, 4), m4),
                            _mm512_and_si512(q1, m4), _mm512_and_si512(_mm512_srli_epi16(q1, 4), m4)};
    __m512i sumi = _mm512_setzero_si512();
    for (int k = 0; k < 4; ++k)
      sumi = _mm512_dpwssd_epi32(sumi, _mm512_maddubs_epi16(nib[k], a.q[k]), _mm512_shuffle_epi8(sc, pair_idx[k]));
    acc[i & 1] = _mm512_fmadd_ps(_mm512_set1_ps(h2f(b.d) * a.d), _mm512_cvtepi32_ps(sumi), acc[i & 1]);
    const __m128i mins = _mm_madd_epi16(_mm256_extracti128_si256(s16, 1), a.sums);
    acc_min = _mm_fmadd_ps(_mm_set1_ps(-h2f(b.dmin) * a.d), _mm_cvtepi32_ps(mins), acc_min);
  }
  return _mm512_reduce_add_ps(_mm512_add_ps(acc[0], acc[1])) + hsum(_mm256_zextps128_ps256(acc_min));
}

void q4k_tile512(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a, size_t a_stride,
                 int n_tok, float* out, int64_t out_stride) {
  if (n_tok != 1) {
    tile<KQ4_K>(n, w, w_stride, n_rows, a, a_stride, n_tok, out, out_stride);
    return;
  }
  const int64_t nb = n / QK_K;
  thread_local std::vector<Q4kPairedActs> paired;
  if (paired.size() < static_cast<size_t>(nb)) paired.resize(static_cast<size_t>(nb));
  pair_q4k_acts(reinterpret_cast<const block_q8_K*>(a), nb, paired.data());
  // Byte shuffles, built once: the i16 lanes of the lower 256 bits take the scale of the pair's first
  // sub-block, those of the upper 256 bits its second (bytes 2s, 2s + 1 of each 128-bit lane).
  struct PairIndex {
    __m512i idx[4];
    PairIndex() {
      const int firsts[4] = {0, 1, 4, 5};
      const auto bytes_of = [](int sub) {
        return _mm256_set1_epi16(static_cast<int16_t>((2 * sub) | ((2 * sub + 1) << 8)));
      };
      for (int k = 0; k < 4; ++k)
        idx[k] = _mm512_inserti64x4(_mm512_castsi256_si512(bytes_of(firsts[k])), bytes_of(firsts[k] + 2), 1);
    }
  };
  static const PairIndex pair;
  for (int r = 0; r < n_rows; ++r)
    out[r] = q4k_dot512(nb, reinterpret_cast<const block_q4_K*>(w + static_cast<size_t>(r) * w_stride), paired.data(),
                        pair.idx);
}

// ---- Q6_K x Q8_K for one token (decode): 64 weights per 512-bit register. In each 128-element half, ql
// bytes 0..63 give elements 0..63 (low nibbles) and 64..127 (high nibbles); the 32 qh bytes, in both
// register halves, give bits 4-5 shifted per half (sllv / srlv on 16-bit lanes, then masked per byte). So
// the activations are plain 64-byte loads. Weights stay unsigned (0..63); the -32 offset comes from the
// 16-element sums, whose groups are exactly the scale groups. Same integer sums as the 256-bit kernel.
float q6k_dot512(int64_t nb, const block_q6_K* w, const block_q8_K* y, const __m512i (&scale_idx)[4]) {
  const __m512i m4 = _mm512_set1_epi8(0x0F), m30 = _mm512_set1_epi8(0x30);
  // Per 16-bit lane: the lower 256 bits take the first quarter's shift, the upper ones the second's.
  const __m512i shl_lo = _mm512_inserti64x4(_mm512_set1_epi16(4), _mm256_set1_epi16(2), 1);
  const __m512i shr_hi = _mm512_inserti64x4(_mm512_setzero_si512(), _mm256_set1_epi16(2), 1);
  __m512 acc[2] = {_mm512_setzero_ps(), _mm512_setzero_ps()};
  for (int64_t i = 0; i < nb; ++i) {
    const block_q6_K& b = w[i];
    const block_q8_K& a = y[i];
    prefetch_block_ahead<sizeof(block_q6_K)>(&b);
    const __m256i s16 = _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(b.scales)));
    const __m512i sc = _mm512_castsi256_si512(s16);
    __m512i sumi = _mm512_setzero_si512();
    for (int h = 0; h < 2; ++h) {
      const __m512i ql = _mm512_loadu_si512(b.ql + 64 * h);
      const __m256i qh256 = load256(b.qh + 32 * h);
      const __m512i qh = _mm512_inserti64x4(_mm512_castsi256_si512(qh256), qh256, 1);
      const __m512i v0 =
          _mm512_or_si512(_mm512_and_si512(ql, m4), _mm512_and_si512(_mm512_sllv_epi16(qh, shl_lo), m30));
      const __m512i v1 = _mm512_or_si512(_mm512_and_si512(_mm512_srli_epi16(ql, 4), m4),
                                         _mm512_and_si512(_mm512_srlv_epi16(qh, shr_hi), m30));
      sumi = _mm512_dpwssd_epi32(sumi, _mm512_maddubs_epi16(v0, _mm512_loadu_si512(a.qs + 128 * h)),
                                 _mm512_permutexvar_epi16(scale_idx[2 * h], sc));
      sumi = _mm512_dpwssd_epi32(sumi, _mm512_maddubs_epi16(v1, _mm512_loadu_si512(a.qs + 128 * h + 64)),
                                 _mm512_permutexvar_epi16(scale_idx[2 * h + 1], sc));
    }
    const __m256i offset = _mm256_madd_epi16(s16, load256(a.bsums));  // x 32
    const __m512i total = _mm512_sub_epi32(sumi, _mm512_zextsi256_si512(_mm256_slli_epi32(offset, 5)));
    acc[i & 1] = _mm512_fmadd_ps(_mm512_set1_ps(h2f(b.d) * a.d), _mm512_cvtepi32_ps(total), acc[i & 1]);
  }
  return _mm512_reduce_add_ps(_mm512_add_ps(acc[0], acc[1]));
}

void q6k_tile512(int64_t n, const std::byte* w, size_t w_stride, int n_rows, const std::byte* a, size_t a_stride,
                 int n_tok, float* out, int64_t out_stride) {
  if (n_tok != 1) {
    tile<KQ6_K>(n, w, w_stride, n_rows, a, a_stride, n_tok, out, out_stride);
    return;
  }
  // Built once: register c covers elements 64 c .. 64 c + 63, its i16 lane p (elements 2p, 2p + 1) takes
  // scale 4c + p/8.
  struct ScaleIndex {
    __m512i idx[4];
    ScaleIndex() {
      for (int c = 0; c < 4; ++c) {
        alignas(64) int16_t lanes[32];
        for (int p = 0; p < 32; ++p) lanes[p] = static_cast<int16_t>(4 * c + p / 8);
        idx[c] = _mm512_load_si512(lanes);
      }
    }
  };
  static const ScaleIndex scale;
  const int64_t nb = n / QK_K;
  const auto* act = reinterpret_cast<const block_q8_K*>(a);
  for (int r = 0; r < n_rows; ++r)
    out[r] = q6k_dot512(nb, reinterpret_cast<const block_q6_K*>(w + static_cast<size_t>(r) * w_stride), act, scale.idx);
}

}  // namespace

void register_avx512_kernels(DType type, TypeKernels& out) {
  register_x86_common(type, out);
  switch (type) {
    case DType::F32: out.dot_tile = float_tile512<Load16F32>; break;
    case DType::F16: out.dot_tile = float_tile512<Load16F16>; break;
    case DType::Q4_K:
      out.dot_tile = q4k_tile512;
      break;
    case DType::Q6_K:
      out.dot_tile = q6k_tile512;
      break;
    default: break;
  }
}

}  // namespace navee::kernels
