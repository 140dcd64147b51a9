// Attention: the reference against an independent double-precision oracle and hand-made cases (one
// visible position returns v, the causal mask, the GQA head mapping), then every SIMD path and thread
// count against the reference.

#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/kernels/ops.hpp>

#include "kernels/attention_kv.hpp"
#include "kernels/attention_llamacpp_rows.hpp"
#include "ops_test_util.hpp"

#include <bit>
#include <cmath>
#include <limits>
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

// The loop every reference below shares: one(q, key, value, visible, out) for each query i and head h,
// with key(j) / value(j) the cache rows of h's KV head and `visible` = pos0 + i + 1 positions.
template <class One>
std::vector<float> for_each_query_head(const Case& c, One one) {
  const AttentionShape& s = c.s;
  const int64_t hd = s.head_dim;
  std::vector<float> out(static_cast<size_t>(s.n_q * s.n_heads * hd));
  for (int64_t i = 0; i < s.n_q; ++i) {
    for (int64_t h = 0; h < s.n_heads; ++h) {
      const int64_t g = h / (s.n_heads / s.n_kv_heads);
      const auto key = [&](int64_t j) { return c.k.data() + (j * s.n_kv_heads + g) * hd; };
      const auto value = [&](int64_t j) { return c.v.data() + (j * s.n_kv_heads + g) * hd; };
      one(c.q.data() + (i * s.n_heads + h) * hd, key, value, s.pos0 + i + 1, out.data() + (i * s.n_heads + h) * hd);
    }
  }
  return out;
}

