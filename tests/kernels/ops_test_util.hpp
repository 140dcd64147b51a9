#pragma once
// Shared helpers of the ops/attention tests: the SIMD paths this machine can run, an RAII guard that
// restores the active ISA, seeded random data and a relative-plus-absolute closeness check.

#include <navee/kernels/cpu_features.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace navee::test {

// Every non-scalar ISA supported here (empty on a CPU without any: the comparisons then have nothing to
// compare, which the tests report).
inline std::vector<Isa> simd_isas() {
  std::vector<Isa> out;
  for (Isa isa : {Isa::Avx2, Isa::Avx512, Isa::Neon})
    if (isa_supported(isa)) out.push_back(isa);
  return out;
}

class IsaGuard {
 public:
  explicit IsaGuard(Isa isa) : saved_(active_isa()) { force_isa(isa); }
  ~IsaGuard() { force_isa(saved_); }
  IsaGuard(const IsaGuard&) = delete;
  IsaGuard& operator=(const IsaGuard&) = delete;

 private:
  Isa saved_;
};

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
