#pragma once
// Error-message assertions: the text of the navee::Error a call throws, "" when it throws none (so that
// a find() of the expected words fails, and EXPECT_EQ(..., "") states "no error").

#include <navee/core/error.hpp>

#include <functional>
#include <string>

namespace navee::test {

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace navee::test
