// AVX2 + FMA dot products (vec_dot_x86.hpp). Types without an AVX2 kernel keep the scalar one:
// Q4_1, Q5_0, Q5_1, Q2_K, Q3_K, Q5_K.

#include "vec_dot_x86.hpp"

namespace navee::kernels {

void register_avx2_kernels(DType type, TypeKernels& out) { register_x86_common(type, out); }

}  // namespace navee::kernels
