#pragma once
// Shared by the matmul tests: random weights of every supported type (the ISAs to compare and the ISA
// guard: support/isa_guard.hpp).

#include <navee/core/dtype.hpp>
#include <navee/core/quant.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/kernels/matmul.hpp>

#include "support/isa_guard.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace navee::test {

inline const std::vector<DType>& all_weight_types() {
  static const std::vector<DType> types = {DType::F32,  DType::F16,  DType::BF16, DType::Q8_0, DType::Q4_0,
                                           DType::Q4_1, DType::Q5_0, DType::Q5_1, DType::Q2_K, DType::Q3_K,
                                           DType::Q4_K, DType::Q5_K, DType::Q6_K};
  return types;
}

// Normally distributed (mean 0, standard deviation `scale`): activations and weights to quantize.
inline std::vector<float> random_normal_floats(size_t n, uint32_t seed, float scale = 1.0f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> dist(0.0f, scale);
  std::vector<float> v(n);
  for (auto& x : v) x = dist(rng);
  return v;
}

// Offsets of the half-precision scale fields inside one block, per type (quant_blocks.hpp layouts).
inline std::vector<size_t> half_fields(DType type) {
  switch (type) {
    case DType::Q4_0: case DType::Q5_0: case DType::Q8_0: return {0};
    case DType::Q4_1: case DType::Q5_1: case DType::Q4_K: case DType::Q5_K: return {0, 2};
    case DType::Q2_K: return {80, 82};
    case DType::Q3_K: return {108};
    case DType::Q6_K: return {208};
    default: return {};
  }
}

// rows x cols weights: quantized from random floats where navee has a quantizer, otherwise random
// bytes with sane half scales (every bit pattern of the quant fields is a valid block).
inline std::vector<std::byte> random_weights(DType type, int64_t rows, int64_t cols, uint32_t seed) {
  const size_t row_bytes = dtype_row_bytes(type, cols);
  std::vector<std::byte> data(row_bytes * static_cast<size_t>(rows));
  const auto f = random_normal_floats(static_cast<size_t>(rows * cols), seed);
  bool quantized = has_quantizer(type);
  for (int64_t r = 0; r < rows && quantized; ++r) {
    quantized = quantize_row(type, f.data() + r * cols, data.data() + static_cast<size_t>(r) * row_bytes, cols);
  }
  if (quantized) return data;
  std::mt19937 rng(seed);
  for (auto& b : data) b = static_cast<std::byte>(rng() & 0xFF);
  const auto& info = dtype_info(type);
  const auto fields = half_fields(type);
  std::uniform_real_distribution<float> scale(0.001f, 0.05f);
  for (size_t blk = 0; blk < data.size() / info.block_bytes; ++blk) {
    for (size_t off : fields) {
      const uint16_t h = f32_to_f16(scale(rng));
      std::memcpy(data.data() + blk * info.block_bytes + off, &h, 2);
    }
  }
  return data;
}

}  // namespace navee::test
