// Every SIMD path against the scalar reference kernels, through the public matmul API, for every weight
// type and odd shapes. The integer sums are exact in both; only the f32 accumulation order differs, so
// the tolerance is a few ulps of the sum of |terms| — far below what a wrong index or scale would give.

#include <navee/core/thread_pool.hpp>
#include <navee/kernels/matmul.hpp>

#include <gtest/gtest.h>

#include <cmath>

#include "kernels/matmul_test_support.hpp"

namespace navee {
namespace {

using test::IsaGuard;

struct Shape {
  int64_t rows, blocks, n_tokens;
};

std::vector<float> run_matmul(const WeightMatrix& w, const std::vector<float>& x, int64_t n_tokens, int threads) {
  ThreadPool pool(threads);
  std::vector<float> out(static_cast<size_t>(w.rows * n_tokens), -1.0f);
  matmul(w, x.data(), n_tokens, out.data(), w.rows, pool);
  return out;
}

const std::vector<Shape>& odd_shapes() {
  static const std::vector<Shape> shapes = {{1, 1, 1}, {3, 2, 2}, {17, 3, 5}, {67, 1, 9}, {5, 9, 1}, {33, 4, 4}};
  return shapes;
}

int64_t block_cols(DType type) {
  const int64_t b = dtype_info(type).block_elems;
  return b == 1 ? 32 : b;  // plain types: "blocks" of 32 so that SIMD tails get exercised with +1
}

TEST(MatmulIsa, SimdMatchesScalarForEveryType) {
  IsaGuard guard;
  const auto isas = test::simd_isas();
  if (isas.empty()) GTEST_SKIP() << "no SIMD path on this CPU/build";
  uint32_t seed = 1;
  for (DType type : test::all_weight_types()) {
    for (const Shape& s : odd_shapes()) {
      // Plain types also get a column count that is not a multiple of the vector width.
      const int64_t cols = s.blocks * block_cols(type) + (dtype_info(type).block_elems == 1 ? 3 : 0);
      const auto data = test::random_weights(type, s.rows, cols, seed++);
      const WeightMatrix w{type, data.data(), s.rows, cols};
      const auto x = test::random_normal_floats(static_cast<size_t>(cols * s.n_tokens), seed++);
      force_isa(Isa::Scalar);
      const auto ref = run_matmul(w, x, s.n_tokens, 1);
      double scale = 0.0;
      for (float v : ref) scale = std::max(scale, static_cast<double>(std::fabs(v)));
      for (Isa isa : isas) {
        force_isa(isa);
        ASSERT_EQ(active_isa(), isa);
        const auto got = run_matmul(w, x, s.n_tokens, 2);
        for (size_t i = 0; i < ref.size(); ++i) {
          ASSERT_NEAR(got[i], ref[i], 2e-5 * (scale + 1.0) + 2e-6 * std::fabs(ref[i]))
              << dtype_name(type) << " " << isa_name(isa) << " rows " << s.rows << " cols " << cols << " tokens "
              << s.n_tokens << " at " << i;
        }
      }
    }
  }
}

TEST(MatmulIsa, ThreadCountsGiveIdenticalResults) {
  IsaGuard guard;
  std::vector<Isa> isas = test::simd_isas();
  isas.push_back(Isa::Scalar);
  uint32_t seed = 100;
  for (Isa isa : isas) {
    force_isa(isa);
    for (DType type : {DType::Q4_K, DType::Q6_K, DType::Q8_0, DType::F16, DType::Q4_0, DType::Q5_K}) {
      const int64_t rows = 67, cols = 2 * block_cols(type), n_tokens = 9;
      const auto data = test::random_weights(type, rows, cols, seed++);
      const WeightMatrix w{type, data.data(), rows, cols};
      const auto x = test::random_normal_floats(static_cast<size_t>(cols * n_tokens), seed++);
      const auto one = run_matmul(w, x, n_tokens, 1);
      for (int threads : {2, 3}) {
        EXPECT_EQ(run_matmul(w, x, n_tokens, threads), one)
            << dtype_name(type) << " " << isa_name(isa) << " threads " << threads;
      }
    }
  }
}

TEST(MatmulIsa, MatmulRowsEqualsTheSameRowsOfMatmul) {
  IsaGuard guard;
  std::vector<Isa> isas = test::simd_isas();
  isas.push_back(Isa::Scalar);
  uint32_t seed = 200;
  for (Isa isa : isas) {
    force_isa(isa);
    for (DType type : test::all_weight_types()) {
      const int64_t rows = 17, cols = 2 * block_cols(type), n_tokens = 5;
      const auto data = test::random_weights(type, rows, cols, seed++);
      const WeightMatrix w{type, data.data(), rows, cols};
      const auto x = test::random_normal_floats(static_cast<size_t>(cols * n_tokens), seed++);
      const auto full = run_matmul(w, x, n_tokens, 2);
      const std::vector<int32_t> ids = {16, 0, 3, 3, 9};
      const int64_t stride = 7;  // wider than the id list: the stride must be honoured
      std::vector<float> out(static_cast<size_t>(stride * n_tokens), 123.0f);
      ThreadPool pool(3);
      matmul_rows(w, ids, x.data(), n_tokens, out.data(), stride, pool);
      for (int64_t t = 0; t < n_tokens; ++t) {
        for (size_t i = 0; i < ids.size(); ++i) {
          EXPECT_EQ(out[static_cast<size_t>(t * stride) + i], full[static_cast<size_t>(t * rows + ids[i])])
              << dtype_name(type) << " " << isa_name(isa) << " token " << t << " id " << ids[i];
        }
        EXPECT_EQ(out[static_cast<size_t>(t * stride) + 5], 123.0f) << "wrote past the ids";
      }
    }
  }
}

}  // namespace
}  // namespace navee
