#pragma once
// Weight and activation types, numbered as ggml numbers them (GGUF stores these ids).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace navee {

enum class DType : uint32_t {
  F32 = 0,
  F16 = 1,
  Q4_0 = 2,
  Q4_1 = 3,
  Q5_0 = 6,
  Q5_1 = 7,
  Q8_0 = 8,
  Q8_1 = 9,
  Q2_K = 10,
  Q3_K = 11,
  Q4_K = 12,
  Q5_K = 13,
  Q6_K = 14,
  Q8_K = 15,
  I8 = 24,
  I16 = 25,
  I32 = 26,
  I64 = 27,
  F64 = 28,
  BF16 = 30,
};

struct DTypeInfo {
  DType type;
  std::string_view name;  // ggml's spelling: "f32", "q4_K", ...
  int64_t block_elems;    // elements per block (1 for plain types)
  size_t block_bytes;     // bytes per block
  bool weight_supported;  // navee can dequantize and multiply it
};

// Known ggml type ids, including ones navee refuses (IQ*, TQ*, MXFP4: weight_supported = false).
// Returns nullopt for ids ggml never defined.
std::optional<DTypeInfo> dtype_info(uint32_t ggml_type_id);
const DTypeInfo& dtype_info(DType type);  // must be a defined enumerator
std::string_view dtype_name(DType type);
// Parses ggml's names case-insensitively ("q4_k", "Q8_0", "f16").
std::optional<DType> dtype_from_name(std::string_view name);

// Bytes for n elements; n must be a multiple of the block size (callers validate first).
size_t dtype_row_bytes(DType type, int64_t n);

// IEEE half and bfloat16 conversions, exact as ggml's reference (round to nearest even).
float f16_to_f32(uint16_t h);
uint16_t f32_to_f16(float f);
float bf16_to_f32(uint16_t h);
uint16_t f32_to_bf16(float f);

}  // namespace navee
