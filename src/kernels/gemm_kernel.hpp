#pragma once
// Internal: the packed GEMM of gemm.cpp written once over a vector policy P (AVX-512, AVX2, scalar), so
// every ISA runs the same loops and only the register width and the few intrinsics differ.
//
//   C[MR tokens][NR outputs] (=|+=) A[MR][kc] . B[kc][NR]
//
// A (activations) is packed per panel of MR tokens as [k][MR] (broadcast one value per FMA row), B
// (weights, converted to f32 once per packed panel) as [k][NR] (NR / W vector loads per k). Each output
// is one FMA chain over k = 0, 1, 2, ... in order, whatever the ISA, blocking or thread count: a kc block
// resumes the chain from the partial sums stored in C. So every f32 path gives the same bits as a scalar
// loop of std::fma (tests/kernels/gemm_test.cpp checks that; the bf16 pair kernel adds two products per
// step, gemm_bf16_avx512.cpp).
//
// A policy provides: W (floats per vector), MR, NR (a multiple of W), V, zero, load, store, bcast,
// fmadd, load_row(DType, ptr) -> W values of a weight row as f32, transpose(V[W]), and round_f16 /
// round_bf16 over W floats (ggml's round-to-nearest-even).

#include <navee/core/dtype.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/kernels/gemm.hpp>
#include <navee/kernels/matmul.hpp>
#include <navee/kernels/ops.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace navee::kernels {

// How activations are rounded before the product: ggml rounds them to the weight's vec_dot type (f16 for
// F16 weights, bf16 for BF16), and F32 weights take them as they are.
enum class ActRounding { None, F16, Bf16 };

// One ISA's kernels, as gemm.cpp and attention_tiled.cpp drive them. The packed operands are arrays of
// 32-bit slots: one f32 value per slot (k_pack 1), or a pair of bf16 values of consecutive k (k_pack 2,
// the dpbf16 kernel: the pair's products summed into one f32 lane per instruction). "k" below counts slots.
struct GemmKernels {
  int mr = 0;  // tokens per micro-tile
  int nr = 0;  // outputs per micro-tile
  // c[m * ldc + n] (+)= sum_k a[k * mr + m] * b[k * ldb + n] for m < mr, n < nr (the full tile).
  void (*micro)(int64_t kc, const float* a, const float* b, int64_t ldb, float* c, int64_t ldc, bool accumulate);
  // dst[k * mr + m] = round(x[m * ldx + k]) for m < rows, 0 for rows <= m < mr; k < kdim (columns of x;
  // k_pack 2: the rounding is always bf16, slot k holds columns 2k, 2k + 1, the last one 0 past kdim).
  void (*pack_a)(const float* x, int64_t ldx, int rows, int64_t kdim, ActRounding r, float* dst);
  // dst[k * nr + j] = row j of w at column k0 + k for j < rows, 0 for rows <= j < nr; columns k0 .. k0 + kc
  // (k_pack 1: as f32; k_pack 2: as bf16 pairs, k0 even, the last one 0 past kc).
  void (*pack_b)(const std::byte* w, size_t w_stride, DType type, int rows, int64_t k0, int64_t kc, float* dst);
  // One step of an online softmax (attention_tiled.cpp) over a tile of scores s[i * lds + j], i < rows,
  // j < cols: x = s * scale; m_new = max(m[i], max_j x); alpha[i] = exp(m[i] - m_new);
  // p = exp(x - m_new) stored packed for micro() as p[(i / mr) * kt * mr + j * mr + i % mr];
  // l[i] = l[i] * alpha[i] + sum_j p; m[i] = m_new. rows is a multiple of mr, cols <= kt.
  void (*online_softmax)(const float* s, int64_t lds, int rows, int64_t cols, int64_t kt, float scale, float* m,
                         float* l, float* alpha, float* p);
  int k_pack = 1;  // columns per packed slot
};

GemmKernels gemm_kernels_scalar();
#if defined(__x86_64__)
GemmKernels gemm_kernels_avx2();
GemmKernels gemm_kernels_avx512();
// bf16 pairs through vdpbf16ps (AVX-512 BF16; gemm_bf16_avx512.cpp): the same tile shape as the AVX-512F
// kernel, twice its products per instruction. No online_softmax: attention keeps the f32 kernels.
GemmKernels gemm_kernels_avx512_bf16();
#endif
// The f32 kernels gemm() uses on the active ISA, or null where it hands over to matmul().
const GemmKernels* gemm_kernels_active();
// The kernels gemm() uses for `type` weights at `precision` (the pair kernel where gemm.hpp says so).
const GemmKernels* gemm_kernels_for(DType type, GemmPrecision precision);
// gemm() on the given kernels (tests run every path this way).
void gemm_with(const GemmKernels& k, const WeightMatrix& w, const float* x, int64_t n_tokens, float* out,
               int64_t out_stride, ThreadPool& pool);
// attention_tiled() on the given kernels; attention_tiled_fits says whether the shape suits them.
bool attention_tiled_fits(const GemmKernels& k, const AttentionShape& s);
void attention_tiled_with(const GemmKernels& k, const float* q, const float* kk, const float* v, float* out,
                          const AttentionShape& s, ThreadPool& pool);

