#include <navee/gguf/value.hpp>

#include <fmt/format.h>

#include <limits>
#include <type_traits>

namespace navee::gguf {

std::string_view value_type_name(ValueType t) {
  switch (t) {
    case ValueType::UINT8: return "u8";
    case ValueType::INT8: return "i8";
    case ValueType::UINT16: return "u16";
    case ValueType::INT16: return "i16";
    case ValueType::UINT32: return "u32";
    case ValueType::INT32: return "i32";
    case ValueType::FLOAT32: return "f32";
    case ValueType::BOOL: return "bool";
    case ValueType::STRING: return "string";
    case ValueType::ARRAY: return "array";
    case ValueType::UINT64: return "u64";
    case ValueType::INT64: return "i64";
    case ValueType::FLOAT64: return "f64";
  }
  return "unknown";
}

// The variant's alternatives are declared in ValueType order, so the index is the type id.
ValueType Value::type() const { return static_cast<ValueType>(data.index()); }

bool Value::is_integer() const {
  return std::visit(
      [](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        return std::is_integral_v<T> && !std::is_same_v<T, bool>;
      },
      data);
}

bool Value::is_float() const { return type() == ValueType::FLOAT32 || type() == ValueType::FLOAT64; }

std::optional<int64_t> Value::as_int() const {
  return std::visit(
      [](const auto& v) -> std::optional<int64_t> {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, uint64_t>) {
          if (v > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) return std::nullopt;
          return static_cast<int64_t>(v);
        } else if constexpr (std::is_integral_v<T>) {  // includes bool
          return static_cast<int64_t>(v);
        } else {
          return std::nullopt;
        }
      },
      data);
}

std::optional<double> Value::as_float() const {
  return std::visit(
      [](const auto& v) -> std::optional<double> {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) return static_cast<double>(v);
        return std::nullopt;
      },
      data);
}

std::optional<bool> Value::as_bool() const {
  if (const bool* b = std::get_if<bool>(&data)) return *b;
  return std::nullopt;
}

const std::string* Value::as_string() const { return std::get_if<std::string>(&data); }
const Array* Value::as_array() const { return std::get_if<Array>(&data); }

namespace {

// Long strings (chat templates, merges) are cut so that one `navee info` line stays readable.
constexpr size_t kMaxDisplayedStringBytes = 120;

std::string quoted(const std::string& s) {
  size_t keep = s.size();
  bool cut = false;
  if (keep > kMaxDisplayedStringBytes) {
    keep = kMaxDisplayedStringBytes;
    // Do not split a UTF-8 sequence: back off over continuation bytes.
    while (keep > 0 && (static_cast<unsigned char>(s[keep]) & 0xC0) == 0x80) --keep;
    cut = true;
  }
  std::string out = "\"";
  for (size_t i = 0; i < keep; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7F) {
          out += fmt::format("\\x{:02x}", c);
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  out += '"';
  if (cut) out += fmt::format("... ({} bytes)", s.size());
  return out;
}

}  // namespace

std::string Value::to_display(size_t max_items) const {
  return std::visit(
      [max_items](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string>) {
          return quoted(v);
        } else if constexpr (std::is_same_v<T, Array>) {
          const size_t n = v.items.size();
          if (n == 0) return fmt::format("[0 items of {}]", value_type_name(v.element_type));
          std::string out = fmt::format("[{} item{}: ", n, n == 1 ? "" : "s");
          const size_t shown = std::min(n, max_items);
          for (size_t i = 0; i < shown; ++i) {
            if (i > 0) out += ", ";
            out += v.items[i].to_display(max_items);
          }
          if (shown < n) out += shown > 0 ? ", ..." : "...";
          out += ']';
          return out;
        } else if constexpr (std::is_same_v<T, bool>) {
          return v ? "true" : "false";
        } else if constexpr (std::is_same_v<T, uint8_t> || std::is_same_v<T, int8_t>) {
          return fmt::format("{}", static_cast<int>(v));  // not as a character
        } else {
          return fmt::format("{}", v);
        }
      },
      data);
}

}  // namespace navee::gguf
