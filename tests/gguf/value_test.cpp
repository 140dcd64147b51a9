// Value conversions and the display form `navee info` prints.

#include <navee/gguf/value.hpp>

#include <gtest/gtest.h>

#include <limits>

namespace navee::gguf {
namespace {

TEST(GgufValue, IntegerConversionsRespectRange) {
  EXPECT_EQ(Value{uint8_t{7}}.as_int(), 7);
  EXPECT_EQ(Value{int16_t{-3}}.as_int(), -3);
  EXPECT_EQ(Value{true}.as_int(), 1);
  EXPECT_EQ(Value{uint64_t{1} << 63}.as_int(), std::nullopt);
  EXPECT_EQ(Value{uint64_t{42}}.as_int(), 42);
  EXPECT_EQ(Value{1.0f}.as_int(), std::nullopt);
  EXPECT_EQ(Value{std::string("3")}.as_int(), std::nullopt);
  EXPECT_TRUE(Value{int64_t{1}}.is_integer());
  EXPECT_FALSE(Value{true}.is_integer());
  EXPECT_FALSE(Value{0.5}.is_integer());
}

TEST(GgufValue, FloatBoolStringArrayAccessors) {
  EXPECT_EQ(Value{0.5f}.as_float(), 0.5);
  EXPECT_EQ(Value{int32_t{-2}}.as_float(), -2.0);
  EXPECT_EQ(Value{true}.as_float(), std::nullopt);
  EXPECT_TRUE(Value{2.0}.is_float());
  EXPECT_FALSE(Value{uint32_t{2}}.is_float());
  EXPECT_EQ(Value{false}.as_bool(), false);
  EXPECT_EQ(Value{uint8_t{1}}.as_bool(), std::nullopt);
  EXPECT_EQ(*Value{std::string("s")}.as_string(), "s");
  EXPECT_EQ(Value{uint8_t{1}}.as_string(), nullptr);
  EXPECT_NE(Value{Array{}}.as_array(), nullptr);
  EXPECT_EQ(Value{Array{}}.type(), ValueType::ARRAY);
  EXPECT_EQ(value_type_name(ValueType::FLOAT64), "f64");
}

TEST(GgufValue, DisplayOfScalarsAndStrings) {
  EXPECT_EQ(Value{uint8_t{65}}.to_display(), "65");
  EXPECT_EQ(Value{int8_t{-1}}.to_display(), "-1");
  EXPECT_EQ(Value{true}.to_display(), "true");
  EXPECT_EQ(Value{1e-05f}.to_display(), "1e-05");
  EXPECT_EQ(Value{std::string("a\"b\n")}.to_display(), "\"a\\\"b\\n\"");
  const std::string longer(500, 'x');
  const std::string shown = Value{longer}.to_display();
  EXPECT_LT(shown.size(), 200u);
  EXPECT_NE(shown.find("(500 bytes)"), std::string::npos);
}

TEST(GgufValue, DisplayOfArraysIsTruncated) {
  Array a{ValueType::INT32, {}};
  for (int32_t i = 0; i < 20; ++i) a.items.push_back(Value{i});
  EXPECT_EQ(Value{a}.to_display(3), "[20 items: 0, 1, 2, ...]");
  const Value one_string{Array{ValueType::STRING, {Value{std::string("<s>")}}}};
  EXPECT_EQ(one_string.to_display(), "[1 item: \"<s>\"]");
  const Value empty{Array{ValueType::FLOAT32, {}}};
  EXPECT_EQ(empty.to_display(), "[0 items of f32]");
  Array nested{ValueType::ARRAY, {Value{Array{ValueType::UINT8, {Value{uint8_t{3}}}}}}};
  EXPECT_EQ(Value{nested}.to_display(), "[1 item: [1 item: 3]]");
}

}  // namespace
}  // namespace navee::gguf
