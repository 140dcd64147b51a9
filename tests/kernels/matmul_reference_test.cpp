// The scalar reference kernels against "dequantize the weights, multiply in f32" (the core reference
// dequantizer). The difference is the activation rounding ggml does before integer products: at most half
// a quantization step of the activation block per element, plus the f16 rounding of the block scales.
// The bound below is derived from that, not fitted, so a wrong scale, offset or bit order fails it.

#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/kernels/matmul.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "kernels/matmul_test_support.hpp"

namespace navee {
namespace {

// Elements per activation scale and the relative rounding of plain activation/scale formats.
struct ActRounding {
  int64_t block;      // 0: no integer rounding (float activations)
  double rel;         // relative rounding of values / scales
};

ActRounding act_rounding(DType type) {
  switch (type) {
    case DType::F32: return {0, 1e-6};
    case DType::F16: return {0, 1e-3};
    case DType::BF16: return {0, 4e-3};
    case DType::Q2_K: case DType::Q3_K: case DType::Q4_K: case DType::Q5_K: case DType::Q6_K: return {256, 1e-3};
    default: return {32, 1e-3};
  }
}

TEST(MatmulReference, ScalarMatchesDequantizedDotWithinActivationRounding) {
  test::IsaGuard guard;
  force_isa(Isa::Scalar);
  ThreadPool pool(2);
  uint32_t seed = 7;
  for (DType type : test::all_weight_types()) {
    const int64_t blk = dtype_info(type).block_elems == 1 ? 32 : dtype_info(type).block_elems;
    for (int64_t blocks : {1, 3}) {
      const int64_t rows = 17, cols = blocks * blk, n_tokens = 5;
      const auto data = test::random_weights(type, rows, cols, seed++);
      const WeightMatrix w{type, data.data(), rows, cols};
      const auto x = test::random_normal_floats(static_cast<size_t>(cols * n_tokens), seed++);
      std::vector<float> out(static_cast<size_t>(rows * n_tokens));
      matmul(w, x.data(), n_tokens, out.data(), rows, pool);

      const ActRounding ar = act_rounding(type);
      std::vector<float> wr(static_cast<size_t>(cols));
      for (int64_t r = 0; r < rows; ++r) {
        weight_row(w, r, wr.data());
        for (int64_t t = 0; t < n_tokens; ++t) {
          const float* xt = x.data() + t * cols;
          double exact = 0.0, bound = 1e-5;
          const int64_t ab = ar.block == 0 ? 32 : ar.block;
          for (int64_t b0 = 0; b0 < cols; b0 += ab) {
            double amax = 0.0, wmax = 0.0, sum_w = 0.0, sum_x = 0.0;
            for (int64_t c = b0; c < b0 + ab && c < cols; ++c) {
              exact += static_cast<double>(wr[c]) * xt[c];
              amax = std::max(amax, static_cast<double>(std::fabs(xt[c])));
              wmax = std::max(wmax, static_cast<double>(std::fabs(wr[c])));
              sum_w += std::fabs(wr[c]);
              sum_x += std::fabs(xt[c]);
            }
            if (ar.block != 0) bound += sum_w * 0.5 * amax / 127.0;
            bound += ar.rel * wmax * sum_x;
          }
          EXPECT_NEAR(out[static_cast<size_t>(t * rows + r)], exact, bound)
              << dtype_name(type) << " cols " << cols << " row " << r << " token " << t;
        }
      }
    }
  }
}

TEST(MatmulReference, WeightRowIsTheDequantizedRow) {
  uint32_t seed = 50;
  for (DType type : test::all_weight_types()) {
    const int64_t cols = 2 * std::max<int64_t>(32, dtype_info(type).block_elems), rows = 3;
    const auto data = test::random_weights(type, rows, cols, seed++);
    const WeightMatrix w{type, data.data(), rows, cols};
    std::vector<float> got(static_cast<size_t>(cols)), want(static_cast<size_t>(cols));
    weight_row(w, 2, got.data());
    dequantize_row(type, data.data() + 2 * w.row_bytes(), want.data(), cols);
    EXPECT_EQ(got, want) << dtype_name(type);
    EXPECT_THROW(weight_row(w, 3, got.data()), Error);
    EXPECT_THROW(weight_row(w, -1, got.data()), Error);
  }
}

void expect_error_naming(const std::function<void()>& fn, const std::string& a, const std::string& b) {
  try {
    fn();
    ADD_FAILURE() << "no error (expected one naming " << a << " and " << b << ")";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(a), std::string::npos) << msg;
    EXPECT_NE(msg.find(b), std::string::npos) << msg;
  }
}

TEST(MatmulReference, RejectsUnsupportedTypesAndRaggedRows) {
  ThreadPool pool(1);
  std::vector<std::byte> data(4096);
  std::vector<float> x(512), out(64);
  expect_error_naming([&] { matmul({DType::Q8_K, data.data(), 1, 256}, x.data(), 1, out.data(), 1, pool); }, "q8_K",
                      "256");
  expect_error_naming([&] { matmul({DType::I8, data.data(), 1, 64}, x.data(), 1, out.data(), 1, pool); }, "i8", "64");
  expect_error_naming([&] { matmul({DType::Q4_K, data.data(), 1, 200}, x.data(), 1, out.data(), 1, pool); }, "q4_K",
                      "200");
  expect_error_naming([&] { matmul({DType::Q8_0, data.data(), 2, 48}, x.data(), 1, out.data(), 2, pool); }, "q8_0",
                      "48");
  const std::vector<int32_t> bad = {0, 5};
  expect_error_naming([&] { matmul_rows({DType::Q8_0, data.data(), 2, 32}, bad, x.data(), 1, out.data(), 2, pool); },
                      "5", "2 rows");
  expect_error_naming([&] { matmul({static_cast<DType>(77), data.data(), 1, 32}, x.data(), 1, out.data(), 1, pool); },
                      "77", "32");
}

}  // namespace
}  // namespace navee
