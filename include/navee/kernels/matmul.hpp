#pragma once
// Matrix products against weights stored in any supported ggml type, without dequantizing the matrix.
//
// Activations are rounded per row to the type's companion format exactly as ggml's CPU backend does
// before an integer dot product (Q8_0 for Q4_0/Q4_1/Q5_0/Q5_1/Q8_0 — Q8_1 where ggml uses it —, Q8_K for
// the K-quants, f16 for F16 weights, bf16 for BF16), so results track llama.cpp's closely; F32 weights
// multiply in f32.

#include <navee/core/dtype.hpp>
#include <navee/core/thread_pool.hpp>

#include <cstddef>
#include <cstdint>
#include <span>

namespace navee {

// A 2-D weight as GGUF stores it: `rows` rows (ne[1]) of `cols` elements (ne[0]), each row
// dtype_row_bytes(type, cols) bytes, contiguous.
struct WeightMatrix {
  DType type = DType::F32;
  const std::byte* data = nullptr;
  int64_t rows = 0;
  int64_t cols = 0;
  size_t row_bytes() const { return dtype_row_bytes(type, cols); }
};

// out[t * out_stride + r] = sum_c W[r][c] * x[t * cols + c] for t < n_tokens, r < rows.
// Decode (n_tokens == 1) is a matrix-vector product; prefill is blocked over tokens and rows.
// Throws navee::Error for an unsupported weight type or cols not a multiple of its block size.
void matmul(const WeightMatrix& w, const float* x, int64_t n_tokens, float* out, int64_t out_stride,
            ThreadPool& pool);

// Only the listed rows: out[t * out_stride + i] = W[row_ids[i]] . x[t]. The lens over a task's label
// tokens uses this so that a 32000-row head costs as many rows as there are labels.
void matmul_rows(const WeightMatrix& w, std::span<const int32_t> row_ids, const float* x, int64_t n_tokens,
                 float* out, int64_t out_stride, ThreadPool& pool);

// Row r of W as f32 (embedding look-up: token_embd may be quantized).
void weight_row(const WeightMatrix& w, int64_t r, float* out);

}  // namespace navee
