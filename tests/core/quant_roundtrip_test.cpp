// Every quantizer against its own format: quantize random rows (odd block counts), dequantize, and check
// the error against what the format can represent; plus the formats' invariants and refusals.

#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>

#include "core/quant_blocks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace navee {
namespace {

std::vector<float> random_row(int64_t n, uint32_t seed, float offset = 0.0f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> v(static_cast<size_t>(n));
  for (auto& x : v) x = normal(rng) + offset;
  return v;
}

std::vector<float> round_trip(DType type, const std::vector<float>& x) {
  const auto n = static_cast<int64_t>(x.size());
  std::vector<unsigned char> q(dtype_row_bytes(type, n));
  EXPECT_TRUE(quantize_row(type, x.data(), q.data(), n));
  std::vector<float> y(x.size());
  dequantize_row(type, q.data(), y.data(), n);
  return y;
}

double relative_rms_error(const std::vector<float>& x, const std::vector<float>& y) {
  double err = 0;
  double ref = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    err += (double{x[i]} - y[i]) * (double{x[i]} - y[i]);
    ref += double{x[i]} * x[i];
  }
  return std::sqrt(err / ref);
}

struct BlockStats {
  float amax = 0;
  float min = 0;
  float max = 0;
};

BlockStats stats(const float* x, int n) {
  BlockStats s{0, x[0], x[0]};
  for (int i = 0; i < n; ++i) {
    s.amax = std::max(s.amax, std::fabs(x[i]));
    s.min = std::min(s.min, x[i]);
    s.max = std::max(s.max, x[i]);
  }
  return s;
}

// Per-element bound for the 32-element formats, from their step size d (and, for the asymmetric ones, the
// f16 rounding of the stored min). Symmetric 4/5-bit formats can clip their largest positive value to one
// full step.
float legacy_bound(DType type, const BlockStats& s) {
  const float f16_rel = 1.0f / 1024;
  switch (type) {
    case DType::Q8_0:
    case DType::Q8_1: return s.amax / 127 * 0.6f;
    case DType::Q4_0: return s.amax / 8 * 1.1f;
    case DType::Q5_0: return s.amax / 16 * 1.1f;
    case DType::Q4_1: return (s.max - s.min) / 15 * 0.6f + std::fabs(s.min) * f16_rel;
    case DType::Q5_1: return (s.max - s.min) / 31 * 0.6f + std::fabs(s.min) * f16_rel;
    default: return 0;
  }
}

class LegacyRoundTrip : public ::testing::TestWithParam<DType> {};

