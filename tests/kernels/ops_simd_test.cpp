// Every SIMD path this CPU supports against the scalar reference, on random rows of awkward lengths
// (tails shorter than a vector, one element, several vectors plus a tail).

#include <navee/kernels/ops.hpp>

#include "ops_test_util.hpp"

#include <limits>
#include <string>
#include <vector>

namespace navee {
namespace {

using test::IsaGuard;

constexpr int64_t kSizes[] = {1, 7, 33, 255, 4097};

std::string label(Isa isa, int64_t n) { return std::string(isa_name(isa)) + " n=" + std::to_string(n); }

class OpsSimd : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::simd_isas().empty()) GTEST_SKIP() << "this CPU has no SIMD path to compare with the reference";
  }
};

TEST_F(OpsSimd, RmsNormMatchesReference) {
  for (Isa isa : test::simd_isas()) {
    for (int64_t n : kSizes) {
      const auto x = test::random_floats(n, static_cast<uint32_t>(n));
      const auto w = test::random_floats(n, static_cast<uint32_t>(n + 1), 0.5f, 1.5f);
      std::vector<float> want(static_cast<size_t>(n));
      {
        IsaGuard g(Isa::Scalar);
        rms_norm(x.data(), w.data(), n, 1e-6f, want.data());
      }
      IsaGuard g(isa);
      std::vector<float> got = x;
      rms_norm(got.data(), w.data(), n, 1e-6f, got.data());  // in place
      test::expect_all_close(got, want, 1e-6, 1e-7, "rms_norm " + label(isa, n));
    }
  }
}

TEST_F(OpsSimd, SoftmaxMatchesReference) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (Isa isa : test::simd_isas()) {
    for (int64_t n : kSizes) {
      auto x = test::random_floats(n, static_cast<uint32_t>(3 * n), -40.0f, 40.0f);
      if (n > 3) {
        x[1] = -kInf;  // masked entries
        x[static_cast<size_t>(n - 1)] = -kInf;
        x[2] = 1e4f;  // a dominant large value: everything else underflows
      }
      std::vector<float> want = x;
      {
        IsaGuard g(Isa::Scalar);
        softmax(want.data(), n);
      }
      IsaGuard g(isa);
      std::vector<float> got = x;
      softmax(got.data(), n);
      test::expect_all_close(got, want, 2e-6, 1e-12, "softmax " + label(isa, n));
      // And a row of moderate values where the sum is spread over many terms.
      auto y = test::random_floats(n, static_cast<uint32_t>(5 * n), -5.0f, 5.0f);
      std::vector<float> want_y = y;
      {
        IsaGuard s(Isa::Scalar);
        softmax(want_y.data(), n);
      }
      softmax(y.data(), n);
      test::expect_all_close(y, want_y, 2e-6, 1e-12, "softmax spread " + label(isa, n));
    }
  }
}

TEST_F(OpsSimd, SwigluMatchesReference) {
  for (Isa isa : test::simd_isas()) {
    for (int64_t n : kSizes) {
      const auto gate = test::random_floats(n, static_cast<uint32_t>(7 * n), -30.0f, 30.0f);
      const auto up = test::random_floats(n, static_cast<uint32_t>(7 * n + 1));
      std::vector<float> want(static_cast<size_t>(n));
      {
        IsaGuard g(Isa::Scalar);
        swiglu(gate.data(), up.data(), n, want.data());
      }
      IsaGuard g(isa);
      std::vector<float> got(static_cast<size_t>(n));
      swiglu(gate.data(), up.data(), n, got.data());
      test::expect_all_close(got, want, 2e-6, 1e-12, "swiglu " + label(isa, n));
    }
  }
}

TEST_F(OpsSimd, AddMatchesReferenceExactly) {
  for (Isa isa : test::simd_isas()) {
    for (int64_t n : kSizes) {
      const auto a = test::random_floats(n, static_cast<uint32_t>(9 * n));
      const auto b = test::random_floats(n, static_cast<uint32_t>(9 * n + 1));
      std::vector<float> want(static_cast<size_t>(n));
      {
        IsaGuard g(Isa::Scalar);
        add(a.data(), b.data(), n, want.data());
      }
      IsaGuard g(isa);
      std::vector<float> got = a;
      add(got.data(), b.data(), n, got.data());
      test::expect_all_close(got, want, 0.0, 0.0, "add " + label(isa, n));
    }
  }
}

}  // namespace
}  // namespace navee
