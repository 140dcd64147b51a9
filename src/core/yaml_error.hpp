#pragma once
// Errors that point into a YAML file, as every YAML reader of navee words them (scene contexts, tasks,
// COCO mappings, Bosch labels, exit tables): "FILE:LINE: KEY: what", or "FILE: KEY: what" when yaml-cpp
// has no position for the node. Header-only: only the modules that parse YAML (and link yaml-cpp)
// include it.

#include <navee/core/error.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>
#include <string_view>

namespace navee::yaml {

// 1-based line of the node in its file, 0 when unknown.
inline int line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

// "FILE:LINE", or "FILE" when the line is unknown.
inline std::string location(std::string_view source, const YAML::Node& node) {
  const int line = line_of(node);
  return line > 0 ? fmt::format("{}:{}", source, line) : std::string(source);
}

[[noreturn]] inline void fail_at(std::string_view source, const YAML::Node& node, std::string_view key,
                                 std::string_view what) {
  fail("{}: {}: {}", location(source, node), key, what);
}

// A scalar's text for messages; collections are named, not dumped.
inline std::string scalar_text(const YAML::Node& node) {
  return node.IsScalar() ? node.Scalar() : std::string("<not a scalar>");
}

// A finite number >= 0; `expected` words the requirement in the message ("a number >= 0 (a share of the
// box's size)").
inline double read_non_negative(std::string_view source, const YAML::Node& node, std::string_view key,
                                std::string_view expected = "a number >= 0") {
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail_at(source, node, key, fmt::format("expected {}, got '{}'", expected, scalar_text(node)));
  }
  if (!std::isfinite(v) || v < 0.0) fail_at(source, node, key, fmt::format("expected {}, got {}", expected, v));
  return v;
}

}  // namespace navee::yaml
