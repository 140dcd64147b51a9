#pragma once
// GoogleTest names for string parameters that are file or folder names ("tiny-dsvl2-mha" ->
// "tiny_dsvl2_mha": a test name may hold letters, digits and underscores only).

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <string>

namespace navee::test {

inline std::string name_param(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param;
  std::replace_if(s.begin(), s.end(), [](unsigned char c) { return std::isalnum(c) == 0; }, '_');
  return s;
}

}  // namespace navee::test
