#pragma once
// A GGUF metadata value: every type of the spec (v2/v3), arrays of any type including strings and
// nested arrays.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace navee::gguf {

enum class ValueType : uint32_t {
  UINT8 = 0,
  INT8 = 1,
  UINT16 = 2,
  INT16 = 3,
  UINT32 = 4,
  INT32 = 5,
  FLOAT32 = 6,
  BOOL = 7,
  STRING = 8,
  ARRAY = 9,
  UINT64 = 10,
  INT64 = 11,
  FLOAT64 = 12,
};
std::string_view value_type_name(ValueType t);

struct Value;

struct Array {
  ValueType element_type = ValueType::UINT8;
  std::vector<Value> items;
};

struct Value {
  using Storage = std::variant<uint8_t, int8_t, uint16_t, int16_t, uint32_t, int32_t, float, bool,
                               std::string, Array, uint64_t, int64_t, double>;
  Storage data;

  ValueType type() const;
  bool is_integer() const;
  bool is_float() const;  // FLOAT32 or FLOAT64
  // Conversions that succeed only when the value is of a compatible kind and fits.
  std::optional<int64_t> as_int() const;   // any integer type (uint64 above INT64_MAX: nullopt) or bool
  std::optional<double> as_float() const;  // float or integer types
  std::optional<bool> as_bool() const;     // bool only
  const std::string* as_string() const;
  const Array* as_array() const;
  std::string to_display(size_t max_items = 8) const;  // for `navee info`
};

}  // namespace navee::gguf
