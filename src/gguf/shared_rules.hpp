#pragma once
// What the GGUF reader and writer must agree on: ggml's limit on tensor names and how a shape is written
// in their messages. Internal to navee_gguf.

#include <fmt/format.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace navee::gguf::detail {

// ggml's GGML_MAX_NAME (64) minus the terminating NUL.
inline constexpr size_t kMaxTensorNameBytes = 63;

// "[4096, 32000]": a tensor's dimensions as messages show them (ggml's order, ne[0] first).
inline std::string shape_text(const std::vector<int64_t>& ne) {
  std::string s = "[";
  for (size_t i = 0; i < ne.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", ne[i]);
  return s + "]";
}

}  // namespace navee::gguf::detail
