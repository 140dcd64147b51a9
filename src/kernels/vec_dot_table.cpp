// Picks the kernels for a weight type on the active ISA. Each wider ISA overrides only what it
// accelerates, so a type without a SIMD kernel silently keeps the narrower one.

#include "vec_dot.hpp"

namespace navee::kernels {

bool type_kernels(DType type, Isa isa, TypeKernels& out) {
  out = TypeKernels{};
  register_scalar_kernels(type, out);
  if (out.dot_tile == nullptr) return false;
#if defined(__x86_64__)
  if (isa == Isa::Avx2 || isa == Isa::Avx512) register_avx2_kernels(type, out);
  if (isa == Isa::Avx512) register_avx512_kernels(type, out);
#elif defined(__aarch64__)
  if (isa == Isa::Neon) register_neon_kernels(type, out);
#else
  (void)isa;
#endif
  return true;
}

}  // namespace navee::kernels
