#pragma once
// Prefill GEMM for the weight types whose 32-element blocks are int8 values times one scale once their
// quants are unpacked (Q8_0; Q4_0 after subtracting 8 from its nibbles), against Q8_0 activations.
//
// The weights are not repacked at load: matmul converts a group of R rows at a time into a thread-local
// row-interleaved buffer ("packed" below) and runs every token column over it, so the conversion costs
// one pass over the weights per call (amortized over all token columns), needs no resident memory beyond
// one group per thread, and touches only the blocks of the layers that run (an exit at K never reads
// later blocks). Decode (one column) keeps the streaming kernels of vec_dot.hpp.
//
// Packed layout of one group, per 32-element block b of the row (block_stride(R) bytes each):
//   qs:    8 groups g of R x 4 int8: byte (g, r, j) = w[r][32 b + 4 g + j]
//   d:     R f32 row scales
//   wsum:  R int32, 128 * sum_k w[r][32 b + k] (the offset term of the unsigned-activation VNNI kernel)
// Rows past the end of the matrix are zero (scale 0), so they add nothing and are not stored.
//
// The integer block sums are exact; per output the f32 sum runs over the blocks in order, as the scalar
// reference does (vec_dot_scalar.cpp), so results do not depend on the ISA path beyond fused rounding.

#include <navee/core/dtype.hpp>
#include <navee/kernels/cpu_features.hpp>

#include <cstddef>
#include <cstdint>

namespace navee::kernels {

// Which instruction set runs the integer dot products (chosen from cpu_features and the active ISA).
enum class GemmPath { None, Avx2, Avx512Bw, Avx512Vnni };

inline constexpr size_t q8_gemm_block_stride(int rows) { return static_cast<size_t>(rows) * (32 + 4 + 4); }
inline constexpr size_t q8_gemm_packed_bytes(int rows, int64_t n) {
  return q8_gemm_block_stride(rows) * static_cast<size_t>(n / 32);
}

struct Q8Gemm {
  int rows = 0;  // R: rows per packed group
  DType act_type = DType::Q8_0;  // the activation format run() reads (Q8_0, or Q8_K for Q4_K)
  size_t (*packed_bytes)(int64_t n) = nullptr;  // one packed group of rows of n elements
  // Packs n_rows <= R weight rows (row r at rows[r], n elements each) into `packed` (packed_bytes(n)).
  void (*pack)(int64_t n, const std::byte* const* rows, int n_rows, std::byte* packed) = nullptr;
  // out[t * out_stride + r] = row r . token t for r < n_rows, t < n_tok (token t at a + t * a_stride).
  void (*run)(int64_t n, const std::byte* packed, int n_rows, const std::byte* a, size_t a_stride, int n_tok,
              float* out, int64_t out_stride) = nullptr;
};

// The best path for `isa` on this CPU: Isa::Avx512 (which implies VNNI) -> Avx512Vnni; Isa::Avx2 ->
// Avx512Bw where the CPU has AVX-512 BW/VL (512-bit maddubs without VNNI), else Avx2; None elsewhere
// (NEON and scalar keep the vec_dot kernels). NAVEE_GEMM=avx2|avx512bw|vnni|off in the environment
// caps it (tests and benchmarks compare the paths).
GemmPath gemm_path(Isa isa);
void cap_gemm_path(GemmPath cap);  // replaces NAVEE_GEMM's cap (GemmPath::Avx512Vnni: no cap)
bool gemm_path_supported(GemmPath path);
const char* gemm_path_name(GemmPath path);

// The GEMM for weight `type` on `path`; false when there is none (the caller keeps the vec_dot kernels).
bool q8_gemm(DType type, GemmPath path, Q8Gemm& out);

// ---- Q4_K weights against Q8_K activations (the same scheme; 256-element superblocks).
// Packed superblock of a group of R rows (q4k_gemm_block_stride(R) bytes):
//   q:      8 sub-blocks s x 8 groups g of R x 4 uint8 (0..15): byte (s, g, r, j) = w[r][32 s + 4 g + j]
//   scale:  8 x R int32, the 6-bit sub-block scales
//   mins:   4 x R int32: int16 pair (min of sub-block 2p, min of 2p + 1) per row
//   d, dmin: R f32 each
inline constexpr size_t q4k_gemm_block_stride(int rows) { return static_cast<size_t>(rows) * (256 + 32 + 16 + 8); }
inline constexpr size_t q4k_gemm_packed_bytes(int rows, int64_t n) {
  return q4k_gemm_block_stride(rows) * static_cast<size_t>(n / 256);
}

// ---- Q6_K weights against Q8_K activations. Packed superblock (q6k_gemm_block_stride(R) bytes):
//   q:       8 sub-blocks s x 8 groups g of R x 4 uint8 (0..63, the stored value; the weight is q - 32)
//   scale:   16 x R int32: the int8 scale of elements 16 j .. 16 j + 15 in both int16 halves
//   offpair: 8 x R int32: int16 pair (scale 2p, scale 2p + 1) per row (the -32 offset term)
//   d:       R f32
inline constexpr size_t q6k_gemm_block_stride(int rows) { return static_cast<size_t>(rows) * (256 + 64 + 32 + 4); }
inline constexpr size_t q6k_gemm_packed_bytes(int rows, int64_t n) {
  return q6k_gemm_block_stride(rows) * static_cast<size_t>(n / 256);
}

// Per-path tables (defined only where the ISA's files are built).
bool q8_gemm_avx2(DType type, Q8Gemm& out);
bool q8_gemm_avx512bw(DType type, Q8Gemm& out);
bool q8_gemm_vnni(DType type, Q8Gemm& out);

}  // namespace navee::kernels
