// Multi-head latent attention (DeepSeek-V2; reference: modeling_deepseek.py DeepseekV2Attention), absorbed:
//   q = W_q x -> per head [q_nope | q_pe];   [c | k_pe] = W_kva x;   c = RMSNorm(c);   rope(q_pe), rope(k_pe)
//   score(h, j) = (q_nope_h W_uk_h) . c_j + q_pe_h . k_pe_j   (scaled by kq_scale)
//   o_h = W_uv_h (sum_j p(h, j) c_j);   out = W_o [o_0 .. o_H-1]
// so a position caches only [c | k_pe] (kv_lora + rope floats for all heads), and attention is MQA over
// those rows with the per-head query [q_nope_h W_uk_h | q_pe_h].

#include <navee/core/dtype.hpp>
#include <navee/kernels/matmul.hpp>
#include <navee/kernels/ops.hpp>

#include "model/deepseek_forward.hpp"

#include <algorithm>
#include <vector>

namespace navee::deepseek {

void mla_attention(const LlamaModel& model, int layer, const float* xn, int64_t n, int64_t pos0, float* cache,
                   bool round_cache, float* out, ThreadPool& pool) {
  const LlamaHparams& hp = model.hparams();
  const DeepseekHparams& ds = *hp.deepseek;
  const LlamaBlock& base = model.block(layer);
  const DeepseekBlock& b = model.deepseek_block(layer);
  const int n_head = hp.n_head;
  const int64_t qk = ds.qk_nope + ds.qk_rope;
  const int64_t q_dim = n_head * qk;
  const int64_t width = ds.mla_cache_width();  // latent + rope key: one "KV head"
  const int64_t r = ds.kv_lora_rank;
  const auto un = static_cast<size_t>(n);

  // Queries (through the q-LoRA bottleneck when the model has one).
  std::vector<float> q(un * static_cast<size_t>(q_dim));
  if (ds.q_lora_rank > 0) {
    std::vector<float> qa(un * static_cast<size_t>(ds.q_lora_rank));
    matmul(b.wq_a, xn, n, qa.data(), ds.q_lora_rank, pool);
    for (int64_t t = 0; t < n; ++t)
      rms_norm(qa.data() + t * ds.q_lora_rank, b.q_a_norm.data, ds.q_lora_rank, hp.rms_eps,
               qa.data() + t * ds.q_lora_rank);
    matmul(b.wq_b, qa.data(), n, q.data(), q_dim, pool);
  } else {
    matmul(base.wq, xn, n, q.data(), q_dim, pool);
  }

  // This block's new cache rows: [c | k_pe] straight from kv_a, then c normalised and k_pe roped in place.
  float* rows = cache + pos0 * width;
  matmul(b.wkv_a, xn, n, rows, width, pool);
  for (int64_t t = 0; t < n; ++t) {
    float* row = rows + t * width;
    rms_norm(row, b.kv_a_norm.data, r, hp.rms_eps, row);
    rope(row + r, 1, ds.qk_rope, pos0 + t, hp.rope);
    for (int h = 0; h < n_head; ++h) rope(q.data() + t * q_dim + h * qk + ds.qk_nope, 1, ds.qk_rope, pos0 + t, hp.rope);
  }
  if (round_cache)
    for (int64_t i = 0; i < n * width; ++i) rows[i] = f16_to_f32(f32_to_f16(rows[i]));

  // Per-head queries in latent space: [k_b_h q_nope_h | q_pe_h].
  std::vector<float> q_lat(un * static_cast<size_t>(n_head * width));
  std::vector<float> gathered(un * static_cast<size_t>(std::max<int64_t>(ds.qk_nope, r)));
  for (int h = 0; h < n_head; ++h) {
    for (int64_t t = 0; t < n; ++t) {
      const float* src = q.data() + t * q_dim + h * qk;
      std::copy(src, src + ds.qk_nope, gathered.begin() + t * ds.qk_nope);
      std::copy(src + ds.qk_nope, src + qk, q_lat.begin() + (t * n_head + h) * width + r);
    }
    matmul(b.k_b.at(h), gathered.data(), n, q_lat.data() + h * width, n_head * width, pool);
  }

  // MQA over the cached rows; V is the same rows (its last rope floats are summed too and dropped).
  std::vector<float> o_lat(un * static_cast<size_t>(n_head * width));
  AttentionShape shape;
  shape.n_q = n;
  shape.pos0 = pos0;
  shape.n_kv = pos0 + n;
  shape.n_heads = n_head;
  shape.n_kv_heads = 1;
  shape.head_dim = static_cast<int>(width);
  shape.scale = ds.kq_scale;
  attention(q_lat.data(), cache, cache, o_lat.data(), shape, pool);

  // Back from latent space per head, then the output projection.
  const int64_t o_dim = int64_t{n_head} * ds.v_head_dim;
  std::vector<float> o(un * static_cast<size_t>(o_dim));
  for (int h = 0; h < n_head; ++h) {
    for (int64_t t = 0; t < n; ++t) {
      const float* src = o_lat.data() + (t * n_head + h) * width;
      std::copy(src, src + r, gathered.begin() + t * r);
    }
    matmul(b.v_b.at(h), gathered.data(), n, o.data() + h * ds.v_head_dim, o_dim, pool);
  }
  matmul(base.wo, o.data(), n, out, hp.n_embd, pool);
}

}  // namespace navee::deepseek
