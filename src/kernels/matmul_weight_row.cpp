// Row look-up (embeddings): dequantizes one row with the core reference. Kept apart from matmul.cpp so
// that linking matmul does not pull in the dequantizers.

#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>
#include <navee/kernels/matmul.hpp>

namespace navee {

void weight_row(const WeightMatrix& w, int64_t r, float* out) {
  const auto known = dtype_info(static_cast<uint32_t>(w.type));
  if (!known) fail("weight_row: weight type id {} is not a ggml type", static_cast<uint32_t>(w.type));
  const DTypeInfo& info = *known;
  if (!info.weight_supported || w.cols <= 0 || w.cols % info.block_elems != 0) {
    fail("weight_row: {} weight with {} cols cannot be dequantized (block size {})", info.name, w.cols,
         info.block_elems);
  }
  if (r < 0 || r >= w.rows) fail("weight_row: row {} outside the {} rows of the {} weight", r, w.rows, info.name);
  dequantize_row(w.type, w.data + static_cast<size_t>(r) * w.row_bytes(), out, w.cols);
}

}  // namespace navee
