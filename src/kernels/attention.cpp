// Causal GQA attention over an f32 or f16 KV cache, computed like ggml's non-flash path: scores =
// scale * q.k, causal mask, an exact softmax per query (ggml_soft_max_ext), weighted sum of v.
//
// Work item = one head and a block of consecutive queries (attention_work.hpp). Within an item K and V are walked in tiles of
// positions small enough to stay in L1 while every query of the block uses them: one query per pass would
// stream all of K and V from L2 per query, and that bandwidth, not arithmetic, was the limit. Scores of
// the whole block are kept (queries x visible positions, L2-sized), so the softmax stays exact rather than
// online. An f16 cache (the decoder's) is widened tile by tile into per-worker f32 scratch, once per
// work item and tile, and the same f32 loops run on it: exact, so both caches give the same bits.
#include <navee/core/error.hpp>
#include <navee/kernels/ops.hpp>

#include "kernels/attention_kv.hpp"
#include "kernels/attention_work.hpp"
#include "kernels/ops_isa.hpp"

#include <algorithm>
#include <atomic>
#include <type_traits>
#include <vector>

namespace navee {

namespace {

// Queries per work item: enough to reuse each K/V tile many times, few enough to balance a 512-token
// prefill over the threads.
constexpr int64_t kQueryBlock = 32;
// K/V rows per tile: about 16 KiB of K (and as much of V) per head dimension's width.
constexpr int64_t kTileFloats = 4096;

}  // namespace

void attention_detail::check_attention_shape(const AttentionShape& s) {
  if (s.n_q < 0 || s.pos0 < 0 || s.n_kv < 0)
    fail("attention: n_q {}, pos0 {} and n_kv {} must not be negative", s.n_q, s.pos0, s.n_kv);
  if (s.n_heads <= 0 || s.n_kv_heads <= 0 || s.head_dim <= 0)
    fail("attention: n_heads {}, n_kv_heads {} and head_dim {} must be positive", s.n_heads, s.n_kv_heads,
         s.head_dim);
  if (s.n_heads % s.n_kv_heads != 0)
    fail("attention: n_heads {} is not a multiple of n_kv_heads {}", s.n_heads, s.n_kv_heads);
  if (s.causal && s.n_kv < s.pos0 + s.n_q)
    fail("attention: the cache holds {} positions but queries reach position {}", s.n_kv, s.pos0 + s.n_q - 1);
}

namespace {

// Rows [j0, j0 + n) of one KV head as f32 rows: in place for an f32 cache; widened into `buf`
// (row stride head_dim) for an f16 one.
struct TileRows {
  const float* rows;
  int64_t stride;
};
TileRows tile_rows(const float* head, int64_t stride, int64_t j0, int64_t /*n*/, int64_t /*hd*/, float* /*buf*/) {
  return {head + j0 * stride, stride};
}
TileRows tile_rows(const uint16_t* head, int64_t stride, int64_t j0, int64_t n, int64_t hd, float* buf) {
  attention_detail::widen_f16_rows(head + j0 * stride, stride, n, hd, buf);
  return {buf, hd};
}

template <class T>
void attention_over(const float* q, const T* k, const T* v, float* out, const AttentionShape& s, ThreadPool& pool) {
  attention_detail::check_attention_shape(s);
  if (s.n_q == 0) return;
  const ops_detail::OpsTable ops = ops_detail::ops_for(active_isa());
  const attention_detail::AttentionLayout lay(s);
  const int64_t hd = lay.head_dim, kv_stride = lay.kv_stride, q_stride = lay.q_stride;
  const int64_t block_rows = std::min(s.n_q, kQueryBlock);
  const int64_t tile = std::max<int64_t>(8, kTileFloats / hd);
  // f16 caches: the widened tile sits at the front of the worker's scratch, the scores after it.
  const size_t tile_floats = std::is_same_v<T, float> ? 0 : static_cast<size_t>(tile * hd);

  // scores: [query of the block][position], row length = the block's last visible position
  attention_detail::for_each_head_block(s, kQueryBlock, pool, [&](int64_t h, int64_t q_begin, int64_t q_end,
                                                                  std::vector<float>& scratch) {
      // Positions visible to the block's last query (to every query when not causal).
      const int64_t width = s.causal ? s.pos0 + q_end : s.n_kv;
      const auto needed = tile_floats + static_cast<size_t>(block_rows * width);
      if (scratch.size() < needed) scratch.resize(needed);
      float* buf = scratch.data();
      float* scores = scratch.data() + tile_floats;
      const int64_t kv_head = h / lay.group;
      const T* k_head = k + kv_head * hd;
      const T* v_head = v + kv_head * hd;
      // Query i sees cache positions 0 .. pos0 + i (causal), or all of them.
      auto visible = [&](int64_t i) { return s.causal ? s.pos0 + i + 1 : s.n_kv; };
      // The first query of the block that sees position j0.
      auto first_seeing = [&](int64_t j0) { return s.causal ? std::max(q_begin, j0 - s.pos0) : q_begin; };
      auto row = [&](int64_t i) { return scores + (i - q_begin) * width; };

      for (int64_t j0 = 0; j0 < width; j0 += tile) {
        const TileRows kt = tile_rows(k_head, kv_stride, j0, std::min(tile, width - j0), hd, buf);
        for (int64_t i = first_seeing(j0); i < q_end; ++i) {  // queries that see j0
          const int64_t n = std::min(tile, visible(i) - j0);
          ops.scores(q + i * q_stride + h * hd, kt.rows, kt.stride, n, s.head_dim, s.scale, row(i) + j0);
        }
      }
      for (int64_t i = q_begin; i < q_end; ++i) {
        ops.softmax(row(i), visible(i));
        std::fill_n(out + i * q_stride + h * hd, hd, 0.0f);
      }
      for (int64_t j0 = 0; j0 < width; j0 += tile) {
        const TileRows vt = tile_rows(v_head, kv_stride, j0, std::min(tile, width - j0), hd, buf);
        for (int64_t i = first_seeing(j0); i < q_end; ++i) {
          const int64_t n = std::min(tile, visible(i) - j0);
          ops.weighted_sum(row(i) + j0, vt.rows, vt.stride, n, s.head_dim, out + i * q_stride + h * hd);
        }
      }
  });
}

}  // namespace

void attention(const float* q, const float* k, const float* v, float* out, const AttentionShape& s,
               ThreadPool& pool) {
  attention_over(q, k, v, out, s, pool);
}

void attention(const float* q, const uint16_t* k, const uint16_t* v, float* out, const AttentionShape& s,
               ThreadPool& pool) {
  attention_over(q, k, v, out, s, pool);
}

}  // namespace navee
