// Public element-wise ops: pick the table for the active ISA on each call (force_isa() must take effect
// at once) and forward.

#include <navee/kernels/ops.hpp>

#include "kernels/ops_isa.hpp"

namespace navee {

namespace ops_detail {

OpsTable ops_for(Isa isa) {
  switch (isa) {
#if defined(__x86_64__)
    case Isa::Avx512: return avx512_ops();
    case Isa::Avx2: return avx2_ops();
#endif
#if defined(__aarch64__)
    case Isa::Neon: return neon_ops();
#endif
    default: return scalar_ops();
  }
}

}  // namespace ops_detail

void rms_norm(const float* x, const float* weight, int64_t n, float eps, float* out) {
  if (n <= 0) return;
  ops_detail::ops_for(active_isa()).rms_norm(x, weight, n, eps, out);
}

void softmax(float* x, int64_t n) {
  if (n <= 0) return;
  ops_detail::ops_for(active_isa()).softmax(x, n);
}

void swiglu(const float* gate, const float* up, int64_t n, float* out) {
  if (n <= 0) return;
  ops_detail::ops_for(active_isa()).swiglu(gate, up, n, out);
}

void add(const float* a, const float* b, int64_t n, float* out) {
  if (n <= 0) return;
  ops_detail::ops_for(active_isa()).add(a, b, n, out);
}

}  // namespace navee
