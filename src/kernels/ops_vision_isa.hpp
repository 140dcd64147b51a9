#pragma once
// Internal: the SIMD versions of ops_vision.hpp's activations (ops_vision.cpp picks them per call).

#include <cstdint>

namespace navee::kernels {

#if defined(__x86_64__)
void quick_gelu_avx2(const float* x, int64_t n, float* out);
void silu_avx2(const float* x, int64_t n, float* out);
#endif

}  // namespace navee::kernels
