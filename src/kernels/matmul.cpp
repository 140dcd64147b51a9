// Matrix products against quantized weights: activations are rounded once per token row into the weight
// type's vec_dot format, then rows of W are split over the thread pool. Prefill hands a tile of rows and
// up to kTileTokens tokens to the kernel, which unpacks each weight block once for all of them; the
// weight tile is read from memory once per kTileTokens tokens.

#include <navee/core/error.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/kernels/matmul.hpp>

#include "gemm_q8.hpp"
#include "vec_dot.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace navee {

namespace {

using kernels::TypeKernels;

// Tokens per kernel call: the kernel unpacks each weight row once per call, and this many activation rows
// (64 x 2048 columns of Q8_K: 150 KiB) still fit in L2 next to the weights.
constexpr int64_t kTileTokens = 64;
// Rows per tile in prefill: small enough that a tile of the widest rows (Q8_0/F16 x 5632) stays in L2.
constexpr int64_t kTileRows = 16;
// Fewest rows per thread: below this the hand-off costs more than the work.
constexpr int64_t kRowGrain = 16;
// Fewest tokens for the interleaved GEMM (gemm_q8.hpp): its conversion of each row group is paid once
// per call, so it wins from a few token columns on; decode keeps the streaming vec_dot kernels.
constexpr int64_t kGemmMinTokens = 8;

TypeKernels checked_kernels(const WeightMatrix& w, const char* what) {
  const auto known = dtype_info(static_cast<uint32_t>(w.type));
  if (!known) fail("{}: weight type id {} is not a ggml type (cols {})", what, static_cast<uint32_t>(w.type), w.cols);
  const DTypeInfo& info = *known;
  TypeKernels k;
  if (!info.weight_supported || !kernels::type_kernels(w.type, active_isa(), k)) {
    fail("{}: weight type {} is not supported (cols {})", what, info.name, w.cols);
  }
  if (w.rows < 0 || w.cols <= 0 || w.cols % info.block_elems != 0) {
    fail("{}: {} weight with {} cols x {} rows: cols must be a positive multiple of the block size {}", what,
         info.name, w.cols, w.rows, info.block_elems);
  }
  if (w.data == nullptr && w.rows > 0) fail("{}: {} weight ({} x {}) has no data", what, info.name, w.rows, w.cols);
  return k;
}

// Activation rows for all tokens in the kernel's format, quantized in parallel.
struct QuantizedActivations {
  std::vector<std::byte> bytes;
  size_t row_bytes = 0;

  QuantizedActivations(const TypeKernels& k, const float* x, int64_t cols, int64_t n_tokens, ThreadPool& pool)
      : bytes(dtype_row_bytes(k.act_type, cols) * static_cast<size_t>(n_tokens)),
        row_bytes(dtype_row_bytes(k.act_type, cols)) {
    pool.parallel_for(n_tokens, 1, [&](int64_t begin, int64_t end) {
      for (int64_t t = begin; t < end; ++t) k.act_quant(x + t * cols, bytes.data() + static_cast<size_t>(t) * row_bytes, cols);
    });
  }
  const std::byte* row(int64_t t) const { return bytes.data() + static_cast<size_t>(t) * row_bytes; }
};

void check_output(const char* what, const float* x, const float* out, int64_t n_tokens, int64_t out_stride,
                  int64_t width) {
  if (n_tokens < 0) fail("{}: n_tokens {} is negative", what, n_tokens);
  if (n_tokens > 0 && (x == nullptr || out == nullptr)) fail("{}: null input or output", what);
  if (n_tokens > 1 && out_stride < width) fail("{}: out_stride {} is less than {} outputs per token", what, out_stride, width);
}

// The interleaved GEMM (gemm_q8.hpp) where the type, the ISA and the token count call for it: rows
// `ids` of w (all rows when ids is null), outputs at out + t * out_stride + i. Threads take whole row
// groups; each packs a group into its own buffer and runs every token over it. False: not taken.
bool run_gemm(const WeightMatrix& w, const TypeKernels& k, const QuantizedActivations& act, int64_t n_tokens,
              const int32_t* ids, int64_t n_out, float* out, int64_t out_stride, ThreadPool& pool) {
  kernels::Q8Gemm gemm;
  if (n_tokens < kGemmMinTokens || n_tokens > INT32_MAX ||
      !kernels::q8_gemm(w.type, kernels::gemm_path(active_isa()), gemm) || gemm.act_type != k.act_type) {
    return false;
  }
  const size_t w_stride = w.row_bytes();
  const int64_t n_groups = (n_out + gemm.rows - 1) / gemm.rows;
  const size_t packed_bytes = gemm.packed_bytes(w.cols);
  pool.parallel_for(n_groups, 1, [&](int64_t group_begin, int64_t group_end) {
    std::vector<std::byte> packed(packed_bytes);
    std::vector<const std::byte*> rows(static_cast<size_t>(gemm.rows));
    for (int64_t grp = group_begin; grp < group_end; ++grp) {
      const int64_t i0 = grp * gemm.rows;
      const int n_rows = static_cast<int>(std::min<int64_t>(gemm.rows, n_out - i0));
      for (int i = 0; i < n_rows; ++i) {
        const int64_t r = ids != nullptr ? ids[i0 + i] : i0 + i;
        rows[static_cast<size_t>(i)] = w.data + static_cast<size_t>(r) * w_stride;
      }
      gemm.pack(w.cols, rows.data(), n_rows, packed.data());
      gemm.run(w.cols, packed.data(), n_rows, act.row(0), act.row_bytes, static_cast<int>(n_tokens), out + i0,
               out_stride);
    }
  });
  return true;
}

}  // namespace