// Straight from the definition, in double: the oracle for the scalar reference.
std::vector<float> oracle(const Case& c) {
  const int64_t hd = c.s.head_dim;
  return for_each_query_head(c, [&](const float* q, auto key, auto value, int64_t visible, float* out) {
    std::vector<double> w(static_cast<size_t>(visible));
    double max = -1e300;
    for (int64_t j = 0; j < visible; ++j) {
      double dot = 0;
      for (int64_t d = 0; d < hd; ++d) dot += static_cast<double>(q[d]) * key(j)[d];
      w[static_cast<size_t>(j)] = dot * c.s.scale;
      max = std::max(max, w[static_cast<size_t>(j)]);
    }
    double sum = 0;
    for (auto& x : w) sum += (x = std::exp(x - max));
    for (int64_t d = 0; d < hd; ++d) {
      double acc = 0;
      for (int64_t j = 0; j < visible; ++j) acc += w[static_cast<size_t>(j)] * value(j)[d];
      out[d] = static_cast<float>(acc / sum);
    }
  });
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

// The decoder's cache is f16: widened tile by tile, it must give exactly what an f32 cache holding the
// same values gives, on every path (tiles, query blocks, GQA groups, encoder mode).
TEST(Attention, F16CacheEqualsF32CacheOfTheSameValues) {
  uint32_t seed = 300;
  ThreadPool two(2);
  std::vector<Config> configs(std::begin(kConfigs), std::end(kConfigs));
  configs.push_back({1, 300, 301, 8, 2, 64});  // decode over several tiles
  for (const Config& cfg : configs) {
    for (bool causal : {true, false}) {
      Case c = make_case(cfg.n_q, cfg.pos0, cfg.n_kv, cfg.n_heads, cfg.n_kv_heads, cfg.head_dim, seed += 10);
      c.s.causal = causal;
      std::vector<uint16_t> k16(c.k.size()), v16(c.v.size());
      for (size_t i = 0; i < c.k.size(); ++i) {
        k16[i] = f32_to_f16(c.k[i]);
        c.k[i] = f16_to_f32(k16[i]);
        v16[i] = f32_to_f16(c.v[i]);
        c.v[i] = f16_to_f32(v16[i]);
      }
      std::vector<Isa> isas{Isa::Scalar};
      for (Isa isa : test::simd_isas()) isas.push_back(isa);
      for (Isa isa : isas) {
        IsaGuard g(isa);
        const std::vector<float> want = run_attention(c, two);
        std::vector<float> got(want.size(), -123.0f);
        attention(c.q.data(), k16.data(), v16.data(), got.data(), c.s, two);
        EXPECT_EQ(got, want) << isa_name(isa) << (causal ? " causal " : " encoder ") << label(c.s);
      }
    }
  }
}

TEST(Attention, WideningF16RowsIsExactForEveryHalf) {
  // All 65536 bit patterns as 1024 rows of 64, read with a row stride of 67 and widened 61 wide (the
  // F16C loop's 8-wide body and its tail).
  constexpr int64_t kStride = 67, kDim = 61;
  const int64_t rows = 65536 / kDim + 1;
  std::vector<uint16_t> src(static_cast<size_t>(rows * kStride));
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t d = 0; d < kDim; ++d) src[static_cast<size_t>(r * kStride + d)] = static_cast<uint16_t>(r * kDim + d);
  std::vector<void (*)(const uint16_t*, int64_t, int64_t, int64_t, float*)> paths{
      attention_detail::widen_f16_rows_portable};
#if defined(__x86_64__)
  if (isa_supported(Isa::Avx2)) paths.push_back(attention_detail::widen_f16_rows_f16c);
#endif
  for (size_t p = 0; p < paths.size(); ++p) {
    std::vector<float> dst(static_cast<size_t>(rows * kDim), -1.0f);
    paths[p](src.data(), kStride, rows, kDim, dst.data());
    for (int64_t r = 0; r < rows; ++r)
      for (int64_t d = 0; d < kDim; ++d) {
        const uint16_t h = src[static_cast<size_t>(r * kStride + d)];
        const float got = dst[static_cast<size_t>(r * kDim + d)];
        const float want = f16_to_f32(h);
        if (std::isnan(want)) {
          ASSERT_TRUE(std::isnan(got)) << "path " << p << " half 0x" << std::hex << h;
        } else {
          ASSERT_EQ(std::bit_cast<uint32_t>(got), std::bit_cast<uint32_t>(want)) << "path " << p << " half 0x" << std::hex << h;
        }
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

// ---- attention_llamacpp: ggml's CPU flash attention over an f16 KV cache (docs/numerics.md).

float f16_round(float x) { return f16_to_f32(f32_to_f16(x)); }

// The kernel reads K/V as f16 values, as the decoder's cache holds them.
Case make_f16_case(int64_t n_q, int64_t pos0, int64_t n_kv, int n_heads, int n_kv_heads, int head_dim, uint32_t seed) {
  Case c = make_case(n_q, pos0, n_kv, n_heads, n_kv_heads, head_dim, seed);
  for (auto& x : c.k) x = f16_round(x);
  for (auto& x : c.v) x = f16_round(x);
  return c;
}

std::vector<float> run_llamacpp(const Case& c, ThreadPool& pool) {
  std::vector<float> out(static_cast<size_t>(c.s.n_q * c.s.n_heads * c.s.head_dim), -123.0f);
  attention_llamacpp(c.q.data(), c.k.data(), c.v.data(), out.data(), c.s, pool);
  return out;
}

// ggml_compute_forward_flash_attn_ext_f16_one_chunk written out from ggml's description, one query and
// head at a time, with the accumulator stored as f16 bits: q rounded to f16; s = (float)(sum in double of
// the f16 products) * scale; on a new maximum the accumulator is scaled by expf(M_old - M) and stored as
// f16, else vs = expf(s - M); acc = f16(fma(v, vs, acc)); S = fma(S, ms, vs); out = acc * (1/S).
std::vector<float> ggml_one_chunk(const Case& c) {
  const int64_t hd = c.s.head_dim;
  return for_each_query_head(c, [&](const float* q, auto key, auto value, int64_t visible, float* out) {
    std::vector<uint16_t> q16(static_cast<size_t>(hd)), acc(static_cast<size_t>(hd), 0);
    for (int64_t d = 0; d < hd; ++d) q16[static_cast<size_t>(d)] = f32_to_f16(q[d]);
    float m = -std::numeric_limits<float>::infinity();
    float sum = 0.0f;
    for (int64_t j = 0; j < visible; ++j) {
      const float* k = key(j);
      const float* v = value(j);
      double dot = 0.0;
      for (int64_t d = 0; d < hd; ++d) dot += static_cast<double>(k[d] * f16_to_f32(q16[static_cast<size_t>(d)]));
      const float score = static_cast<float>(dot) * c.s.scale;
      float ms = 1.0f;
      float vs = 1.0f;
      if (score > m) {
        const float m_old = m;
        m = score;
        ms = std::exp(m_old - m);
        for (auto& a : acc) a = f32_to_f16(f16_to_f32(a) * ms);
      } else {
        vs = std::exp(score - m);
      }
      for (int64_t d = 0; d < hd; ++d)
        acc[static_cast<size_t>(d)] = f32_to_f16(std::fma(v[d], vs, f16_to_f32(acc[static_cast<size_t>(d)])));
      sum = std::fma(sum, ms, vs);
    }
    for (int64_t d = 0; d < hd; ++d) out[d] = f16_to_f32(acc[static_cast<size_t>(d)]) * (1.0f / sum);
  });
}

TEST(AttentionLlamaCpp, ShortUbatchesAreGgmlsPerQueryF16Accumulator) {
  ThreadPool pool(2);
  uint32_t seed = 300;
  // Fewer than 64 queries, up to 600 positions: the f16 running sum matters.
  const Config configs[] = {{1, 0, 1, 4, 4, 64}, {13, 7, 20, 8, 2, 128}, {13, 2, 15, 8, 2, 7},
                            {14, 586, 600, 4, 4, 32}, {1, 543, 544, 8, 1, 128}, {63, 1, 64, 4, 2, 32}};
  for (const Config& cfg : configs) {
    const Case c = make_f16_case(cfg.n_q, cfg.pos0, cfg.n_kv, cfg.n_heads, cfg.n_kv_heads, cfg.head_dim, seed += 10);
    for (Isa isa : {Isa::Scalar, best_isa()}) {
      IsaGuard guard(isa);
      EXPECT_EQ(run_llamacpp(c, pool), ggml_one_chunk(c)) << isa_name(isa) << " " << label(c.s);
    }
    // An f16 accumulator's error, not a different function: the running sum (up to ~S times larger than
    // the output) keeps 11 bits, so over hundreds of positions the output drifts by a few 1e-3 (measured
    // at most 3.5e-3 on these cases for outputs of size ~0.3).
    test::expect_all_close(run_llamacpp(c, pool), oracle(c), 0.0, 8e-3, "vs oracle " + label(c.s));
  }
}

TEST(AttentionLlamaCpp, LongUbatchesAreTiledF32CloseToTheOracle) {
  ThreadPool pool(2);
  uint32_t seed = 400;
  // 64 queries or more: ggml's tiled f32 path; tile edges (64 positions) fall mid-row.
  const Config configs[] = {{64, 0, 64, 4, 4, 32}, {100, 30, 130, 8, 2, 64}, {70, 200, 270, 4, 1, 80}};
  for (const Config& cfg : configs) {
    const Case c = make_f16_case(cfg.n_q, cfg.pos0, cfg.n_kv, cfg.n_heads, cfg.n_kv_heads, cfg.head_dim, seed += 10);
    test::expect_all_close(run_llamacpp(c, pool), oracle(c), 2e-5, 2e-6, "tiled " + label(c.s));
  }
}

TEST(AttentionLlamaCpp, IsaAndThreadCountDoNotChangeTheBits) {
  ThreadPool one(1);
  ThreadPool three(3);
  uint32_t seed = 500;
  const Config configs[] = {{13, 30, 43, 8, 1, 80}, {70, 30, 100, 4, 2, 64}, {130, 0, 130, 4, 4, 32}};
  for (const Config& cfg : configs) {
    const Case c = make_f16_case(cfg.n_q, cfg.pos0, cfg.n_kv, cfg.n_heads, cfg.n_kv_heads, cfg.head_dim, seed += 10);
    std::vector<float> want;
    {
      IsaGuard scalar(Isa::Scalar);
      want = run_llamacpp(c, one);
    }
    for (Isa isa : test::simd_isas()) {
      IsaGuard g(isa);
      EXPECT_EQ(run_llamacpp(c, three), want) << isa_name(isa) << " " << label(c.s);
    }
  }
}

TEST(AttentionLlamaCpp, EncoderModeSeesEveryPosition) {
  ThreadPool pool(2);
  for (int64_t n_q : {5, 70}) {
    Case c = make_f16_case(n_q, 0, n_q, 4, 4, 32, 77);
    c.s.causal = false;
    const std::vector<float> all = run_llamacpp(c, pool);
    // Changing the last position's V changes the first query's output only when it can see it.
    for (int d = 0; d < 32; ++d) c.v[static_cast<size_t>(((n_q - 1) * 4) * 32 + d)] = 4.0f;
    EXPECT_NE(run_llamacpp(c, pool)[0], all[0]) << n_q;
  }
}

TEST(AttentionLlamaCpp, FastF16RoundingEqualsTheConversion) {
  std::vector<attention_detail::LlamaCppRows> tables{attention_detail::llamacpp_rows_portable()};
#if defined(__x86_64__)
  if (isa_supported(Isa::Avx2)) tables.push_back(attention_detail::llamacpp_rows_avx2());
#endif
  for (const auto& t : tables) {
    // Every 257th bit pattern (all exponents, mantissas with every low-bit phase) plus exact f16 ties.
    for (uint64_t u = 0; u <= 0xFFFFFFFFull; u += 257) {
      const float x = std::bit_cast<float>(static_cast<uint32_t>(u));
      if (std::isnan(x)) continue;
      ASSERT_EQ(std::bit_cast<uint32_t>(t.round_f16(x)), std::bit_cast<uint32_t>(f16_round(x))) << x;
    }
    for (uint32_t h = 0; h < 0x7C00; ++h) {  // halfway between consecutive f16 values, both signs
      const float a = f16_to_f32(static_cast<uint16_t>(h));
      const float mid = static_cast<float>((static_cast<double>(a) + f16_to_f32(static_cast<uint16_t>(h + 1))) / 2);
      for (float x : {mid, -mid, std::nextafter(mid, 0.0f), std::nextafter(mid, 1e9f)})
        ASSERT_EQ(std::bit_cast<uint32_t>(t.round_f16(x)), std::bit_cast<uint32_t>(f16_round(x))) << x;
    }
  }
}

TEST(SwigluLlamaCpp, IsSiluTimesUpToTheLastBitsOnEveryIsa) {
  // Gates over the whole useful range, including lanes beyond the polynomial's vectorized range
  // (|x| > 87: exp(-x) overflows or vanishes).
  std::vector<float> gate = test::random_floats(1000, 11, -12.0f, 12.0f);
  gate[3] = -100.0f;
  gate[500] = 95.0f;
  gate[999] = 0.0f;
  const std::vector<float> up = test::random_floats(1000, 12);
  std::vector<float> want;
  {
    IsaGuard scalar(Isa::Scalar);
    want.resize(gate.size());
    swiglu_llamacpp(gate.data(), up.data(), static_cast<int64_t>(gate.size()), want.data());
  }
  for (size_t i = 0; i < gate.size(); ++i) {
    const double x = gate[i];
    const double exact = x / (1.0 + std::exp(-x)) * up[i];
    EXPECT_NEAR(want[i], exact, 2e-6 * std::fabs(exact) + 1e-30) << "x=" << x;
  }
  for (Isa isa : test::simd_isas()) {
    IsaGuard g(isa);
    std::vector<float> got = gate;  // in place, as the decoder calls it
    swiglu_llamacpp(got.data(), up.data(), static_cast<int64_t>(got.size()), got.data());
    EXPECT_EQ(got, want) << isa_name(isa);
  }
}

// llamafile tinyBLAS's F16 x F16 order written out: 16 lanes, lane l an FMA chain over columns l + 16i,
// then _mm512_reduce_add_ps (halves, quarters, (0+2) + (1+3)).
float tinyblas_dot(const std::vector<uint16_t>& w, int64_t r, const std::vector<float>& x, int64_t t, int64_t cols) {
  float acc[16] = {};
  for (int64_t c = 0; c < cols; ++c) {
    const float a = f16_to_f32(w[static_cast<size_t>(r * cols + c)]);
    const float b = f16_round(x[static_cast<size_t>(t * cols + c)]);
    acc[c % 16] = std::fma(a, b, acc[c % 16]);
  }
  float h[8], q[4];
  for (int i = 0; i < 8; ++i) h[i] = acc[i + 8] + acc[i];
  for (int i = 0; i < 4; ++i) q[i] = h[i + 4] + h[i];
  return (q[0] + q[2]) + (q[1] + q[3]);
}

TEST(MatmulF16LlamaCpp, SumsInTinyBlasOrderOnEveryIsa) {
  const int64_t rows = 37, cols = 96, n_tok = 5;
  std::vector<uint16_t> w(static_cast<size_t>(rows * cols));
  const std::vector<float> wf = test::random_floats(rows * cols, 31);
  for (size_t i = 0; i < w.size(); ++i) w[i] = f32_to_f16(wf[i]);
  w[5] = 0x0001;  // a subnormal half weight
  w[6] = 0x8123;
  const std::vector<float> x = test::random_floats(n_tok * cols, 32);
  const WeightMatrix m{DType::F16, reinterpret_cast<const std::byte*>(w.data()), rows, cols};
  std::vector<float> want(static_cast<size_t>(rows * n_tok));
  for (int64_t t = 0; t < n_tok; ++t)
    for (int64_t r = 0; r < rows; ++r) want[static_cast<size_t>(t * rows + r)] = tinyblas_dot(w, r, x, t, cols);
  ThreadPool pool(3);
  for (Isa isa : {Isa::Scalar, best_isa()}) {
    IsaGuard g(isa);
    std::vector<float> got(want.size(), -1.0f);
    matmul_f16_llamacpp(m, x.data(), n_tok, got.data(), rows, pool);
    EXPECT_EQ(got, want) << isa_name(isa);
    // The same products as matmul(), summed in another order.
    std::vector<float> plain(want.size());
    matmul(m, x.data(), n_tok, plain.data(), rows, pool);
    test::expect_all_close(got, plain, 1e-5, 1e-5, "vs matmul");
  }
  const WeightMatrix odd{DType::F16, reinterpret_cast<const std::byte*>(w.data()), 1, 40};
  std::vector<float> out(8);
  EXPECT_THROW(matmul_f16_llamacpp(odd, x.data(), 1, out.data(), 1, pool), Error);  // cols not a multiple of 16
  const WeightMatrix f32{DType::F32, reinterpret_cast<const std::byte*>(wf.data()), 1, 96};
  EXPECT_THROW(matmul_f16_llamacpp(f32, x.data(), 1, out.data(), 1, pool), Error);
}

TEST(AttentionLlamaCpp, RejectsInconsistentShapes) {
  ThreadPool pool(1);
  std::vector<float> buf(1 << 16);
  auto call = [&](AttentionShape s) { attention_llamacpp(buf.data(), buf.data(), buf.data(), buf.data(), s, pool); };
  EXPECT_THROW(call({1, 5, 5, 4, 4, 8, 1.0f}), Error);
  EXPECT_THROW(call({1, 0, 1, 6, 4, 8, 1.0f}), Error);
  EXPECT_THROW(call({1, 0, 1, 4, 4, 512, 1.0f}), Error);  // head_dim beyond the kernel's buffers
  EXPECT_THROW(call({-1, 0, 1, 4, 4, 8, 1.0f}), Error);
  EXPECT_NO_THROW(call({0, 3, 3, 4, 4, 8, 1.0f}));
}

}  // namespace
}  // namespace navee
