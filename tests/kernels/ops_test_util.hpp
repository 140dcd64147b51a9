#pragma once
// Shared helpers of the ops/attention tests: seeded random data and a relative-plus-absolute closeness
// check (the SIMD paths this machine can run and the ISA guard: support/isa_guard.hpp).

#include "support/isa_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace navee::test {

// Uniform in [lo, hi).
inline std::vector<float> random_floats(int64_t n, uint32_t seed, float lo = -3.0f, float hi = 3.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(lo, hi);
  std::vector<float> v(static_cast<size_t>(n));
  for (auto& x : v) x = dist(rng);
  return v;
}

// |got - want| <= rel * |want| + abs, element by element; reports the first few failures.
inline void expect_all_close(const std::vector<float>& got, const std::vector<float>& want, double rel,
                             double abs, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  int failures = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    const double g = got[i];
    const double w = want[i];
    const bool ok = std::fabs(g - w) <= rel * std::fabs(w) + abs;
    if (!ok && failures++ < 5) ADD_FAILURE() << what << ": index " << i << " got " << g << " want " << w;
  }
}

}  // namespace navee::test
