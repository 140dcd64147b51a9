#pragma once
// Errors: one exception type whose message names the file, field or tensor and what was expected.

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace navee {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// fail("{}: tensor '{}' has type {}, expected one of ...", path, name, type)
template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace navee
