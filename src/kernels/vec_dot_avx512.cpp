// AVX-512 build of the x86 kernels: the same code compiled with AVX-512 VL/VNNI, so the u8 x s8 sums use
// vpdpbusd and the compiler gets 32 vector registers; F16 and F32 weights get 512-bit kernels. Types
// without a kernel here or in vec_dot_x86.hpp keep the scalar one.

// GCC 12 reports its own _mm512_undefined_* placeholders as maybe-uninitialized under -O3.
#if defined(__GNUC__) && !defined(__clang__)  // GCC 12 only: false positives in its AVX-512 headers
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "vec_dot_x86.hpp"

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

}  // namespace

void register_avx512_kernels(DType type, TypeKernels& out) {
  register_x86_common(type, out);
  switch (type) {
    case DType::F32: out.dot_tile = float_tile512<Load16F32>; break;
    case DType::F16: out.dot_tile = float_tile512<Load16F16>; break;
    default: break;
  }
}

}  // namespace navee::kernels
