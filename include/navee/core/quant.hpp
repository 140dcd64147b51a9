#pragma once
// Dequantization and quantization of one row in ggml's block formats (scalar reference: the format's
// specification in code). The matrix kernels in kernels/ multiply without dequantizing first.

#include <navee/core/dtype.hpp>

#include <cstdint>

namespace navee {

// dst[0..n) = values of the n elements at src. n must be a multiple of the type's block size.
// Supported: F32 F16 BF16 Q8_0 Q4_0 Q4_1 Q5_0 Q5_1 Q2_K Q3_K Q4_K Q5_K Q6_K Q8_K. Others throw navee::Error.
void dequantize_row(DType type, const void* src, float* dst, int64_t n);

// Writes dtype_row_bytes(type, n) bytes at dst. Deterministic; Q8_0 and Q4_0 reproduce ggml's reference
// quantizer byte for byte. Returns false when navee has no quantizer for the type.
bool quantize_row(DType type, const float* src, void* dst, int64_t n);
bool has_quantizer(DType type);

}  // namespace navee
