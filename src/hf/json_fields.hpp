#pragma once
// Typed look-ups in Hugging Face JSON files (config.json, tokenizer.json, ...) whose errors name the file,
// the field's dotted path and what was expected. Internal to navee_hf.

#include <navee/core/error.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace navee::hf::detail {

using nlohmann::json;

// The largest vocabulary (and so token id) a config.json or tokenizer.json may declare: far above any real
// model's, low enough that a hostile count cannot size an allocation.
inline constexpr int64_t kMaxVocab = int64_t{1} << 24;

// Parses a JSON file; errors name the path.
json read_json_file(const std::filesystem::path& path);

// An object of a JSON file, with where it sits ("config.json: language_config") for messages.
struct JsonObject {
  const json* value = nullptr;  // an object
  std::string where;            // "FILE" or "FILE: a.b"

  // `key` of this object; nullptr when absent or null (HF writes null for "not set").
  const json* find(std::string_view key) const {
    const auto it = value->find(key);
    if (it == value->end() || it->is_null()) return nullptr;
    return &*it;
  }
  std::string path(std::string_view key) const {
    const auto colon = where.find(": ");
    return colon == std::string::npos ? where + ": " + std::string(key) : where + "." + std::string(key);
  }

  // The sub-object `key` (required unless `optional`: then absent gives a null JsonObject).
  JsonObject object(std::string_view key, bool optional = false) const {
    const json* v = find(key);
    if (v == nullptr) {
      if (optional) return {};
      fail("{} is missing (expected an object)", path(key));
    }
    if (!v->is_object()) fail("{} is a JSON {}, expected an object", path(key), v->type_name());
    return {v, path(key)};
  }
  bool present() const { return value != nullptr; }

  std::optional<int64_t> opt_int(std::string_view key, int64_t min, int64_t max) const {
    const json* v = find(key);
    if (v == nullptr) return std::nullopt;
    // 2048.0 is accepted as an integer (some exporters write floats); 1.5 is not.
    if (v->is_number_float()) {
      const double d = v->get<double>();
      if (std::floor(d) == d && d >= static_cast<double>(min) && d <= static_cast<double>(max))
        return static_cast<int64_t>(d);
    } else if (v->is_number_integer()) {
      if (v->is_number_unsigned() && v->get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) {
        // out of range below
      } else {
        const int64_t i = v->get<int64_t>();
        if (i >= min && i <= max) return i;
      }
    }
    fail("{} is {}, expected an integer in [{}, {}]", path(key), v->dump().substr(0, 60), min, max);
  }
  int64_t int_or(std::string_view key, int64_t fallback, int64_t min, int64_t max) const {
    return opt_int(key, min, max).value_or(fallback);
  }
  int64_t require_int(std::string_view key, int64_t min, int64_t max) const {
    const auto v = opt_int(key, min, max);
    if (!v) fail("{} is missing (expected an integer in [{}, {}])", path(key), min, max);
    return *v;
  }
  double number_or(std::string_view key, double fallback) const {
    const json* v = find(key);
    if (v == nullptr) return fallback;
    if (!v->is_number() || !std::isfinite(v->get<double>()))
      fail("{} is {}, expected a finite number", path(key), v->dump().substr(0, 60));
    return v->get<double>();
  }
  double require_number(std::string_view key) const {
    if (find(key) == nullptr) fail("{} is missing (expected a number)", path(key));
    return number_or(key, 0.0);
  }
  bool bool_or(std::string_view key, bool fallback) const {
    const json* v = find(key);
    if (v == nullptr) return fallback;
    if (!v->is_boolean()) fail("{} is {}, expected true or false", path(key), v->dump().substr(0, 60));
    return v->get<bool>();
  }
  std::string string_or(std::string_view key, std::string fallback) const {
    const json* v = find(key);
    if (v == nullptr) return fallback;
    if (!v->is_string()) fail("{} is {}, expected a string", path(key), v->dump().substr(0, 60));
    return v->get<std::string>();
  }
};

}  // namespace navee::hf::detail
