// Causal GQA attention over an f32 KV cache, computed like ggml's non-flash path: scores = scale * q.k,
// causal mask, softmax (ggml_soft_max_ext), weighted sum of v. Each work item is one head and a block of
// consecutive queries; items are handed out dynamically because causality makes later queries dearer.
// Items of heads that share a KV head are adjacent, so their K/V rows are still in cache for the next.

#include <navee/core/error.hpp>
#include <navee/kernels/ops.hpp>

#include "kernels/ops_isa.hpp"

#include <algorithm>
#include <atomic>
#include <vector>

namespace navee {

namespace {

// Queries per work item: large enough to amortise the hand-out, small enough to balance 512-token prefill.
constexpr int64_t kQueryBlock = 16;

void check_shape(const AttentionShape& s) {
  if (s.n_q < 0 || s.pos0 < 0) fail("attention: n_q {} and pos0 {} must not be negative", s.n_q, s.pos0);
  if (s.n_heads <= 0 || s.n_kv_heads <= 0 || s.head_dim <= 0)
    fail("attention: n_heads {}, n_kv_heads {} and head_dim {} must be positive", s.n_heads, s.n_kv_heads,
         s.head_dim);
  if (s.n_heads % s.n_kv_heads != 0)
    fail("attention: n_heads {} is not a multiple of n_kv_heads {}", s.n_heads, s.n_kv_heads);
  if (s.n_kv < s.pos0 + s.n_q)
    fail("attention: the cache holds {} positions but queries reach position {}", s.n_kv, s.pos0 + s.n_q - 1);
}

}  // namespace

void attention(const float* q, const float* k, const float* v, float* out, const AttentionShape& s,
               ThreadPool& pool) {
  check_shape(s);
  if (s.n_q == 0) return;
  const ops_detail::OpsTable ops = ops_detail::ops_for(active_isa());
  const int64_t hd = s.head_dim;
  const int64_t group = s.n_heads / s.n_kv_heads;
  const int64_t kv_stride = static_cast<int64_t>(s.n_kv_heads) * hd;
  const int64_t q_stride = static_cast<int64_t>(s.n_heads) * hd;
  const int64_t n_blocks = (s.n_q + kQueryBlock - 1) / kQueryBlock;
  const int64_t n_items = s.n_heads * n_blocks;
  const int64_t max_visible = s.pos0 + s.n_q;

  std::atomic<int64_t> next{0};
  pool.run([&](int) {
    std::vector<float> p;  // scores, then probabilities, of one query
    for (int64_t item = next.fetch_add(1, std::memory_order_relaxed); item < n_items;
         item = next.fetch_add(1, std::memory_order_relaxed)) {
      if (p.empty()) p.resize(static_cast<size_t>(max_visible));
      const int64_t h = item / n_blocks;
      const int64_t q_begin = (item % n_blocks) * kQueryBlock;
      const int64_t q_end = std::min(s.n_q, q_begin + kQueryBlock);
      const int64_t kv_head = h / group;
      const float* k_head = k + kv_head * hd;
      const float* v_head = v + kv_head * hd;
      for (int64_t i = q_begin; i < q_end; ++i) {
        const int64_t visible = s.pos0 + i + 1;  // causal: cache positions 0 .. pos0 + i
        const float* q_row = q + i * q_stride + h * hd;
        ops.scores(q_row, k_head, kv_stride, visible, s.head_dim, s.scale, p.data());
        ops.softmax(p.data(), visible);
        ops.weighted_sum(p.data(), v_head, kv_stride, visible, s.head_dim, out + i * q_stride + h * hd);
      }
    }
  });
}

}  // namespace navee
