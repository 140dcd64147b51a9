#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace navee {
namespace {

struct ExpectedType {
  uint32_t id;
  const char* name;
  int64_t block_elems;
  size_t block_bytes;
};

// ggml.c type_traits (blck_size, type_size), written out independently of the implementation's table.
constexpr ExpectedType kGgmlTypes[] = {
    {0, "f32", 1, 4},          {1, "f16", 1, 2},          {2, "q4_0", 32, 18},      {3, "q4_1", 32, 20},
    {6, "q5_0", 32, 22},       {7, "q5_1", 32, 24},       {8, "q8_0", 32, 34},      {9, "q8_1", 32, 36},
    {10, "q2_K", 256, 84},     {11, "q3_K", 256, 110},    {12, "q4_K", 256, 144},   {13, "q5_K", 256, 176},
    {14, "q6_K", 256, 210},    {15, "q8_K", 256, 292},    {16, "iq2_xxs", 256, 66}, {17, "iq2_xs", 256, 74},
    {18, "iq3_xxs", 256, 98},  {19, "iq1_s", 256, 50},    {20, "iq4_nl", 32, 18},   {21, "iq3_s", 256, 110},
    {22, "iq2_s", 256, 82},    {23, "iq4_xs", 256, 136},  {24, "i8", 1, 1},         {25, "i16", 1, 2},
    {26, "i32", 1, 4},         {27, "i64", 1, 8},         {28, "f64", 1, 8},        {29, "iq1_m", 256, 56},
    {30, "bf16", 1, 2},        {34, "tq1_0", 256, 54},    {35, "tq2_0", 256, 66},   {39, "mxfp4", 32, 17},
};

TEST(DType, DescribesEveryGgmlTypeWithItsBlockGeometry) {
  for (const auto& e : kGgmlTypes) {
    const auto info = dtype_info(e.id);
    ASSERT_TRUE(info.has_value()) << "ggml type " << e.id;
    EXPECT_EQ(static_cast<uint32_t>(info->type), e.id);
    EXPECT_EQ(info->name, e.name) << "ggml type " << e.id;
    EXPECT_EQ(info->block_elems, e.block_elems) << e.name;
    EXPECT_EQ(info->block_bytes, e.block_bytes) << e.name;
  }
}

TEST(DType, RefusesIdsGgmlRemovedOrNeverDefined) {
  for (uint32_t id : {4u, 5u, 31u, 32u, 33u, 36u, 37u, 38u, 40u, 41u, 255u, 0xffffffffu}) {
    EXPECT_FALSE(dtype_info(id).has_value()) << "id " << id;
  }
  EXPECT_THROW(dtype_info(static_cast<DType>(4)), Error);
  EXPECT_THROW(dtype_info(static_cast<DType>(1000)), Error);
  EXPECT_THROW(dtype_row_bytes(static_cast<DType>(33), 32), Error);
}

TEST(DType, WeightSupportIsExactlyTheDequantizableWeightFormats) {
  const std::set<uint32_t> supported = {0, 1, 30, 8, 2, 3, 6, 7, 10, 11, 12, 13, 14};
  for (const auto& e : kGgmlTypes) {
    EXPECT_EQ(dtype_info(e.id)->weight_supported, supported.count(e.id) == 1) << e.name;
  }
}

TEST(DType, NamesRoundTripCaseInsensitively) {
  for (const auto& e : kGgmlTypes) {
    const auto parsed = dtype_from_name(e.name);
    ASSERT_TRUE(parsed.has_value()) << e.name;
    EXPECT_EQ(static_cast<uint32_t>(*parsed), e.id);
  }
  EXPECT_EQ(dtype_from_name("Q4_k"), DType::Q4_K);
  EXPECT_EQ(dtype_from_name("Q8_0"), DType::Q8_0);
  EXPECT_EQ(dtype_from_name("BF16"), DType::BF16);
  EXPECT_EQ(dtype_name(DType::Q6_K), "q6_K");
  EXPECT_EQ(dtype_name(DType::F32), "f32");
  EXPECT_FALSE(dtype_from_name("q4_2").has_value());
  EXPECT_FALSE(dtype_from_name("").has_value());
  EXPECT_FALSE(dtype_from_name("q4_k_m").has_value());  // a mix, not a type
  EXPECT_FALSE(dtype_from_name("f32 ").has_value());
}

TEST(DType, RowBytesCountWholeBlocks) {
  EXPECT_EQ(dtype_row_bytes(DType::F32, 3), 12u);
  EXPECT_EQ(dtype_row_bytes(DType::F16, 5), 10u);
  EXPECT_EQ(dtype_row_bytes(DType::BF16, 0), 0u);
  EXPECT_EQ(dtype_row_bytes(DType::Q4_0, 256), 8u * 18u);
  EXPECT_EQ(dtype_row_bytes(DType::Q8_0, 96), 3u * 34u);
  EXPECT_EQ(dtype_row_bytes(DType::Q4_K, 768), 3u * 144u);
  EXPECT_EQ(dtype_row_bytes(DType::Q6_K, 256), 210u);
  EXPECT_EQ(dtype_row_bytes(DType::Q8_K, 512), 2u * 292u);
  EXPECT_EQ(dtype_row_bytes(static_cast<DType>(20), 64), 36u);  // iq4_nl: sized although not computed
}

TEST(DType, RowBytesRefusesPartialBlocks) {
  EXPECT_THROW(dtype_row_bytes(DType::Q4_0, 33), Error);
  EXPECT_THROW(dtype_row_bytes(DType::Q4_K, 128), Error);
  EXPECT_THROW(dtype_row_bytes(DType::F32, -1), Error);
  try {
    dtype_row_bytes(DType::Q6_K, 100);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("q6_K"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navee
