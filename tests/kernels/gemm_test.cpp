// The packed GEMM (gemm.hpp) on every path this CPU runs (scalar policy, AVX2, AVX-512F) against a plain
// scalar loop: the activations rounded as ggml rounds them (act_quant_*_as_f32), then one std::fma chain
// per output over the columns in order. The kernels promise exactly that chain, so the comparison is
// bitwise, over shapes that leave partial micro-tiles, partial kc blocks and partial thread blocks.

#include <navee/core/dtype.hpp>
#include <navee/core/error.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/kernels/gemm.hpp>
#include <navee/kernels/matmul.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "kernels/act_quant.hpp"
#include "kernels/gemm_kernel.hpp"

namespace navee {
namespace {

using kernels::GemmKernels;

struct NamedKernels {
  std::string name;
  GemmKernels k;
};

std::vector<NamedKernels> gemm_paths() {
  std::vector<NamedKernels> out = {{"scalar", kernels::gemm_kernels_scalar()}};
#if defined(__x86_64__)
  const CpuFeatures& f = cpu_features();
  if (f.avx2 && f.fma && f.f16c) out.push_back({"avx2", kernels::gemm_kernels_avx2()});
  if (f.avx512f && f.avx512bw && f.avx512vl && f.avx512dq && f.fma && f.f16c)
    out.push_back({"avx512", kernels::gemm_kernels_avx512()});
#endif
  return out;
}

std::vector<float> gemm_test_floats(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> dist(0.0f, 1.0f);
  std::vector<float> v(n);
  for (auto& x : v) x = dist(rng);
  return v;
}

struct Weights {
  DType type;
  int64_t rows, cols;
  std::vector<std::byte> bytes;
  std::vector<float> values;  // the same weights as f32
  WeightMatrix matrix() const { return {type, bytes.data(), rows, cols}; }
};

Weights make_weights(DType type, int64_t rows, int64_t cols, uint32_t seed) {
  Weights w{type, rows, cols, std::vector<std::byte>(dtype_row_bytes(type, cols) * static_cast<size_t>(rows)), {}};
  w.values = gemm_test_floats(static_cast<size_t>(rows * cols), seed);
  for (size_t i = 0; i < w.values.size(); ++i) {
    if (type == DType::F32) {
      std::memcpy(w.bytes.data() + 4 * i, &w.values[i], 4);
      continue;
    }
    const uint16_t h = type == DType::F16 ? f32_to_f16(w.values[i]) : f32_to_bf16(w.values[i]);
    std::memcpy(w.bytes.data() + 2 * i, &h, 2);
    w.values[i] = type == DType::F16 ? f16_to_f32(h) : bf16_to_f32(h);
  }
  return w;
}

std::vector<float> rounded(DType type, const std::vector<float>& x) {
  std::vector<float> out(x.size());
  const auto n = static_cast<int64_t>(x.size());
  if (type == DType::F16) kernels::act_quant_f16_as_f32(x.data(), out.data(), n);
  else if (type == DType::BF16) kernels::act_quant_bf16_as_f32(x.data(), out.data(), n);
  else out = x;
  return out;
}

// out[t * stride + r] = fma chain over c of W[r][c] * round(x[t][c]).
std::vector<float> reference(const Weights& w, const std::vector<float>& x, int64_t n_tokens, int64_t stride) {
  const auto xr = rounded(w.type, x);
  std::vector<float> out(static_cast<size_t>(n_tokens * stride), -7.0f);
  for (int64_t t = 0; t < n_tokens; ++t)
    for (int64_t r = 0; r < w.rows; ++r) {
      float acc = 0.0f;
      for (int64_t c = 0; c < w.cols; ++c)
        acc = std::fma(w.values[static_cast<size_t>(r * w.cols + c)], xr[static_cast<size_t>(t * w.cols + c)], acc);
      out[static_cast<size_t>(t * stride + r)] = acc;
    }
  return out;
}

TEST(Gemm, EveryPathGivesTheScalarFmaChainBitForBit) {
  struct Shape {
    int64_t n_tokens, rows, cols;
  };
  // Partial token panels (MR 4/6/12), partial output tiles (NR 4/16/32) and blocks (128 outputs), kc
  // blocks of 128/256/1024 columns with a remainder, columns not a multiple of the vector width.
  const Shape shapes[] = {{1, 1, 1}, {5, 17, 15}, {13, 33, 16}, {37, 130, 300}, {25, 160, 1030}};
  ThreadPool one(1), three(3);
  for (const auto& path : gemm_paths()) {
    for (DType type : {DType::F16, DType::BF16, DType::F32}) {
      uint32_t seed = 1;
      for (const Shape& s : shapes) {
        const Weights w = make_weights(type, s.rows, s.cols, seed++);
        const auto x = gemm_test_floats(static_cast<size_t>(s.n_tokens * s.cols), seed++);
        const int64_t stride = s.rows + 3;  // out_stride wider than the outputs: the gap stays untouched
        const auto want = reference(w, x, s.n_tokens, stride);
        for (ThreadPool* pool : {&one, &three}) {
          std::vector<float> got(want.size(), -7.0f);
          kernels::gemm_with(path.k, w.matrix(), x.data(), s.n_tokens, got.data(), stride, *pool);
          for (size_t i = 0; i < want.size(); ++i)
            ASSERT_EQ(std::bit_cast<uint32_t>(got[i]), std::bit_cast<uint32_t>(want[i]))
                << path.name << " " << dtype_name(type) << " " << s.n_tokens << "x" << s.rows << "x" << s.cols
                << " threads " << pool->size() << " token " << i / static_cast<size_t>(stride) << " output "
                << i % static_cast<size_t>(stride) << ": " << got[i] << " vs " << want[i];
        }
      }
    }
  }
}

TEST(Gemm, ActivationRoundingMatchesGgmlOnEdgeValues) {
  // Ties, f16 subnormals and overflow, bf16 ties and NaN: pack_a must round exactly as act_quant does.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> x = {1.0f + 1.0f / 2048, 1.0f + 3.0f / 2048, 6.0e-8f, 3.0e-5f, -7.0e4f, 65519.0f, 65520.0f,
                          1.0f + 1.0f / 256, 1.0f + 3.0f / 256, -0.0f, 1e-40f, 3.4e38f, nan, 2.5f, -1.75f, 0.1f};
  for (int i = 0; i < 16; ++i) x.push_back(static_cast<float>(i) * 0.37f - 3.0f);
  const auto n = static_cast<int64_t>(x.size());
  for (const auto& path : gemm_paths()) {
    for (auto [r, type] : {std::pair{kernels::ActRounding::F16, DType::F16}, std::pair{kernels::ActRounding::Bf16, DType::BF16}}) {
      const auto want = rounded(type, x);
      std::vector<float> packed(static_cast<size_t>(n * path.k.mr));
      path.k.pack_a(x.data(), n, 1, n, r, packed.data());
      for (int64_t k = 0; k < n; ++k) {
        const float got = packed[static_cast<size_t>(k * path.k.mr)];
        if (std::isnan(want[static_cast<size_t>(k)])) {
          EXPECT_TRUE(std::isnan(got)) << path.name << " " << k;
          continue;
        }
        EXPECT_EQ(std::bit_cast<uint32_t>(got), std::bit_cast<uint32_t>(want[static_cast<size_t>(k)]))
            << path.name << " " << dtype_name(type) << " x = " << x[static_cast<size_t>(k)];
        for (int m = 1; m < path.k.mr; ++m) EXPECT_EQ(packed[static_cast<size_t>(k * path.k.mr + m)], 0.0f);
      }
    }
  }
}

TEST(Gemm, AgreesWithMatmulAndFallsBackForOtherTypes) {
  ThreadPool pool(2);
  const Weights w = make_weights(DType::F16, 70, 256, 11);
  const int64_t n = 40;
  const auto x = gemm_test_floats(static_cast<size_t>(n * w.cols), 12);
  std::vector<float> a(static_cast<size_t>(n * w.rows)), b(a.size());
  gemm(w.matrix(), x.data(), n, a.data(), w.rows, pool);
  matmul(w.matrix(), x.data(), n, b.data(), w.rows, pool);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-4f * (1.0f + std::fabs(b[i]))) << i;

