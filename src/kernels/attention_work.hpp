#pragma once
// What every attention kernel shares: the shape checks, the row layout of Q/K/V, and the hand-out of
// work items (one head and a block of consecutive queries), dynamic because causality makes later
// queries dearer; items of heads that share a KV head are adjacent, so their K/V rows stay in cache.

#include <navee/core/thread_pool.hpp>
#include <navee/kernels/ops.hpp>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

namespace navee::attention_detail {

// Throws navee::Error naming the offending numbers.
void check_attention_shape(const AttentionShape& s);

struct AttentionLayout {
  int64_t head_dim, group, kv_stride, q_stride;
  explicit AttentionLayout(const AttentionShape& s)
      : head_dim(s.head_dim),
        group(s.n_heads / s.n_kv_heads),
        kv_stride(static_cast<int64_t>(s.n_kv_heads) * s.head_dim),
        q_stride(static_cast<int64_t>(s.n_heads) * s.head_dim) {}
};

// body(head, q_begin, q_end, scratch): scratch is one vector per worker, reused across its items.
template <class Body>
void for_each_head_block(const AttentionShape& s, int64_t block_queries, ThreadPool& pool, Body&& body) {
  const int64_t n_blocks = (s.n_q + block_queries - 1) / block_queries;
  const int64_t n_items = s.n_heads * n_blocks;
  std::atomic<int64_t> next{0};
  pool.run([&](int) {
    std::vector<float> scratch;
    for (int64_t item = next.fetch_add(1, std::memory_order_relaxed); item < n_items;
         item = next.fetch_add(1, std::memory_order_relaxed)) {
      const int64_t q_begin = (item % n_blocks) * block_queries;
      body(item / n_blocks, q_begin, std::min(s.n_q, q_begin + block_queries), scratch);
    }
  });
}

}  // namespace navee::attention_detail
