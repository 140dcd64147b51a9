// Causal GQA attention that rounds exactly where llama.cpp's CPU flash attention does
// (ggml-cpu ops.cpp, ggml_compute_forward_flash_attn_ext_f16 over an f16 KV cache), so that long
// sequences land on the reference's numbers rather than merely near them (docs/numerics.md).
//
// ggml picks one of two algorithms per ubatch (the decoder hands us one ubatch at a time):
//
// * Fewer than 64 queries (a prompt of a few tokens, decode): ..._f16_one_chunk, one query at a time.
//   q is rounded to f16; s = dot_f16(k_j, q) (ggml_vec_dot_f16: exact f16 products summed in double,
//   the AVX-512 build's path for head_dim < 64), then s *= scale; an online softmax over the positions
//   in order. The V accumulator is an f16 buffer: on a new maximum it is scaled by
//   ms = expf(M_old - M) and stored back as f16 (ggml_vec_scale_f16); every position adds v * vs with
//   one fused multiply-add in f32 and stores f16 again (ggml_vec_mad_f16); S = S*ms + vs (contracted to
//   an FMA as GCC builds ggml). At the end the buffer is read as f32 and multiplied by 1/S. Over ~2000
//   positions this f16 running sum is the largest rounding in the whole model.
//
// * 64 queries or more (image rows, long prompts): ..._tiled, all in f32. Positions come in tiles of
//   64 from position 0; a score is a fused multiply-add chain over the head dimension (simd_gemm) times
//   scale; the tile's maximum updates M, rescaling the accumulator and S by expf(M_old - M_new);
//   probabilities come from ggml_v_expf (a polynomial, not libm's expf) and are summed per 16 lanes as
//   _mm512_reduce_add_ps pairs them, the groups in double (ggml_vec_soft_max_f32); the accumulator takes
//   p * v as one FMA chain over the tile's positions (simd_gemm); the output is acc * (1/S).
//
// Both read the f16 KV cache the decoder keeps, as llama.cpp stores it.
// Queries are independent, so work items are (head, block of queries), handed out dynamically.
//
// The other llama.cpp-numerics kernels live here too, sharing the twice-compiled loops:
// swiglu_llamacpp (ggml_vec_swiglu_f32: x / (1 + ggml_v_expf(-x)) * up, not libm's expf) and
// matmul_f16_llamacpp (F16 weights in llamafile tinyBLAS's summation order).
#define NAVEE_ATTENTION_LLAMACPP_ROWS_BODY
#include "kernels/attention_llamacpp_rows.hpp"
#include "kernels/attention_work.hpp"

#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/kernels/matmul.hpp>

#include <atomic>
#include <vector>

namespace navee {

namespace attention_detail {

LlamaCppRows llamacpp_rows_portable() { return {per_query_f16, tiled_f32, swiglu, f16_rows, round_f16_value}; }

namespace {

LlamaCppRows rows_for_active_isa() {
#if defined(__x86_64__)
  if (active_isa() == Isa::Avx2 || active_isa() == Isa::Avx512) return llamacpp_rows_avx2();
#endif
  return llamacpp_rows_portable();
}

}  // namespace
}  // namespace attention_detail

void swiglu_llamacpp(const float* gate, const float* up, int64_t n, float* out) {
  attention_detail::rows_for_active_isa().swiglu(gate, up, n, out);
}

void matmul_f16_llamacpp(const WeightMatrix& w, const float* x, int64_t n_tokens, float* out, int64_t out_stride,
                         ThreadPool& pool) {
  if (w.type != DType::F16) fail("matmul_f16_llamacpp: weight type {} is not F16", dtype_name(w.type));
  if (w.cols <= 0 || w.cols % 16 != 0 || w.rows < 0)
    fail("matmul_f16_llamacpp: {} x {} F16 weight: cols must be a positive multiple of 16", w.rows, w.cols);
  if (n_tokens < 0) fail("matmul_f16_llamacpp: n_tokens {} is negative", n_tokens);
  if (n_tokens > 1 && out_stride < w.rows)
    fail("matmul_f16_llamacpp: out_stride {} is less than {} outputs per token", out_stride, w.rows);
  if (n_tokens == 0 || w.rows == 0) return;
  if (w.data == nullptr || x == nullptr || out == nullptr) fail("matmul_f16_llamacpp: null weight, input or output");
  // ggml rounds the activations to the weight's vec_dot type (F16) before the product.
  std::vector<float> x16(static_cast<size_t>(n_tokens * w.cols));
  const attention_detail::LlamaCppRows rows = attention_detail::rows_for_active_isa();
  for (size_t i = 0; i < x16.size(); ++i) x16[i] = rows.round_f16(x[i]);
  const auto* weights = reinterpret_cast<const uint16_t*>(w.data);
  pool.parallel_for(w.rows, 16, [&](int64_t r0, int64_t r1) {
    std::vector<float> scratch(static_cast<size_t>(w.cols));
    rows.f16_rows(weights, w.cols, r0, r1, x16.data(), n_tokens, out, out_stride, scratch.data());
  });
}

void attention_llamacpp(const float* q, const float* k, const float* v, float* out, const AttentionShape& s,
                        ThreadPool& pool) {
  attention_detail::check_attention_shape(s);
  const auto n_kv_floats = static_cast<size_t>(s.n_kv) * static_cast<size_t>(s.n_kv_heads) * static_cast<size_t>(s.head_dim);
  std::vector<uint16_t> k16(n_kv_floats), v16(n_kv_floats);
  for (size_t i = 0; i < n_kv_floats; ++i) {
    k16[i] = f32_to_f16(k[i]);
    v16[i] = f32_to_f16(v[i]);
  }
  attention_llamacpp(q, k16.data(), v16.data(), out, s, pool);
}

void attention_llamacpp(const float* q, const uint16_t* k, const uint16_t* v, float* out, const AttentionShape& s,
                        ThreadPool& pool) {
  using namespace attention_detail;
  check_attention_shape(s);
  if (s.head_dim > kMaxHeadDim)
    fail("attention (llama.cpp numerics): head_dim {} exceeds the supported {}", s.head_dim, kMaxHeadDim);
  if (s.n_q == 0) return;
  const LlamaCppRows rows = rows_for_active_isa();
  const auto kernel = s.n_q >= kTileQ ? rows.tiled_f32 : rows.per_query_f16;
  const AttentionLayout lay(s);
  for_each_head_block(s, kBlockQueries, pool, [&](int64_t h, int64_t q_begin, int64_t q_end, std::vector<float>&) {
      QueryBlock b;
      b.q = q + h * lay.head_dim;
      b.out = out + h * lay.head_dim;
      b.stride = lay.q_stride;
      b.i_begin = q_begin;
      b.i_end = q_end;
      b.pos0 = s.pos0;
      b.n_kv = s.n_kv;
      b.causal = s.causal;
      const KvHead head{k + (h / lay.group) * lay.head_dim, v + (h / lay.group) * lay.head_dim, lay.kv_stride,
                        s.head_dim, s.scale};
      kernel(b, head);
  });
}

}  // namespace navee
