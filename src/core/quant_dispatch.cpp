// navee::dequantize_row / quantize_row: validate the row length against the format, then hand the row to
// the format's converter (core/quant_rows.hpp).

#include "core/quant_rows.hpp"

#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>

namespace navee {
namespace {

using DequantizeFn = void (*)(const void*, float*, int64_t);
using QuantizeFn = void (*)(const float*, void*, int64_t);

DequantizeFn dequantizer(DType type) {
  switch (type) {
    case DType::F32: return quant::dequantize_f32;
    case DType::F16: return quant::dequantize_f16;
    case DType::BF16: return quant::dequantize_bf16;
    case DType::Q4_0: return quant::dequantize_q4_0;
    case DType::Q4_1: return quant::dequantize_q4_1;
    case DType::Q5_0: return quant::dequantize_q5_0;
    case DType::Q5_1: return quant::dequantize_q5_1;
    case DType::Q8_0: return quant::dequantize_q8_0;
    case DType::Q8_1: return quant::dequantize_q8_1;
    case DType::Q2_K: return quant::dequantize_q2_k;
    case DType::Q3_K: return quant::dequantize_q3_k;
    case DType::Q4_K: return quant::dequantize_q4_k;
    case DType::Q5_K: return quant::dequantize_q5_k;
    case DType::Q6_K: return quant::dequantize_q6_k;
    case DType::Q8_K: return quant::dequantize_q8_k;
    default: return nullptr;
  }
}

QuantizeFn quantizer(DType type) {
  switch (type) {
    case DType::F32: return quant::quantize_f32;
    case DType::F16: return quant::quantize_f16;
    case DType::BF16: return quant::quantize_bf16;
    case DType::Q4_0: return quant::quantize_q4_0;
    case DType::Q4_1: return quant::quantize_q4_1;
    case DType::Q5_0: return quant::quantize_q5_0;
    case DType::Q5_1: return quant::quantize_q5_1;
    case DType::Q8_0: return quant::quantize_q8_0;
    case DType::Q8_1: return quant::quantize_q8_1;
    case DType::Q2_K: return quant::quantize_q2_k;
    case DType::Q3_K: return quant::quantize_q3_k;
    case DType::Q4_K: return quant::quantize_q4_k;
    case DType::Q5_K: return quant::quantize_q5_k;
    case DType::Q6_K: return quant::quantize_q6_k;
    case DType::Q8_K: return quant::quantize_q8_k;
    default: return nullptr;
  }
}

// A description of the type for messages, also for ids that are no enumerator.
std::string type_label(DType type) {
  const auto id = static_cast<uint32_t>(type);
  if (const auto info = dtype_info(id)) return fmt::format("{} (ggml type {})", info->name, id);
  return fmt::format("unknown ggml type {}", id);
}

void check_row_length(const char* what, DType type, int64_t n) {
  const auto info = dtype_info(static_cast<uint32_t>(type));
  if (n < 0 || n % info->block_elems != 0)
    fail("{}: row of {} elements is not a multiple of the {} block size {}", what, n, info->name,
         info->block_elems);
}

}  // namespace

void dequantize_row(DType type, const void* src, float* dst, int64_t n) {
  const DequantizeFn fn = dequantizer(type);
  if (fn == nullptr) fail("dequantize_row: navee cannot dequantize {}", type_label(type));
  check_row_length("dequantize_row", type, n);
  fn(src, dst, n);
}

bool quantize_row(DType type, const float* src, void* dst, int64_t n) {
  const QuantizeFn fn = quantizer(type);
  if (fn == nullptr) return false;
  check_row_length("quantize_row", type, n);
  fn(src, dst, n);
  return true;
}

bool has_quantizer(DType type) { return quantizer(type) != nullptr; }

}  // namespace navee
