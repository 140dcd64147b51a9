// The interleaved GEMMs (src/kernels/gemm_q8.hpp: Q8_0, Q4_0, Q4_K, Q6_K) on every path this CPU runs, against the scalar
// reference kernels: directly (pack + run on odd shapes, extreme quants) and through matmul/matmul_rows.
// The integer block sums are exact and the f32 sum runs over the blocks in the reference's order, so the
// tolerance is a few ulps (the kernels fuse the last multiply-add, the reference does not).

#include <navee/core/thread_pool.hpp>
#include <navee/kernels/matmul.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/quant_blocks.hpp"
#include "kernels/gemm_q8.hpp"
#include "kernels/matmul_test_support.hpp"
#include "kernels/vec_dot.hpp"

namespace navee {
namespace {

using kernels::GemmPath;

std::vector<GemmPath> runnable_paths() {
  std::vector<GemmPath> out;
  for (GemmPath p : {GemmPath::Avx2, GemmPath::Avx512Bw, GemmPath::Avx512Vnni})
    if (kernels::gemm_path_supported(p)) out.push_back(p);
  return out;
}

// Restores NAVEE_GEMM's default (no cap) when a test ends.
struct GemmCapGuard {
  ~GemmCapGuard() { kernels::cap_gemm_path(GemmPath::Avx512Vnni); }
};

DType act_type(DType weight) { return weight == DType::Q4_K || weight == DType::Q6_K ? DType::Q8_K : DType::Q8_0; }

// Activations of n_tok random token rows in the weight type's vec_dot format.
std::vector<std::byte> activations(DType type, int64_t cols, int n_tok, uint32_t seed) {
  const auto x = test::random_normal_floats(static_cast<size_t>(cols * n_tok), seed);
  const size_t row = dtype_row_bytes(act_type(type), cols);
  std::vector<std::byte> a(row * static_cast<size_t>(n_tok));
  for (int t = 0; t < n_tok; ++t) {
    EXPECT_TRUE(quantize_row(act_type(type), x.data() + t * cols, a.data() + row * static_cast<size_t>(t), cols));
  }
  return a;
}

std::vector<float> reference(DType type, int64_t cols, const std::vector<std::byte>& w, int64_t rows,
                             const std::vector<std::byte>& a, int n_tok) {
  kernels::TypeKernels k;
  EXPECT_TRUE(kernels::type_kernels(type, Isa::Scalar, k));
  std::vector<float> out(static_cast<size_t>(rows * n_tok));
  k.dot_tile(cols, w.data(), dtype_row_bytes(type, cols), static_cast<int>(rows), a.data(),
             dtype_row_bytes(act_type(type), cols), n_tok, out.data(), rows);
  return out;
}

// Packs and runs the GEMM group by group, as matmul does, with a poisoned output for unwritten slots.
std::vector<float> run_direct(const kernels::Q8Gemm& g, int64_t cols, const std::vector<std::byte>& w, int64_t rows,
                              size_t w_stride, const std::vector<std::byte>& a, int n_tok) {
  std::vector<float> out(static_cast<size_t>(rows * n_tok), NAN);
  std::vector<std::byte> packed(g.packed_bytes(cols));
  std::vector<const std::byte*> ptrs(static_cast<size_t>(g.rows));
  for (int64_t r0 = 0; r0 < rows; r0 += g.rows) {
    const int n_rows = static_cast<int>(std::min<int64_t>(g.rows, rows - r0));
    for (int i = 0; i < n_rows; ++i) ptrs[static_cast<size_t>(i)] = w.data() + static_cast<size_t>(r0 + i) * w_stride;
    g.pack(cols, ptrs.data(), n_rows, packed.data());
    g.run(cols, packed.data(), n_rows, a.data(), dtype_row_bytes(g.act_type, cols), n_tok, out.data() + r0, rows);
  }
  return out;
}

void expect_close(const std::vector<float>& got, const std::vector<float>& want, const std::string& what) {
  double scale = 0.0;
  for (float v : want) scale = std::max(scale, static_cast<double>(std::fabs(v)));
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    ASSERT_NEAR(got[i], want[i], 1e-6 * (scale + 1.0)) << what << " at " << i;
  }
}

TEST(GemmQ8, EveryPathMatchesTheScalarReference) {
  const auto paths = runnable_paths();
  if (paths.empty()) GTEST_SKIP() << "no GEMM path on this CPU/build (NEON and scalar keep the vec_dot kernels)";
  uint32_t seed = 1;
  for (DType type : {DType::Q8_0, DType::Q4_0, DType::Q4_K, DType::Q6_K}) {
    for (int64_t rows : {1, 7, 8, 9, 16, 17, 40}) {
      for (int64_t blocks : {1, 3}) {
        const int64_t cols = dtype_info(type).block_elems * blocks;
        const auto w = test::random_weights(type, rows, cols, seed++);
        for (int n_tok : {1, 3, 8, 13}) {
          const auto a = activations(type, cols, n_tok, seed++);
          const auto want = reference(type, cols, w, rows, a, n_tok);
          for (GemmPath p : paths) {
            kernels::Q8Gemm g;
            ASSERT_TRUE(kernels::q8_gemm(type, p, g)) << kernels::gemm_path_name(p);
            const auto got = run_direct(g, cols, w, rows, dtype_row_bytes(type, cols), a, n_tok);
            expect_close(got, want,
                         std::string(dtype_name(type)) + " " + kernels::gemm_path_name(p) + " rows " +
                             std::to_string(rows) + " blocks " + std::to_string(blocks) + " tokens " +
                             std::to_string(n_tok));
          }
        }
      }
    }
  }
}

// Extreme quants: -128 weights (an untrusted file may hold them) against +-127 activations, where an
// int16 pair sum would saturate if the kernel's sign handling were wrong. With unit scales every output
// is an integer the float sum holds exactly.
TEST(GemmQ8, ExtremeQuantsGiveExactIntegerSums) {
  const auto paths = runnable_paths();
  if (paths.empty()) GTEST_SKIP() << "no GEMM path on this CPU/build";
  constexpr int64_t rows = 19, cols = 64;
  constexpr int n_tok = 5;
  std::vector<std::byte> w(dtype_row_bytes(DType::Q8_0, cols) * rows), a(dtype_row_bytes(DType::Q8_0, cols) * n_tok);
  auto* wb = reinterpret_cast<blocks::block_q8_0*>(w.data());
  auto* ab = reinterpret_cast<blocks::block_q8_0*>(a.data());
  const uint16_t one = f32_to_f16(1.0f);
  for (int64_t b = 0; b < rows * cols / 32; ++b) {
    wb[b].d = one;
    for (int j = 0; j < 32; ++j) wb[b].qs[j] = static_cast<int8_t>((b + j) % 3 == 0 ? 127 : -128);
  }
  for (int64_t b = 0; b < n_tok * cols / 32; ++b) {
    ab[b].d = one;
    for (int j = 0; j < 32; ++j) ab[b].qs[j] = static_cast<int8_t>((b + j) % 2 == 0 ? -127 : 127);
  }
  std::vector<float> want(static_cast<size_t>(rows * n_tok));
  for (int t = 0; t < n_tok; ++t) {
    for (int64_t r = 0; r < rows; ++r) {
      int64_t sum = 0;
      for (int64_t c = 0; c < cols; ++c) sum += wb[r * 2 + c / 32].qs[c % 32] * ab[t * 2 + c / 32].qs[c % 32];
      want[static_cast<size_t>(t * rows + r)] = static_cast<float>(sum);
    }
  }
  for (GemmPath p : paths) {
    kernels::Q8Gemm g;
    ASSERT_TRUE(kernels::q8_gemm(DType::Q8_0, p, g));
    EXPECT_EQ(run_direct(g, cols, w, rows, dtype_row_bytes(DType::Q8_0, cols), a, n_tok), want)
        << kernels::gemm_path_name(p);
  }
}

// Through the public API: every GEMM path (capped in turn) against the scalar ISA, for matmul and for
// matmul_rows, which must give the same numbers as the same rows of matmul.
TEST(GemmQ8, MatmulTakesEveryPathAndMatmulRowsAgrees) {
  const auto paths = runnable_paths();
  if (paths.empty()) GTEST_SKIP() << "no GEMM path on this CPU/build";
  test::IsaGuard isa_guard;
  GemmCapGuard cap_guard;
  uint32_t seed = 50;
  for (DType type : {DType::Q8_0, DType::Q4_0, DType::Q4_K, DType::Q6_K}) {
    const int64_t rows = 37, cols = dtype_info(type).block_elems == 256 ? 512 : 96, n_tok = 11;
    const auto data = test::random_weights(type, rows, cols, seed++);
    const WeightMatrix w{type, data.data(), rows, cols};
    const auto x = test::random_normal_floats(static_cast<size_t>(cols * n_tok), seed++);
    ThreadPool pool(2);
    std::vector<float> want(static_cast<size_t>(rows * n_tok));
    force_isa(Isa::Scalar);
    matmul(w, x.data(), n_tok, want.data(), rows, pool);
    force_isa(best_isa());
    for (GemmPath p : paths) {
      kernels::cap_gemm_path(p);
      // Avx512Vnni is reached through Isa::Avx512, the others through Isa::Avx2.
      force_isa(p == GemmPath::Avx512Vnni ? Isa::Avx512 : Isa::Avx2);
      ASSERT_EQ(kernels::gemm_path(active_isa()), p);
      std::vector<float> got(want.size(), NAN);
      matmul(w, x.data(), n_tok, got.data(), rows, pool);
      expect_close(got, want, std::string(dtype_name(type)) + " matmul " + kernels::gemm_path_name(p));
      const std::vector<int32_t> ids = {36, 0, 5, 5, 17, 8, 9, 1, 2, 30, 31};
      const int64_t stride = 13;
      std::vector<float> sel(static_cast<size_t>(stride * n_tok), 123.0f);
      matmul_rows(w, ids, x.data(), n_tok, sel.data(), stride, pool);
      for (int64_t t = 0; t < n_tok; ++t) {
        for (size_t i = 0; i < ids.size(); ++i) {
          ASSERT_EQ(sel[static_cast<size_t>(t * stride) + i], got[static_cast<size_t>(t * rows + ids[i])])
              << dtype_name(type) << " " << kernels::gemm_path_name(p) << " token " << t << " id " << ids[i];
        }
        ASSERT_EQ(sel[static_cast<size_t>(t * stride) + ids.size()], 123.0f) << "wrote past the ids";
      }
    }
  }
}

}  // namespace
}  // namespace navee