TEST_P(LegacyRoundTrip, ErrorStaysWithinHalfAStep) {
  const DType type = GetParam();
  for (const int64_t blocks : {1, 7, 33}) {
    for (const float offset : {0.0f, 2.5f, -4.0f}) {
      const auto x = random_row(blocks * 32, static_cast<uint32_t>(blocks * 131 + 7), offset);
      const auto y = round_trip(type, x);
      for (int64_t b = 0; b < blocks; ++b) {
        const float* xb = x.data() + b * 32;
        const float* yb = y.data() + b * 32;
        const float bound = legacy_bound(type, stats(xb, 32));
        for (int i = 0; i < 32; ++i) {
          ASSERT_LE(std::fabs(xb[i] - yb[i]), bound)
              << dtype_name(type) << " block " << b << " element " << i << " offset " << offset;
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, LegacyRoundTrip,
                         ::testing::Values(DType::Q8_0, DType::Q8_1, DType::Q4_0, DType::Q4_1, DType::Q5_0,
                                           DType::Q5_1),
                         [](const auto& info) { return std::string(dtype_name(info.param)); });

struct KCase {
  DType type;
  double max_relative_rms;  // what the format reaches on Gaussian data (measured), with ~15% margin
};

class KQuantRoundTrip : public ::testing::TestWithParam<KCase> {};

TEST_P(KQuantRoundTrip, RelativeRmsErrorMatchesTheBitWidth) {
  const KCase c = GetParam();
  for (const int64_t blocks : {1, 3, 5}) {
    for (const float offset : {0.0f, 1.5f}) {
      const auto x = random_row(blocks * 256, static_cast<uint32_t>(blocks * 17 + 3), offset);
      const auto y = round_trip(c.type, x);
      const double rel = relative_rms_error(x, y);
      EXPECT_LE(rel, c.max_relative_rms)
          << dtype_name(c.type) << " blocks " << blocks << " offset " << offset;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, KQuantRoundTrip,
                         ::testing::Values(KCase{DType::Q2_K, 0.33}, KCase{DType::Q3_K, 0.18},
                                           KCase{DType::Q4_K, 0.08}, KCase{DType::Q5_K, 0.04},
                                           KCase{DType::Q6_K, 0.02}, KCase{DType::Q8_K, 0.008}),
                         [](const auto& info) { return std::string(dtype_name(info.param.type)); });

TEST(QuantRoundTrip, Q8KErrorIsHalfAStepAndBsumsAreGroupSums) {
  const auto x = random_row(3 * 256, 99);
  std::vector<blocks::block_q8_K> q(3);
  ASSERT_TRUE(quantize_row(DType::Q8_K, x.data(), q.data(), 3 * 256));
  std::vector<float> y(x.size());
  dequantize_row(DType::Q8_K, q.data(), y.data(), 3 * 256);
  for (int b = 0; b < 3; ++b) {
    const float amax = stats(x.data() + b * 256, 256).amax;
    for (int i = 0; i < 256; ++i) {
      ASSERT_LE(std::fabs(x[b * 256 + i] - y[b * 256 + i]), amax / 127 * 0.501f);
    }
    for (int g = 0; g < 16; ++g) {
      int sum = 0;
      for (int i = 0; i < 16; ++i) sum += q[b].qs[g * 16 + i];
      EXPECT_EQ(q[b].bsums[g], sum) << "block " << b << " group " << g;
    }
  }
}

TEST(QuantRoundTrip, Q81StoresScaledSum) {
  const auto x = random_row(64, 5, 0.7f);
  std::vector<blocks::block_q8_1> q(2);
  ASSERT_TRUE(quantize_row(DType::Q8_1, x.data(), q.data(), 64));
  for (int blk = 0; blk < 2; ++blk) {
    int sum = 0;
    for (int8_t v : q[blk].qs) sum += v;
    // s is formed from the unrounded scale amax / 127, like ggml's.
    const float d = stats(x.data() + blk * 32, 32).amax / 127;
    EXPECT_EQ(q[blk].s, f32_to_f16(static_cast<float>(sum) * d));
    EXPECT_EQ(q[blk].d, f32_to_f16(d));
  }
}

TEST(QuantRoundTrip, PlainFloatFormatsConvertElementwise) {
  auto x = random_row(37, 11);
  x[3] = 1e-8f;
  x[4] = 70000.0f;
  const auto y16 = round_trip(DType::F16, x);
  const auto ybf = round_trip(DType::BF16, x);
  const auto y32 = round_trip(DType::F32, x);
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(y16[i], f16_to_f32(f32_to_f16(x[i])));
    EXPECT_EQ(ybf[i], bf16_to_f32(f32_to_bf16(x[i])));
    EXPECT_EQ(std::memcmp(&y32[i], &x[i], sizeof(float)), 0);
  }
}

const DType kQuantizable[] = {DType::F32,  DType::F16,  DType::BF16, DType::Q8_0, DType::Q8_1,
                              DType::Q4_0, DType::Q4_1, DType::Q5_0, DType::Q5_1, DType::Q2_K,
                              DType::Q3_K, DType::Q4_K, DType::Q5_K, DType::Q6_K, DType::Q8_K};

TEST(QuantRoundTrip, ZeroRowsStayZeroAndQuantizingIsDeterministic) {
  for (const DType type : kQuantizable) {
    const int64_t n = 512;
    const std::vector<float> zeros(n, 0.0f);
    const auto y = round_trip(type, zeros);
    for (float v : y) ASSERT_EQ(v, 0.0f) << dtype_name(type);

    const auto x = random_row(n, 1234);
    std::vector<unsigned char> a(dtype_row_bytes(type, n), 0x00);
    std::vector<unsigned char> b(dtype_row_bytes(type, n), 0xff);  // no byte may be left unwritten
    ASSERT_TRUE(quantize_row(type, x.data(), a.data(), n));
    ASSERT_TRUE(quantize_row(type, x.data(), b.data(), n));
    EXPECT_EQ(a, b) << dtype_name(type);
  }
}

TEST(QuantRoundTrip, UnalignedBuffersWork) {
  for (const DType type : kQuantizable) {
    const int64_t n = 256;
    const auto x = random_row(n, 77);
    const size_t bytes = dtype_row_bytes(type, n);
    std::vector<unsigned char> aligned(bytes);
    std::vector<unsigned char> shifted(bytes + 1);
    ASSERT_TRUE(quantize_row(type, x.data(), aligned.data(), n));
    ASSERT_TRUE(quantize_row(type, x.data(), shifted.data() + 1, n));
    EXPECT_EQ(std::memcmp(aligned.data(), shifted.data() + 1, bytes), 0) << dtype_name(type);
    std::vector<float> ya(n), ys(n);
    dequantize_row(type, aligned.data(), ya.data(), n);
    dequantize_row(type, shifted.data() + 1, ys.data(), n);
    EXPECT_EQ(ya, ys) << dtype_name(type);
  }
}

TEST(QuantRoundTrip, NonFiniteInputsGiveBytesNotCrashes) {
  for (const DType type : kQuantizable) {
    auto x = random_row(256, 3);
    x[1] = std::numeric_limits<float>::infinity();
    x[40] = std::numeric_limits<float>::quiet_NaN();
    x[200] = -std::numeric_limits<float>::infinity();
    std::vector<unsigned char> q(dtype_row_bytes(type, 256));
    EXPECT_TRUE(quantize_row(type, x.data(), q.data(), 256)) << dtype_name(type);
  }
}

TEST(QuantRefusals, UnsupportedTypesAreNamed) {
  float out[256];
  const unsigned char zeros[512] = {};
  for (const uint32_t id : {16u, 20u, 23u, 24u, 26u, 28u, 34u, 39u}) {
    const auto type = static_cast<DType>(id);
    const std::string name(dtype_info(id)->name);
    try {
      dequantize_row(type, zeros, out, 256);
      ADD_FAILURE() << name << " dequantized";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    EXPECT_FALSE(has_quantizer(type)) << name;
    EXPECT_FALSE(quantize_row(type, out, out, 256)) << name;
  }
  EXPECT_THROW(dequantize_row(static_cast<DType>(4), zeros, out, 32), Error);
  EXPECT_THROW(dequantize_row(static_cast<DType>(777), zeros, out, 32), Error);
  for (const DType type : kQuantizable) EXPECT_TRUE(has_quantizer(type)) << dtype_name(type);
}

TEST(QuantRefusals, PartialBlocksAreRefused) {
  float values[300] = {};
  unsigned char bytes[600] = {};
  EXPECT_THROW(dequantize_row(DType::Q4_0, bytes, values, 31), Error);
  EXPECT_THROW(dequantize_row(DType::Q6_K, bytes, values, 255), Error);
  EXPECT_THROW(quantize_row(DType::Q8_0, values, bytes, 40), Error);
  EXPECT_THROW(quantize_row(DType::Q4_K, values, bytes, 300), Error);
  EXPECT_THROW(dequantize_row(DType::F32, bytes, values, -4), Error);
}

}  // namespace
}  // namespace navee
