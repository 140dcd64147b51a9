// The scalar reference of rms_norm, rope, softmax, swiglu and add against hand-computed values.

#include <navee/core/error.hpp>
#include <navee/kernels/ops.hpp>

#include "ops_test_util.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace navee {
namespace {

using test::IsaGuard;

TEST(OpsReference, RmsNormOfKnownRow) {
  IsaGuard scalar(Isa::Scalar);
  const std::vector<float> x = {3.0f, 4.0f};
  const std::vector<float> w = {1.0f, 2.0f};
  std::vector<float> out(2);
  rms_norm(x.data(), w.data(), 2, 0.0f, out.data());
  const float rms = std::sqrt(12.5f);  // mean of 9 and 16
  EXPECT_FLOAT_EQ(out[0], 3.0f / rms);
  EXPECT_FLOAT_EQ(out[1], 8.0f / rms);
}

TEST(OpsReference, RmsNormEpsilonAndAliasing) {
  IsaGuard scalar(Isa::Scalar);
  std::vector<float> x = {0.0f, 0.0f, 0.0f};
  const std::vector<float> w = {1.0f, 1.0f, 1.0f};
  rms_norm(x.data(), w.data(), 3, 1e-5f, x.data());  // all-zero row: eps keeps it finite
  for (float v : x) EXPECT_EQ(v, 0.0f);
  std::vector<float> y = {2.0f, -2.0f};
  const std::vector<float> ones = {1.0f, 1.0f};
  rms_norm(y.data(), ones.data(), 2, 0.0f, y.data());  // in place
  EXPECT_FLOAT_EQ(y[0], 1.0f);
  EXPECT_FLOAT_EQ(y[1], -1.0f);
}

TEST(OpsReference, RopeAdjacentRotatesPairsByKnownAngles) {
  IsaGuard scalar(Isa::Scalar);
  // head_dim 4, n_rot 4, base 10000: pair 0 turns by pos * 1, pair 1 by pos * 10000^(-1/2) = pos * 0.01.
  std::vector<float> x = {1.0f, 0.0f, 0.0f, 1.0f};
  rope(x.data(), 1, 4, 1, RopeParams{RopeStyle::Adjacent, 4, 10000.0f, 1.0f});
  EXPECT_NEAR(x[0], std::cos(1.0), 1e-6);
  EXPECT_NEAR(x[1], std::sin(1.0), 1e-6);
  EXPECT_NEAR(x[2], -std::sin(0.01), 1e-6);
  EXPECT_NEAR(x[3], std::cos(0.01), 1e-6);
}

TEST(OpsReference, RopeNeoXRotatesHalvesByKnownAngles) {
  IsaGuard scalar(Isa::Scalar);
  // NeoX pairs (0,2) and (1,3) with the same angles as above.
  std::vector<float> x = {1.0f, 0.0f, 0.0f, 1.0f};
  rope(x.data(), 1, 4, 1, RopeParams{RopeStyle::NeoX, 4, 10000.0f, 1.0f});
  EXPECT_NEAR(x[0], std::cos(1.0), 1e-6);
  EXPECT_NEAR(x[2], std::sin(1.0), 1e-6);
  EXPECT_NEAR(x[1], -std::sin(0.01), 1e-6);
  EXPECT_NEAR(x[3], std::cos(0.01), 1e-6);
}

TEST(OpsReference, RopePartialRotationLeavesTailAndRotatesEveryHead) {
  IsaGuard scalar(Isa::Scalar);
  for (RopeStyle style : {RopeStyle::Adjacent, RopeStyle::NeoX}) {
    // Two heads of 6 with n_rot 4: dims 4 and 5 of each head pass through unchanged.
    std::vector<float> x = test::random_floats(12, 7);
    const std::vector<float> before = x;
    rope(x.data(), 2, 6, 5, RopeParams{style, 4, 10000.0f, 1.0f});
    for (int h = 0; h < 2; ++h) {
      EXPECT_EQ(x[static_cast<size_t>(h * 6 + 4)], before[static_cast<size_t>(h * 6 + 4)]);
      EXPECT_EQ(x[static_cast<size_t>(h * 6 + 5)], before[static_cast<size_t>(h * 6 + 5)]);
      // A rotation keeps the norm of the rotated part; the first pair turns by 5 rad so it changes.
      double n0 = 0, n1 = 0;
      for (int d = 0; d < 4; ++d) {
        n0 += before[static_cast<size_t>(h * 6 + d)] * before[static_cast<size_t>(h * 6 + d)];
        n1 += x[static_cast<size_t>(h * 6 + d)] * x[static_cast<size_t>(h * 6 + d)];
      }
      EXPECT_NEAR(n0, n1, 1e-5);
      EXPECT_NE(x[static_cast<size_t>(h * 6)], before[static_cast<size_t>(h * 6)]);
    }
  }
}

TEST(OpsReference, RopeFreqScaleScalesThePosition) {
  IsaGuard scalar(Isa::Scalar);
  for (RopeStyle style : {RopeStyle::Adjacent, RopeStyle::NeoX}) {
    std::vector<float> a = test::random_floats(64, 3);
    std::vector<float> b = a;
    rope(a.data(), 1, 64, 8, RopeParams{style, 64, 10000.0f, 0.25f});
    rope(b.data(), 1, 64, 2, RopeParams{style, 64, 10000.0f, 1.0f});
    test::expect_all_close(a, b, 1e-6, 1e-6, "freq_scale 0.25 at pos 8 == pos 2");
  }
}

TEST(OpsReference, RopePositionZeroIsIdentityAndBadParamsThrow) {
  IsaGuard scalar(Isa::Scalar);
  std::vector<float> x = test::random_floats(8, 1);
  const std::vector<float> before = x;
  rope(x.data(), 1, 8, 0, RopeParams{RopeStyle::Adjacent, 8, 10000.0f, 1.0f});
  EXPECT_EQ(x, before);
  EXPECT_THROW(rope(x.data(), 1, 8, 1, RopeParams{RopeStyle::Adjacent, 10, 10000.0f, 1.0f}), Error);
  EXPECT_THROW(rope(x.data(), 1, 8, 1, RopeParams{RopeStyle::Adjacent, 3, 10000.0f, 1.0f}), Error);
  EXPECT_THROW(rope(x.data(), 1, 8, 1, RopeParams{RopeStyle::NeoX, 0, 10000.0f, 1.0f}), Error);
}

TEST(OpsReference, SoftmaxOfKnownRowSumsToOne) {
  IsaGuard scalar(Isa::Scalar);
  std::vector<float> x = {0.0f, std::log(2.0f), std::log(3.0f)};
  softmax(x.data(), 3);
  EXPECT_NEAR(x[0], 1.0 / 6, 1e-7);
  EXPECT_NEAR(x[1], 2.0 / 6, 1e-7);
  EXPECT_NEAR(x[2], 3.0 / 6, 1e-7);
  std::vector<float> r = test::random_floats(255, 11, -20.0f, 20.0f);
  softmax(r.data(), 255);
  EXPECT_NEAR(std::accumulate(r.begin(), r.end(), 0.0), 1.0, 1e-6);
}

TEST(OpsReference, SoftmaxHandlesInfinityAndLargeValues) {
  IsaGuard scalar(Isa::Scalar);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> x = {-kInf, 1000.0f, 1000.0f, -kInf};
  softmax(x.data(), 4);
  EXPECT_EQ(x[0], 0.0f);
  EXPECT_FLOAT_EQ(x[1], 0.5f);
  EXPECT_FLOAT_EQ(x[2], 0.5f);
  EXPECT_EQ(x[3], 0.0f);
  std::vector<float> masked = {-kInf, -kInf};
  softmax(masked.data(), 2);  // nothing visible: zeros, not NaN
  EXPECT_EQ(masked[0], 0.0f);
  EXPECT_EQ(masked[1], 0.0f);
  std::vector<float> one = {-1e30f};
  softmax(one.data(), 1);
  EXPECT_EQ(one[0], 1.0f);
}

TEST(OpsReference, SwigluAndAddOfKnownValues) {
  IsaGuard scalar(Isa::Scalar);
  const std::vector<float> gate = {0.0f, 1.0f, -1.0f, 20.0f};
  const std::vector<float> up = {5.0f, 2.0f, 3.0f, 0.5f};
  std::vector<float> out(4);
  swiglu(gate.data(), up.data(), 4, out.data());
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_FLOAT_EQ(out[1], static_cast<float>(2.0 / (1.0 + std::exp(-1.0))));
  EXPECT_FLOAT_EQ(out[2], static_cast<float>(-3.0 / (1.0 + std::exp(1.0))));
  EXPECT_NEAR(out[3], 10.0, 1e-5);
  std::vector<float> a = {1.0f, -2.5f};
  const std::vector<float> b = {0.5f, 2.5f};
  add(a.data(), b.data(), 2, a.data());  // in place, as residual adds do
  EXPECT_EQ(a[0], 1.5f);
  EXPECT_EQ(a[1], 0.0f);
}

}  // namespace
}  // namespace navee
