// The ViT element-wise ops against hand-computed values, and non-causal attention against a direct
// double-precision evaluation of softmax(q k^T * scale) v.
#include <navee/core/thread_pool.hpp>
#include <navee/kernels/ops.hpp>
#include <navee/kernels/ops_vision.hpp>

#include <gtest/gtest.h>

#include "support/isa_guard.hpp"

#include <cmath>
#include <vector>

namespace navee {
namespace {

TEST(OpsVision, LayerNormWithWeightAndBias) {
  // mean 2.5, biased variance 1.25: normalised = (x - 2.5) / sqrt(1.25 + eps)
  const std::vector<float> x = {1, 2, 3, 4};
  const std::vector<float> w = {1, 2, 0.5f, -1};
  const std::vector<float> b = {0, 1, -1, 0.25f};
  std::vector<float> out(4);
  layer_norm(x.data(), w.data(), b.data(), 4, 0.0f, out.data());
  const float s = 1.0f / std::sqrt(1.25f);
  EXPECT_NEAR(out[0], -1.5f * s * 1 + 0, 1e-6);
  EXPECT_NEAR(out[1], -0.5f * s * 2 + 1, 1e-6);
  EXPECT_NEAR(out[2], 0.5f * s * 0.5f - 1, 1e-6);
  EXPECT_NEAR(out[3], 1.5f * s * -1 + 0.25f, 1e-6);
}

TEST(OpsVision, LayerNormWithoutAffineAndInPlaceWithEps) {
  std::vector<float> x = {3, 3, 5, 5};  // mean 4, variance 1
  layer_norm(x.data(), nullptr, nullptr, 4, 3.0f, x.data());  // / sqrt(1 + 3) = / 2
  EXPECT_FLOAT_EQ(x[0], -0.5f);
  EXPECT_FLOAT_EQ(x[2], 0.5f);
}

TEST(OpsVision, GeluExactAndTanh) {
  const std::vector<float> x = {-3, -1, 0, 0.5f, 1, 2};
  // 0.5 x (1 + erf(x / sqrt 2)) from tables of the normal CDF: x * Phi(x)
  const std::vector<double> exact = {-0.0040496, -0.1586553, 0, 0.3457312, 0.8413447, 1.9544997};
  std::vector<float> out(x.size()), approx(x.size());
  gelu(x.data(), static_cast<int64_t>(x.size()), out.data());
  gelu_tanh(x.data(), static_cast<int64_t>(x.size()), approx.data());
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_NEAR(out[i], exact[i], 2e-6) << x[i];
    EXPECT_NEAR(approx[i], exact[i], 1e-3) << x[i];  // the tanh form stays within 1e-3 of erf's
  }
  EXPECT_NEAR(approx[4], 0.8411920, 1e-6);  // 0.5 (1 + tanh(0.7978846 * 1.044715))
}

TEST(OpsVision, QuickGeluAndSilu) {
  const std::vector<float> x = {-2, 0, 1, 3};
  std::vector<float> q(4), s(4);
  quick_gelu(x.data(), 4, q.data());
  silu(x.data(), 4, s.data());
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_NEAR(q[i], x[i] / (1.0 + std::exp(-1.702 * x[i])), 1e-6);
    EXPECT_NEAR(s[i], x[i] / (1.0 + std::exp(-x[i])), 1e-6);
  }
  EXPECT_NEAR(q[2], 0.8457957, 1e-6);  // sigmoid(1.702)
  EXPECT_NEAR(s[2], 0.7310586, 1e-6);  // sigmoid(1)
}

TEST(OpsVision, SimdSigmoidActivationsMatchScalar) {
  // The AVX2 versions (polynomial exp) against the libm loops, from deep negative to saturated inputs,
  // with a length that leaves a tail.
  std::vector<float> x(1003);
  for (size_t i = 0; i < x.size(); ++i) x[i] = -30.0f + 0.06f * static_cast<float>(i);
  std::vector<float> q_ref(x.size()), s_ref(x.size());
  {
    test::IsaGuard scalar(Isa::Scalar);
    quick_gelu(x.data(), static_cast<int64_t>(x.size()), q_ref.data());
    silu(x.data(), static_cast<int64_t>(x.size()), s_ref.data());
  }
  for (Isa isa : test::simd_isas()) {
    test::IsaGuard guard(isa);
    std::vector<float> q(x.size()), s(x.size());
    quick_gelu(x.data(), static_cast<int64_t>(x.size()), q.data());
    silu(x.data(), static_cast<int64_t>(x.size()), s.data());
    for (size_t i = 0; i < x.size(); ++i) {
      EXPECT_NEAR(q[i], q_ref[i], 1e-6f * std::fabs(q_ref[i]) + 1e-30f) << isa_name(isa) << " x = " << x[i];
      EXPECT_NEAR(s[i], s_ref[i], 1e-6f * std::fabs(s_ref[i]) + 1e-30f) << isa_name(isa) << " x = " << x[i];
    }
  }
}

TEST(OpsVision, AddBiasToEveryRow) {
  std::vector<float> x = {1, 2, 3, 4, 5, 6};
  const std::vector<float> b = {10, 20, 30};
  add_bias(x.data(), b.data(), 2, 3);
  EXPECT_EQ(x, (std::vector<float>{11, 22, 33, 14, 25, 36}));
}

TEST(OpsVision, NonCausalAttentionSeesEveryPosition) {
  const int n = 45, heads = 3, hd = 8;  // more than one query block and K/V tile boundary
  std::vector<float> q(n * heads * hd), k(q.size()), v(q.size());
  for (size_t i = 0; i < q.size(); ++i) {
    q[i] = std::sin(0.37f * static_cast<float>(i));
    k[i] = std::cos(0.11f * static_cast<float>(i));
    v[i] = std::sin(0.05f * static_cast<float>(i) + 1.0f);
  }
  AttentionShape s;
  s.n_q = n;
  s.n_kv = n;
  s.n_heads = heads;
  s.n_kv_heads = heads;
  s.head_dim = hd;
  s.scale = 1.0f / std::sqrt(static_cast<float>(hd));
  s.causal = false;
  for (int threads : {1, 2}) {
    ThreadPool pool(threads);
    std::vector<float> out(q.size(), -1.0f);
    attention(q.data(), k.data(), v.data(), out.data(), s, pool);
    double max_err = 0;
    for (int i = 0; i < n; ++i)
      for (int h = 0; h < heads; ++h) {
        std::vector<double> w(n);
        double mx = -1e300, sum = 0;
        for (int j = 0; j < n; ++j) {
          double d = 0;
          for (int c = 0; c < hd; ++c) d += double(q[(i * heads + h) * hd + c]) * k[(j * heads + h) * hd + c];
          mx = std::max(mx, w[j] = d * s.scale);
        }
        for (auto& x : w) sum += (x = std::exp(x - mx));
        for (int c = 0; c < hd; ++c) {
          double acc = 0;
          for (int j = 0; j < n; ++j) acc += w[j] * v[(j * heads + h) * hd + c];
          max_err = std::max(max_err, std::fabs(acc / sum - out[(i * heads + h) * hd + c]));
        }
      }
    EXPECT_LT(max_err, 1e-5) << threads << " threads";
  }
  // The first query is not limited to position 0: with causal it would return v[0] exactly.
  s.causal = true;
  ThreadPool pool(1);
  std::vector<float> causal(q.size());
  attention(q.data(), k.data(), v.data(), causal.data(), s, pool);
  EXPECT_FLOAT_EQ(causal[0], v[0]);
}

}  // namespace
}  // namespace navee
