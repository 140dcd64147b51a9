// f16 and bf16 conversions against their definition: exact widening, round to nearest even when
// narrowing (subnormals, overflow and ties included), quiet NaN.

#include <navee/core/dtype.hpp>

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace navee {
namespace {

uint32_t bits(float f) { return std::bit_cast<uint32_t>(f); }
float from_bits(uint32_t b) { return std::bit_cast<float>(b); }
bool is_f16_nan(uint16_t h) { return (h & 0x7c00u) == 0x7c00u && (h & 0x3ffu) != 0; }

TEST(Float16, KnownEncodings) {
  EXPECT_EQ(f16_to_f32(0x3c00), 1.0f);
  EXPECT_EQ(f16_to_f32(0xc000), -2.0f);
  EXPECT_EQ(f16_to_f32(0x7bff), 65504.0f);
  EXPECT_EQ(f16_to_f32(0x0001), std::ldexp(1.0f, -24));
  EXPECT_EQ(f16_to_f32(0x03ff), std::ldexp(1023.0f, -24));
  EXPECT_EQ(f16_to_f32(0x0400), std::ldexp(1.0f, -14));
  EXPECT_EQ(bits(f16_to_f32(0x8000)), 0x80000000u);
  EXPECT_EQ(f16_to_f32(0x7c00), std::numeric_limits<float>::infinity());
  EXPECT_EQ(f16_to_f32(0xfc00), -std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(f16_to_f32(0x7e00)));
  EXPECT_TRUE(std::isnan(f16_to_f32(0x7c01)));  // signalling in, quiet out
  EXPECT_NE(bits(f16_to_f32(0x7c01)) & 0x00400000u, 0u);
  EXPECT_EQ(f32_to_f16(1.0f), 0x3c00);
  EXPECT_EQ(f32_to_f16(-0.0f), 0x8000);
  EXPECT_EQ(f32_to_f16(0.1f), 0x2e66);
}

TEST(Float16, EveryHalfRoundTripsExactly) {
  for (uint32_t h = 0; h <= 0xffff; ++h) {
    const auto half = static_cast<uint16_t>(h);
    const float f = f16_to_f32(half);
    if (is_f16_nan(half)) {
      EXPECT_TRUE(std::isnan(f)) << std::hex << h;
      EXPECT_TRUE(is_f16_nan(f32_to_f16(f))) << std::hex << h;
      EXPECT_EQ(f32_to_f16(f) & 0x8000u, half & 0x8000u) << std::hex << h;
    } else {
      ASSERT_EQ(f32_to_f16(f), half) << std::hex << h;
    }
  }
}

// Between two neighbouring halves: the exact midpoint goes to the even one, anything nearer to a side
// goes to that side. Covers subnormals, the subnormal/normal border and every binade.
TEST(Float16, RoundsToNearestEvenEverywhere) {
  for (uint32_t h = 0; h < 0x7bff; ++h) {
    for (uint32_t sign : {0u, 0x8000u}) {
      const auto lo = static_cast<uint16_t>(h | sign);
      const auto hi = static_cast<uint16_t>((h + 1) | sign);
      const float a = f16_to_f32(lo);
      const float b = f16_to_f32(hi);
      const float mid = (a + b) / 2;  // exact: halves have 11 significant bits, floats 24
      const uint16_t even = (h & 1u) == 0 ? lo : hi;
      ASSERT_EQ(f32_to_f16(mid), even) << std::hex << h;
      ASSERT_EQ(f32_to_f16(std::nextafter(mid, a)), lo) << std::hex << h;
      ASSERT_EQ(f32_to_f16(std::nextafter(mid, b)), hi) << std::hex << h;
    }
  }
}

TEST(Float16, SubnormalsOverflowAndNan) {
  const float tiny = std::ldexp(1.0f, -25);  // half of the smallest subnormal: a tie, goes to zero
  EXPECT_EQ(f32_to_f16(tiny), 0x0000);
  EXPECT_EQ(f32_to_f16(-tiny), 0x8000);
  EXPECT_EQ(f32_to_f16(std::nextafter(tiny, 1.0f)), 0x0001);
  EXPECT_EQ(f32_to_f16(3 * tiny), 0x0002);  // 1.5 units: tie to even
  EXPECT_EQ(f32_to_f16(std::ldexp(1.0f, -130)), 0x0000);  // float subnormal
  EXPECT_EQ(f32_to_f16(std::ldexp(1023.5f, -24)), 0x0400);  // rounds up into the normals
  EXPECT_EQ(f32_to_f16(65519.996f), 0x7bff);
  EXPECT_EQ(f32_to_f16(65520.0f), 0x7c00);  // tie between 65504 (odd) and 65536: infinity
  EXPECT_EQ(f32_to_f16(1e10f), 0x7c00);
  EXPECT_EQ(f32_to_f16(-1e10f), 0xfc00);
  EXPECT_EQ(f32_to_f16(std::numeric_limits<float>::infinity()), 0x7c00);
  EXPECT_EQ(f32_to_f16(-std::numeric_limits<float>::infinity()), 0xfc00);
  EXPECT_EQ(f32_to_f16(std::numeric_limits<float>::quiet_NaN()), 0x7e00);
  EXPECT_EQ(f32_to_f16(from_bits(0x7f800001u)), 0x7e00);  // signalling NaN comes out quiet
  EXPECT_EQ(f32_to_f16(from_bits(0xffc00000u)), 0xfe00);
}

TEST(BFloat16, WidensExactlyAndRoundTrips) {
  for (uint32_t h = 0; h <= 0xffff; ++h) {
    const auto half = static_cast<uint16_t>(h);
    const float f = bf16_to_f32(half);
    ASSERT_EQ(bits(f), h << 16);
    const bool nan = (h & 0x7f80u) == 0x7f80u && (h & 0x7fu) != 0;
    if (nan) {
      ASSERT_EQ(f32_to_bf16(f), half | 0x40u) << std::hex << h;  // made quiet, payload kept
    } else {
      ASSERT_EQ(f32_to_bf16(f), half) << std::hex << h;
    }
  }
}

TEST(BFloat16, RoundsToNearestEven) {
  EXPECT_EQ(f32_to_bf16(from_bits(0x3f808000u)), 0x3f80);  // tie, even below
  EXPECT_EQ(f32_to_bf16(from_bits(0x3f818000u)), 0x3f82);  // tie, even above
  EXPECT_EQ(f32_to_bf16(from_bits(0x3f808001u)), 0x3f81);
  EXPECT_EQ(f32_to_bf16(from_bits(0x3f807fffu)), 0x3f80);
  EXPECT_EQ(f32_to_bf16(from_bits(0x00018000u)), 0x0002);  // subnormals are rounded, not flushed
  EXPECT_EQ(f32_to_bf16(from_bits(0x7f7fffffu)), 0x7f80);  // largest float rounds to infinity
  EXPECT_EQ(f32_to_bf16(-std::numeric_limits<float>::infinity()), 0xff80);
  EXPECT_EQ(f32_to_bf16(from_bits(0x7f800001u)), 0x7fc0);  // signalling NaN: quiet bit forced
  EXPECT_EQ(f32_to_bf16(from_bits(0xffc00000u)), 0xffc0);
}

}  // namespace
}  // namespace navee
