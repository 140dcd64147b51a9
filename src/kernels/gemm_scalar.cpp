// Scalar policy of the packed GEMM (gemm_kernel.hpp): one float per "vector", 4 x 4 micro-tiles. It is
// the portable fallback (NEON builds, NAVEE_ISA=scalar) and runs the same FMA chains as the SIMD paths.

#include "kernels/gemm_kernel.hpp"

#include <cmath>

namespace navee::kernels {
namespace {

struct ScalarPolicy {
  static constexpr int W = 1, MR = 4, NR = 4;
  using V = float;
  static V zero() { return 0.0f; }
  static V load(const float* p) { return *p; }
  static void store(float* p, V v) { *p = v; }
  static V bcast(const float* p) { return *p; }
  static V fmadd(V a, V b, V c) { return std::fma(a, b, c); }
  static V mul(V a, V b) { return a * b; }
  static V max(V a, V b) { return a > b ? a : b; }
  static float hmax(V v) { return v; }
  static V set1(float f) { return f; }
  static V add(V a, V b) { return a + b; }
  static V sub(V a, V b) { return a - b; }
  static float hsum(V v) { return v; }
  static float exp1(float x) { return std::exp(x); }
  static V exp(V x) { return std::exp(x); }
  static V load_row(DType type, const std::byte* p) { return gemm_impl::weight_value(p, type, 0); }
  static void transpose(V (&)[1]) {}
  static void round_f16(const float* x, float* out) { *out = f16_to_f32(f32_to_f16(*x)); }
  static void round_bf16(const float* x, float* out) { *out = bf16_to_f32(f32_to_bf16(*x)); }
};

}  // namespace

GemmKernels gemm_kernels_scalar() { return gemm_impl::kernels<ScalarPolicy>(); }

}  // namespace navee::kernels