  // Q8_0 is not a dense type: gemm() hands it to matmul(), gemm_with refuses it by name.
  std::vector<std::byte> q(dtype_row_bytes(DType::Q8_0, 64) * 4);
  const WeightMatrix wq{DType::Q8_0, q.data(), 4, 64};
  EXPECT_FALSE(gemm_packed_path(wq, 100));
  std::vector<float> xq(64 * 20, 0.5f), oq(4 * 20);
  EXPECT_NO_THROW(gemm(wq, xq.data(), 20, oq.data(), 4, pool));
  try {
    kernels::gemm_with(kernels::gemm_kernels_scalar(), wq, xq.data(), 20, oq.data(), 4, pool);
    FAIL() << "Q8_0 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("q8_0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gemm(w.matrix(), x.data(), n, a.data(), w.rows - 1, pool), Error);  // out_stride too small
}

// The bf16 pair kernel (vdpbf16ps) against a double-precision sum of the same bf16 products: both
// operands rounded to bf16 (F16 weights through f32), f32 accumulation. The instruction's adds are f32
// roundings in its own order, so the bound is f32 rounding of the sum of |products|, not bits.
TEST(Gemm, Bf16PairKernelSumsTheBf16ProductsOnEveryShape) {
#if defined(__x86_64__)
  if (active_isa() != Isa::Avx512) GTEST_SKIP() << "this CPU has no AVX-512 BF16 (vdpbf16ps): nothing to run";
  const GemmKernels k = kernels::gemm_kernels_avx512_bf16();
  ASSERT_EQ(k.k_pack, 2);
  struct Shape {
    int64_t n_tokens, rows, cols;
  };
  // Odd columns (a half-empty last pair), kc blocks of 256 columns with a remainder, partial tiles.
  const Shape shapes[] = {{1, 1, 1}, {5, 17, 15}, {13, 33, 32}, {37, 130, 301}, {25, 160, 1030}};
  ThreadPool one(1), three(3);
  for (DType type : {DType::BF16, DType::F16}) {
    uint32_t seed = 100;
    for (const Shape& s : shapes) {
      const Weights w = make_weights(type, s.rows, s.cols, seed++);
      const auto x = gemm_test_floats(static_cast<size_t>(s.n_tokens * s.cols), seed++);
      const auto xr = rounded(DType::BF16, x);
      const int64_t stride = s.rows + 3;
      for (ThreadPool* pool : {&one, &three}) {
        std::vector<float> got(static_cast<size_t>(s.n_tokens * stride), -7.0f);
        kernels::gemm_with(k, w.matrix(), x.data(), s.n_tokens, got.data(), stride, *pool);
        for (int64_t t = 0; t < s.n_tokens; ++t) {
          for (int64_t r = 0; r < s.rows; ++r) {
            double sum = 0.0, mag = 0.0;
            for (int64_t c = 0; c < s.cols; ++c) {
              const float wv = bf16_to_f32(f32_to_bf16(w.values[static_cast<size_t>(r * s.cols + c)]));
              const double p = static_cast<double>(wv) * xr[static_cast<size_t>(t * s.cols + c)];
              sum += p;
              mag += std::fabs(p);
            }
            const float g = got[static_cast<size_t>(t * stride + r)];
            ASSERT_NEAR(g, sum, 1e-6 * mag + 1e-30)
                << dtype_name(type) << " " << s.n_tokens << "x" << s.rows << "x" << s.cols << " threads "
                << pool->size() << " token " << t << " output " << r;
          }
          for (int64_t r = s.rows; r < stride; ++r) ASSERT_EQ(got[static_cast<size_t>(t * stride + r)], -7.0f);
        }
      }
    }
  }
#else
  GTEST_SKIP() << "x86-64 only";
#endif
}