void matmul(const WeightMatrix& w, const float* x, int64_t n_tokens, float* out, int64_t out_stride,
            ThreadPool& pool) {
  const TypeKernels k = checked_kernels(w, "matmul");
  check_output("matmul", x, out, n_tokens, out_stride, w.rows);
  if (n_tokens == 0 || w.rows == 0) return;
  const QuantizedActivations act(k, x, w.cols, n_tokens, pool);
  const size_t w_stride = w.row_bytes();

  if (run_gemm(w, k, act, n_tokens, nullptr, w.rows, out, out_stride, pool)) return;

  pool.parallel_for_balanced(w.rows, kRowGrain, [&](int64_t row_begin, int64_t row_end) {
    for (int64_t r0 = row_begin; r0 < row_end; r0 += kTileRows) {
      const int n_rows = static_cast<int>(std::min(kTileRows, row_end - r0));
      const std::byte* w_tile = w.data + static_cast<size_t>(r0) * w_stride;
      for (int64_t t0 = 0; t0 < n_tokens; t0 += kTileTokens) {
        const int n_tok = static_cast<int>(std::min(kTileTokens, n_tokens - t0));
        k.dot_tile(w.cols, w_tile, w_stride, n_rows, act.row(t0), act.row_bytes, n_tok, out + t0 * out_stride + r0,
                   out_stride);
      }
    }
  });
}

void matmul_rows(const WeightMatrix& w, std::span<const int32_t> row_ids, const float* x, int64_t n_tokens,
                 float* out, int64_t out_stride, ThreadPool& pool) {
  const TypeKernels k = checked_kernels(w, "matmul_rows");
  const auto n_ids = static_cast<int64_t>(row_ids.size());
  check_output("matmul_rows", x, out, n_tokens, out_stride, n_ids);
  for (const int32_t id : row_ids) {
    if (id < 0 || id >= w.rows) fail("matmul_rows: row id {} outside the {} rows of the weight", id, w.rows);
  }
  if (n_tokens == 0 || n_ids == 0) return;
  const QuantizedActivations act(k, x, w.cols, n_tokens, pool);
  if (run_gemm(w, k, act, n_tokens, row_ids.data(), n_ids, out, out_stride, pool)) return;
  const size_t w_stride = w.row_bytes();

  pool.parallel_for(n_ids, 1, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const std::byte* w_row = w.data + static_cast<size_t>(row_ids[static_cast<size_t>(i)]) * w_stride;
      for (int64_t t0 = 0; t0 < n_tokens; t0 += kTileTokens) {
        const int n_tok = static_cast<int>(std::min(kTileTokens, n_tokens - t0));
        k.dot_tile(w.cols, w_row, w_stride, 1, act.row(t0), act.row_bytes, n_tok, out + t0 * out_stride + i, out_stride);
      }
    }
  });
}

}  // namespace navee
