// The activation formats the kernels quantize into must be ggml's reference formats byte for byte:
// the kernels' quantizers against the core reference quantizers (quantize_row).

#include <navee/core/quant.hpp>
#include <navee/kernels/cpu_features.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "kernels/act_quant.hpp"
#include "kernels/vec_dot.hpp"
#include "kernels/matmul_test_support.hpp"

namespace navee {
namespace {

void expect_same_bytes(DType type, kernels::ActQuantFn fn, int64_t n, uint32_t seed, float scale) {
  auto x = test::random_normal_floats(static_cast<size_t>(n), seed, scale);
  x[3] = 0.0f;
  if (n >= 64) std::fill(x.begin() + 32, x.begin() + 64, 0.0f);  // an all-zero block
  const size_t bytes = dtype_row_bytes(type, n);
  std::vector<std::byte> want(bytes), got(bytes);
  ASSERT_TRUE(quantize_row(type, x.data(), want.data(), n)) << dtype_name(type);
  fn(x.data(), got.data(), n);
  EXPECT_EQ(std::memcmp(want.data(), got.data(), bytes), 0) << dtype_name(type) << " n " << n << " scale " << scale;
}

TEST(VecDotActQuant, MatchesReferenceQuantizers) {
  uint32_t seed = 11;
  for (float scale : {1.0f, 1e-3f, 300.0f}) {
    for (int64_t blocks : {1, 2, 5}) {
      expect_same_bytes(DType::Q8_0, kernels::act_quant_q8_0_scalar, 32 * blocks, seed++, scale);
      expect_same_bytes(DType::Q8_1, kernels::act_quant_q8_1_scalar, 32 * blocks, seed++, scale);
      expect_same_bytes(DType::Q8_K, kernels::act_quant_q8_K_scalar, 256 * blocks, seed++, scale);
      expect_same_bytes(DType::F16, kernels::act_quant_f16_scalar, 33 * blocks, seed++, scale);
      expect_same_bytes(DType::BF16, kernels::act_quant_bf16_scalar, 33 * blocks, seed++, scale);
    }
  }
}

#if defined(__x86_64__)
// The AVX2 quantizers give the reference bytes, also on the rounding ties each reproduces (std::round's
// half away from zero for Q8_0, nearest_int's half to even for Q8_K) and where the largest magnitude
// occurs with both signs (Q8_K keeps the first one's sign).
TEST(VecDotActQuant, Avx2QuantizersMatchTheReference) {
  if (!cpu_features().avx2 || !cpu_features().fma || !cpu_features().f16c) GTEST_SKIP() << "no AVX2 on this CPU";
  uint32_t seed = 71;
  for (float scale : {1.0f, 1e-3f, 300.0f}) {
    for (int64_t blocks : {1, 2, 5}) {
      expect_same_bytes(DType::Q8_0, kernels::act_quant_q8_0_avx2, 32 * blocks, seed++, scale);
      expect_same_bytes(DType::Q8_K, kernels::act_quant_q8_K_avx2, 256 * blocks, seed++, scale);
    }
  }
  std::vector<float> x(512);
  for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(static_cast<int>(i % 64) - 32) + 0.5f;
  x[7] = 127.0f;  // Q8_0: scale 1, so every x.5 is a tie
  x[32 + 9] = -127.0f;
  x[300] = 127.0f;  // Q8_K block 1: +127 first, -127 later
  x[400] = -127.0f;
  x[100] = -127.0f;  // Q8_K block 0: -127 first
  x[200] = 127.0f;
  for (DType type : {DType::Q8_0, DType::Q8_K}) {
    const size_t bytes = dtype_row_bytes(type, 512);
    std::vector<std::byte> want(bytes), got(bytes);
    ASSERT_TRUE(quantize_row(type, x.data(), want.data(), 512));
    (type == DType::Q8_0 ? kernels::act_quant_q8_0_avx2 : kernels::act_quant_q8_K_avx2)(x.data(), got.data(), 512);
    EXPECT_EQ(std::memcmp(want.data(), got.data(), bytes), 0) << dtype_name(type) << " ties";
  }
}
#endif

TEST(VecDotActQuant, RoundedFloatFormsEqualTheHalfFormats) {
  const auto x = test::random_normal_floats(999, 5, 10.0f);
  std::vector<float> as_f32(x.size());
  std::vector<uint16_t> h(x.size());
  kernels::act_quant_f16_as_f32(x.data(), as_f32.data(), 999);
  kernels::act_quant_f16_scalar(x.data(), h.data(), 999);
  for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(as_f32[i], f16_to_f32(h[i])) << i;
  kernels::act_quant_bf16_as_f32(x.data(), as_f32.data(), 999);
  kernels::act_quant_bf16_scalar(x.data(), h.data(), 999);
  for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(as_f32[i], bf16_to_f32(h[i])) << i;
}

}  // namespace
}  // namespace navee