// Which kernel gemm() takes: the pair kernel for BF16 weights at either precision and for F16 weights at
// Bf16 only, where the CPU has AVX-512 BF16; F32 weights never.
TEST(Gemm, PrecisionSelectsThePairKernelOnlyWhereAsked) {
  const bool has = active_isa() == Isa::Avx512;
  EXPECT_EQ(gemm_runs_bf16(DType::BF16, GemmPrecision::Exact), has);
  EXPECT_EQ(gemm_runs_bf16(DType::BF16, GemmPrecision::Bf16), has);
  EXPECT_FALSE(gemm_runs_bf16(DType::F16, GemmPrecision::Exact));
  EXPECT_EQ(gemm_runs_bf16(DType::F16, GemmPrecision::Bf16), has);
  EXPECT_FALSE(gemm_runs_bf16(DType::F32, GemmPrecision::Bf16));
  EXPECT_FALSE(gemm_runs_bf16(DType::Q8_0, GemmPrecision::Bf16));

  // gemm() at Bf16 on F16 weights: within bf16 rounding of Exact, and equal to it where there is no pair
  // kernel (the precision is a permission, not a rounding of its own).
  ThreadPool pool(2);
  const Weights w = make_weights(DType::F16, 70, 256, 21);
  const int64_t n = 40;
  const auto x = gemm_test_floats(static_cast<size_t>(n * w.cols), 22);
  std::vector<float> exact(static_cast<size_t>(n * w.rows)), fast(exact.size());
  gemm(w.matrix(), x.data(), n, exact.data(), w.rows, pool);
  gemm(w.matrix(), x.data(), n, fast.data(), w.rows, pool, GemmPrecision::Bf16);
  double max_diff = 0.0;
  for (size_t i = 0; i < exact.size(); ++i) {
    max_diff = std::max(max_diff, static_cast<double>(std::fabs(exact[i] - fast[i])));
    // 256 products of N(0,1) values, each off by up to 2^-8 of itself after both roundings: sums off by
    // about 0.05 (measured max 0.11), against outputs of about 16.
    EXPECT_NEAR(fast[i], exact[i], 0.3) << i;
  }
  if (has)
    EXPECT_GT(max_diff, 0.0) << "the pair kernel ran the f16 products exactly: it did not run";
  else
    EXPECT_EQ(max_diff, 0.0);
}

}  // namespace
}  // namespace navee
