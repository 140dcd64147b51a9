// widen_f16_rows: the portable loop and the dispatch (F16C comes with the AVX2 and AVX-512 paths).
#include "kernels/attention_kv.hpp"

#include <navee/kernels/cpu_features.hpp>

namespace navee::attention_detail {

void widen_f16_rows_portable(const uint16_t* src, int64_t src_stride, int64_t n_rows, int64_t dim, float* dst) {
  for (int64_t r = 0; r < n_rows; ++r)
    for (int64_t i = 0; i < dim; ++i) dst[r * dim + i] = half_to_float(src[r * src_stride + i]);
}

void widen_f16_rows(const uint16_t* src, int64_t src_stride, int64_t n_rows, int64_t dim, float* dst) {
#if defined(__x86_64__)
  if (active_isa() == Isa::Avx2 || active_isa() == Isa::Avx512) {
    widen_f16_rows_f16c(src, src_stride, n_rows, dim, dst);
    return;
  }
#endif
  widen_f16_rows_portable(src, src_stride, n_rows, dim, dst);
}

}  // namespace navee::attention_detail
