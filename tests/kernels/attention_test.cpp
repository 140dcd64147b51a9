// Attention: the reference against an independent double-precision oracle and hand-made cases (one
// visible position returns v, the causal mask, the GQA head mapping), then every SIMD path and thread
// count against the reference.

#include <navee/core/error.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/kernels/ops.hpp>

#include "ops_test_util.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace navee {
namespace {

using test::IsaGuard;

struct Case {
  std::vector<float> q, k, v;
  AttentionShape s;
};

Case make_case(int64_t n_q, int64_t pos0, int64_t n_kv, int n_heads, int n_kv_heads, int head_dim, uint32_t seed) {
  Case c;
  c.s = {n_q, pos0, n_kv, n_heads, n_kv_heads, head_dim, 1.0f / std::sqrt(static_cast<float>(head_dim))};
  c.q = test::random_floats(n_q * n_heads * head_dim, seed, -2.0f, 2.0f);
  c.k = test::random_floats(n_kv * n_kv_heads * head_dim, seed + 1, -2.0f, 2.0f);
  c.v = test::random_floats(n_kv * n_kv_heads * head_dim, seed + 2);
  return c;
}

std::vector<float> run_attention(const Case& c, ThreadPool& pool) {
  std::vector<float> out(static_cast<size_t>(c.s.n_q * c.s.n_heads * c.s.head_dim), -123.0f);
  attention(c.q.data(), c.k.data(), c.v.data(), out.data(), c.s, pool);
  return out;
}

// Straight from the definition, in double: the oracle for the scalar reference.
std::vector<float> oracle(const Case& c) {
  const AttentionShape& s = c.s;
  const int64_t hd = s.head_dim;
  std::vector<float> out(static_cast<size_t>(s.n_q * s.n_heads * hd));
  for (int64_t i = 0; i < s.n_q; ++i) {
    for (int64_t h = 0; h < s.n_heads; ++h) {
      const int64_t g = h / (s.n_heads / s.n_kv_heads);
      const int64_t visible = s.pos0 + i + 1;
      std::vector<double> w(static_cast<size_t>(visible));
      double max = -1e300;
      for (int64_t j = 0; j < visible; ++j) {
        double dot = 0;
        for (int64_t d = 0; d < hd; ++d)
          dot += static_cast<double>(c.q[static_cast<size_t>((i * s.n_heads + h) * hd + d)]) *
                 c.k[static_cast<size_t>((j * s.n_kv_heads + g) * hd + d)];
        w[static_cast<size_t>(j)] = dot * s.scale;
        max = std::max(max, w[static_cast<size_t>(j)]);
      }
      double sum = 0;
      for (auto& x : w) sum += (x = std::exp(x - max));
      for (int64_t d = 0; d < hd; ++d) {
        double acc = 0;
        for (int64_t j = 0; j < visible; ++j)
          acc += w[static_cast<size_t>(j)] * c.v[static_cast<size_t>((j * s.n_kv_heads + g) * hd + d)];
        out[static_cast<size_t>((i * s.n_heads + h) * hd + d)] = static_cast<float>(acc / sum);
      }
    }
  }
  return out;
}

std::string label(const AttentionShape& s) {
  return "n_q=" + std::to_string(s.n_q) + " pos0=" + std::to_string(s.pos0) + " n_kv=" + std::to_string(s.n_kv) +
         " heads=" + std::to_string(s.n_heads) + "/" + std::to_string(s.n_kv_heads) +
         " head_dim=" + std::to_string(s.head_dim);
}

struct Config {
  int64_t n_q, pos0, n_kv;
  int n_heads, n_kv_heads, head_dim;
};

const Config kConfigs[] = {
    {1, 0, 1, 4, 4, 64},      {1, 40, 45, 8, 2, 64},   {13, 7, 20, 8, 2, 128}, {13, 30, 43, 8, 1, 80},
    {13, 5, 18, 4, 4, 80},    {1, 543, 544, 8, 1, 128}, {40, 0, 40, 4, 4, 64}, {13, 2, 15, 8, 2, 7},
    // Several query blocks and K/V tiles, with the block and tile edges falling mid-row.
    {70, 30, 100, 4, 2, 64},  {45, 60, 110, 8, 2, 80},
};

TEST(Attention, ReferenceMatchesOracle) {
  IsaGuard scalar(Isa::Scalar);
  ThreadPool pool(1);
  uint32_t seed = 1;
  for (const Config& cfg : kConfigs) {
    const Case c = make_case(cfg.n_q, cfg.pos0, cfg.n_kv, cfg.n_heads, cfg.n_kv_heads, cfg.head_dim, seed += 10);
    test::expect_all_close(run_attention(c, pool), oracle(c), 1e-4, 1e-5, "reference " + label(c.s));
  }
}

TEST(Attention, SingleVisiblePositionReturnsV) {
  IsaGuard scalar(Isa::Scalar);
  ThreadPool pool(1);
  const Case c = make_case(1, 0, 1, 8, 2, 64, 5);
  const std::vector<float> out = run_attention(c, pool);
  for (int h = 0; h < 8; ++h)
    for (int d = 0; d < 64; ++d)
      EXPECT_FLOAT_EQ(out[static_cast<size_t>(h * 64 + d)], c.v[static_cast<size_t>((h / 4) * 64 + d)])
          << h << " " << d;
}

TEST(Attention, HeadsReadTheirGroupsKvHead) {
  IsaGuard scalar(Isa::Scalar);
  ThreadPool pool(1);
  // Every position of KV head g holds v = g + 1, so any softmax weights give exactly g + 1.
  Case c = make_case(3, 2, 5, 8, 4, 16, 9);
  for (int64_t j = 0; j < 5; ++j)
    for (int g = 0; g < 4; ++g)
      for (int d = 0; d < 16; ++d) c.v[static_cast<size_t>((j * 4 + g) * 16 + d)] = static_cast<float>(g + 1);
  const std::vector<float> out = run_attention(c, pool);
  for (int64_t i = 0; i < 3; ++i)
    for (int h = 0; h < 8; ++h)
      EXPECT_NEAR(out[static_cast<size_t>((i * 8 + h) * 16)], static_cast<float>(h / 2 + 1), 1e-5) << h;
}

TEST(Attention, FutureKvRowsDoNotChangeEarlierQueries) {
  for (Isa isa : {Isa::Scalar, best_isa()}) {
    IsaGuard guard(isa);
    ThreadPool pool(2);
    Case c = make_case(13, 4, 30, 8, 2, 64, 21);  // queries at positions 4..16, cache rows up to 29
    const std::vector<float> before = run_attention(c, pool);
    // Overwrite cache position 10: queries 0..5 (positions 4..9) must not see it; query 6 must.
    for (int g = 0; g < 2; ++g)
      for (int d = 0; d < 64; ++d) {
        c.k[static_cast<size_t>((10 * 2 + g) * 64 + d)] = 5.0f;
        c.v[static_cast<size_t>((10 * 2 + g) * 64 + d)] = 100.0f;
      }
    // Rows past the last query's position are never read at all.
    for (int64_t j = 17; j < 30; ++j)
      for (int g = 0; g < 2; ++g)
        for (int d = 0; d < 64; ++d) c.v[static_cast<size_t>((j * 2 + g) * 64 + d)] = std::nanf("");
    const std::vector<float> after = run_attention(c, pool);
    const size_t row = 8 * 64;
    for (size_t i = 0; i < 6 * row; ++i) ASSERT_EQ(after[i], before[i]) << isa_name(isa) << " index " << i;
    EXPECT_NE(after[6 * row], before[6 * row]) << isa_name(isa);
    for (float x : after) ASSERT_FALSE(std::isnan(x)) << isa_name(isa);
  }
}

TEST(Attention, SimdPathsAndThreadCountsMatchReference) {
  uint32_t seed = 100;
  ThreadPool one(1);
  ThreadPool three(3);
  for (const Config& cfg : kConfigs) {
    const Case c = make_case(cfg.n_q, cfg.pos0, cfg.n_kv, cfg.n_heads, cfg.n_kv_heads, cfg.head_dim, seed += 10);
    std::vector<float> want;
    {
      IsaGuard scalar(Isa::Scalar);
      want = run_attention(c, one);
      EXPECT_EQ(run_attention(c, three), want) << "scalar, 3 threads " << label(c.s);
    }
    for (Isa isa : test::simd_isas()) {
      IsaGuard g(isa);
      const std::vector<float> got = run_attention(c, three);
      test::expect_all_close(got, want, 1e-5, 2e-6, std::string(isa_name(isa)) + " " + label(c.s));
      EXPECT_EQ(run_attention(c, one), got) << isa_name(isa) << ": thread count changed the result";
    }
  }
}

TEST(Attention, RejectsInconsistentShapes) {
  ThreadPool pool(1);
  std::vector<float> buf(4096);
  auto call = [&](AttentionShape s) { attention(buf.data(), buf.data(), buf.data(), buf.data(), s, pool); };
  EXPECT_THROW(call({1, 5, 5, 4, 4, 8, 1.0f}), Error);   // query at position 5 needs 6 cache rows
  EXPECT_THROW(call({1, 0, 1, 6, 4, 8, 1.0f}), Error);   // 6 heads over 4 KV heads
  EXPECT_THROW(call({1, 0, 1, 4, 0, 8, 1.0f}), Error);
  EXPECT_THROW(call({-1, 0, 1, 4, 4, 8, 1.0f}), Error);
  EXPECT_THROW(call({1, 0, 1, 4, 4, 0, 1.0f}), Error);
  EXPECT_NO_THROW(call({0, 3, 3, 4, 4, 8, 1.0f}));      // nothing to do
}

}  // namespace
}  // namespace navee
