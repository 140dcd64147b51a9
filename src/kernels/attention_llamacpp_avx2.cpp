// attention_llamacpp's inner loops compiled with AVX2 + FMA code generation: std::fma becomes one
// instruction and the loops vectorize. The arithmetic is the portable text's, operation for operation
// (attention_llamacpp_rows.hpp), so both builds give the same bits.
#define NAVEE_ATTENTION_LLAMACPP_ROWS_BODY
#include "kernels/attention_llamacpp_rows.hpp"

namespace navee::attention_detail {

LlamaCppRows llamacpp_rows_avx2() { return {per_query_f16, tiled_f32, swiglu, f16_rows, round_f16_value}; }

}  // namespace navee::attention_detail
