// AVX-512 build of the x86 kernels: the same code compiled with AVX-512 VL/VNNI, so the u8 x s8 sums use
// vpdpbusd and the compiler gets 32 vector registers. Types without a kernel here keep the scalar one.

// GCC 12 reports its own _mm512_undefined_* placeholders as maybe-uninitialized under -O3.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "vec_dot_x86.hpp"

namespace navee::kernels {

void register_avx512_kernels(DType type, TypeKernels& out) { register_x86_common(type, out); }

}  // namespace navee::kernels
