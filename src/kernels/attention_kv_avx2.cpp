// widen_f16_rows with F16C (compiled with the AVX2 flags, which include -mf16c): 8 halves per vcvtph2ps.
#include "kernels/attention_kv.hpp"

#include <immintrin.h>

namespace navee::attention_detail {

void widen_f16_rows_f16c(const uint16_t* src, int64_t src_stride, int64_t n_rows, int64_t dim, float* dst) {
  for (int64_t r = 0; r < n_rows; ++r) {
    const uint16_t* s = src + r * src_stride;
    float* d = dst + r * dim;
    int64_t i = 0;
    for (; i + 8 <= dim; i += 8)
      _mm256_storeu_ps(d + i, _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i))));
    for (; i < dim; ++i) d[i] = half_to_float(s[i]);
  }
}

}  // namespace navee::attention_detail
