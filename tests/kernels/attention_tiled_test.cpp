// Tiled full attention (attention_tiled.hpp) on every GEMM path this CPU runs (scalar policy, AVX2,
// AVX-512F) against softmax(scale q k^T) v evaluated directly in double precision: sequences that leave a
// partial K/V tile and a partial query block, grouped heads, and one large score that tests the online
// rescaling. Through the public entry point it must also agree with attention() for the same shape.

#include <navee/core/error.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/kernels/attention_tiled.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/kernels/ops.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "kernels/gemm_kernel.hpp"

namespace navee {
namespace {

std::vector<float> tiled_test_floats(size_t n, uint32_t seed, float scale) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> dist(0.0f, scale);
  std::vector<float> v(n);
  for (auto& x : v) x = dist(rng);
  return v;
}

std::vector<double> direct_attention(const std::vector<float>& q, const std::vector<float>& k,
                                     const std::vector<float>& v, const AttentionShape& s) {
  const int64_t hd = s.head_dim, qs = s.n_heads * hd, ks = s.n_kv_heads * hd, group = s.n_heads / s.n_kv_heads;
  std::vector<double> out(static_cast<size_t>(s.n_q * qs));
  std::vector<double> w(static_cast<size_t>(s.n_kv));
  for (int64_t h = 0; h < s.n_heads; ++h) {
    const int64_t kh = h / group;
    for (int64_t i = 0; i < s.n_q; ++i) {
      double mx = -1e300, sum = 0;
      for (int64_t j = 0; j < s.n_kv; ++j) {
        double d = 0;
        for (int64_t c = 0; c < hd; ++c) d += double(q[size_t(i * qs + h * hd + c)]) * k[size_t(j * ks + kh * hd + c)];
        w[size_t(j)] = d * s.scale;
        mx = std::max(mx, w[size_t(j)]);
      }
      for (auto& x : w) sum += (x = std::exp(x - mx));
      for (int64_t c = 0; c < hd; ++c) {
        double acc = 0;
        for (int64_t j = 0; j < s.n_kv; ++j) acc += w[size_t(j)] * v[size_t(j * ks + kh * hd + c)];
        out[size_t(i * qs + h * hd + c)] = acc / sum;
      }
    }
  }
  return out;
}

AttentionShape full_shape(int64_t n, int heads, int kv_heads, int hd) {
  AttentionShape s;
  s.n_q = n;
  s.n_kv = n;
  s.n_heads = heads;
  s.n_kv_heads = kv_heads;
  s.head_dim = hd;
  s.scale = 1.0f / std::sqrt(static_cast<float>(hd));
  s.causal = false;
  return s;
}

TEST(AttentionTiled, EveryPathMatchesDirectSoftmax) {
  std::vector<std::pair<std::string, kernels::GemmKernels>> paths = {{"scalar", kernels::gemm_kernels_scalar()}};
#if defined(__x86_64__)
  const CpuFeatures& f = cpu_features();
  if (f.avx2 && f.fma && f.f16c) paths.emplace_back("avx2", kernels::gemm_kernels_avx2());
  if (f.avx512f && f.avx512bw && f.avx512vl && f.avx512dq && f.fma && f.f16c)
    paths.emplace_back("avx512", kernels::gemm_kernels_avx512());
#endif
  ThreadPool pool(3);
  struct Case {
    int64_t n;
    int heads, kv_heads, hd;
  };
  // 70 and 131 positions: partial 64-position tiles and partial query blocks; 4 heads over 2 KV heads;
  // head_dim 72 (SigLIP-so400m) and 40: output columns past the last whole micro-tile.
  for (const Case c : {Case{70, 2, 2, 64}, Case{131, 4, 2, 32}, Case{5, 1, 1, 64}, Case{93, 3, 3, 72}, Case{40, 2, 1, 40}}) {
    const AttentionShape s = full_shape(c.n, c.heads, c.kv_heads, c.hd);
    const size_t nq = size_t(c.n * c.heads * c.hd), nk = size_t(c.n * c.kv_heads * c.hd);
    auto q = tiled_test_floats(nq, 1, 1.0f), k = tiled_test_floats(nk, 2, 1.0f), v = tiled_test_floats(nk, 3, 1.0f);
    // One query/key pair far above the rest: a late tile raises the running maximum by ~40.
    for (int d = 0; d < c.hd; ++d) {
      q[size_t(d)] = 2.0f;
      k[size_t((c.n - 1) * c.kv_heads * c.hd + d)] = 2.5f;
    }
    const auto want = direct_attention(q, k, v, s);
    for (const auto& [name, kn] : paths) {
      ASSERT_TRUE(kernels::attention_tiled_fits(kn, s)) << name << " head_dim " << c.hd;
      std::vector<float> got(nq, -7.0f);
      kernels::attention_tiled_with(kn, q.data(), k.data(), v.data(), got.data(), s, pool);
      for (size_t i = 0; i < nq; ++i)
        ASSERT_NEAR(got[i], want[i], 2e-5 * (1.0 + std::fabs(want[i]))) << name << " n " << c.n << " at " << i;
    }
  }
}

TEST(AttentionTiled, PublicEntryAgreesWithAttentionAndRefusesCausalShapes) {
  ThreadPool pool(2);
  const AttentionShape s = full_shape(100, 2, 2, 64);
  const auto q = tiled_test_floats(100 * 128, 4, 1.0f), k = tiled_test_floats(100 * 128, 5, 1.0f),
             v = tiled_test_floats(100 * 128, 6, 1.0f);
  std::vector<float> a(q.size()), b(q.size());
  attention_tiled(q.data(), k.data(), v.data(), a.data(), s, pool);
  attention(q.data(), k.data(), v.data(), b.data(), s, pool);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 2e-5f * (1.0f + std::fabs(b[i]))) << i;

  AttentionShape causal = s;
  causal.causal = true;
  EXPECT_FALSE(kernels::attention_tiled_fits(kernels::gemm_kernels_scalar(), causal));
  EXPECT_THROW(kernels::attention_tiled_with(kernels::gemm_kernels_scalar(), q.data(), k.data(), v.data(), a.data(),
                                             causal, pool),
               Error);
  attention_tiled(q.data(), k.data(), v.data(), a.data(), causal, pool);  // hands over to attention()
  attention(q.data(), k.data(), v.data(), b.data(), causal, pool);
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace navee