namespace gemm_impl {

template <class P>
void micro(int64_t kc, const float* a, const float* b, int64_t ldb, float* c, int64_t ldc, bool accumulate) {
  constexpr int MR = P::MR, NV = P::NR / P::W;
  typename P::V acc[MR][NV];
  for (int m = 0; m < MR; ++m)
    for (int v = 0; v < NV; ++v) acc[m][v] = accumulate ? P::load(c + m * ldc + v * P::W) : P::zero();
  for (int64_t k = 0; k < kc; ++k) {
    typename P::V bv[NV];
    for (int v = 0; v < NV; ++v) bv[v] = P::load(b + k * ldb + v * P::W);
    const float* ak = a + k * MR;
    for (int m = 0; m < MR; ++m) {
      const typename P::V av = P::bcast(ak + m);
      for (int v = 0; v < NV; ++v) acc[m][v] = P::fmadd(av, bv[v], acc[m][v]);
    }
  }
  for (int m = 0; m < MR; ++m)
    for (int v = 0; v < NV; ++v) P::store(c + m * ldc + v * P::W, acc[m][v]);
}

template <class P>
void round_row(const float* x, int64_t n, ActRounding r, float* out) {
  int64_t i = 0;
  if (r == ActRounding::F16) {
    for (; i + P::W <= n; i += P::W) P::round_f16(x + i, out + i);
    for (; i < n; ++i) out[i] = f16_to_f32(f32_to_f16(x[i]));
  } else if (r == ActRounding::Bf16) {
    for (; i + P::W <= n; i += P::W) P::round_bf16(x + i, out + i);
    for (; i < n; ++i) out[i] = bf16_to_f32(f32_to_bf16(x[i]));
  } else {
    std::memcpy(out, x, static_cast<size_t>(n) * sizeof(float));
  }
}

template <class P>
void pack_a(const float* x, int64_t ldx, int rows, int64_t kdim, ActRounding r, float* dst) {
  constexpr int MR = P::MR;
  // Round a row at a time into a small buffer (vectorised), then interleave: the scatter is one store
  // per value, against 2 * n_outputs FLOPs that value takes part in.
  constexpr int64_t kChunk = 512;
  float buf[kChunk];
  for (int m = 0; m < MR; ++m) {
    if (m >= rows) {
      for (int64_t k = 0; k < kdim; ++k) dst[k * MR + m] = 0.0f;
      continue;
    }
    for (int64_t k0 = 0; k0 < kdim; k0 += kChunk) {
      const int64_t n = std::min(kChunk, kdim - k0);
      round_row<P>(x + m * ldx + k0, n, r, buf);
      for (int64_t k = 0; k < n; ++k) dst[(k0 + k) * MR + m] = buf[k];
    }
  }
}

inline float weight_value(const std::byte* row, DType type, int64_t k) {
  uint16_t h;
  switch (type) {
    case DType::F16: std::memcpy(&h, row + 2 * k, 2); return f16_to_f32(h);
    case DType::BF16: std::memcpy(&h, row + 2 * k, 2); return bf16_to_f32(h);
    default: {
      float f;
      std::memcpy(&f, row + 4 * k, 4);
      return f;
    }
  }
}

template <class P>
void pack_b(const std::byte* w, size_t w_stride, DType type, int rows, int64_t k0, int64_t kc, float* dst) {
  constexpr int W = P::W, NR = P::NR;
  const size_t elem = type == DType::F32 ? 4 : 2;
  // W rows x W columns at a time: convert each row's W values (F16C / shift), transpose in registers,
  // store W consecutive k of W outputs.
  for (int j0 = 0; j0 < NR; j0 += W) {
    int64_t k = 0;
    if (j0 < rows) {
      for (; k + W <= kc; k += W) {
        typename P::V t[W];
        for (int r = 0; r < W; ++r)
          t[r] = j0 + r < rows ? P::load_row(type, w + static_cast<size_t>(j0 + r) * w_stride + (k0 + k) * elem)
                               : P::zero();
        P::transpose(t);
        for (int i = 0; i < W; ++i) P::store(dst + (k + i) * NR + j0, t[i]);
      }
    }
    for (; k < kc; ++k)
      for (int j = j0; j < j0 + W; ++j)
        dst[k * NR + j] = j < rows ? weight_value(w + static_cast<size_t>(j) * w_stride, type, k0 + k) : 0.0f;
  }
}

template <class P>
void online_softmax(const float* s, int64_t lds, int rows, int64_t cols, int64_t kt, float scale, float* m, float* l,
                    float* alpha, float* p) {
  constexpr int W = P::W, MR = P::MR;
  constexpr int64_t kMaxCols = 256;
  alignas(64) float x[kMaxCols + W];
  const int64_t padded = (cols + W - 1) / W * W;
  const typename P::V vscale = P::set1(scale);
  for (int i = 0; i < rows; ++i) {
    const float* row = s + i * lds;
    int64_t j = 0;
    typename P::V vmax = P::set1(m[i]);
    for (; j + W <= cols; j += W) {
      const typename P::V xv = P::mul(P::load(row + j), vscale);
      P::store(x + j, xv);
      vmax = P::max(vmax, xv);
    }
    float mx = P::hmax(vmax);
    for (; j < cols; ++j) {
      x[j] = row[j] * scale;
      mx = std::max(mx, x[j]);
    }
    for (j = cols; j < padded; ++j) x[j] = -std::numeric_limits<float>::infinity();
    const typename P::V vm = P::set1(mx);
    typename P::V sum = P::zero();
    for (j = 0; j < padded; j += W) {
      const typename P::V e = P::exp(P::sub(P::load(x + j), vm));
      P::store(x + j, e);
      sum = P::add(sum, e);
    }
    const float a = m[i] == -std::numeric_limits<float>::infinity() ? 0.0f : P::exp1(m[i] - mx);
    alpha[i] = a;
    l[i] = l[i] * a + P::hsum(sum);
    m[i] = mx;
    float* dst = p + (i / MR) * kt * MR + i % MR;
    for (j = 0; j < cols; ++j) dst[j * MR] = x[j];
  }
}

template <class P>
GemmKernels kernels() {
  return {P::MR, P::NR, micro<P>, pack_a<P>, pack_b<P>, online_softmax<P>};
}

}  // namespace gemm_impl
}  // namespace navee::kernels
