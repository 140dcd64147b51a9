// DecoderSession's block for DeepSeekMoE models (LlamaHparams::deepseek set), kept apart from the llama
// block: the same RMSNorms and residual adds around
//   attention: `deepseek` multi-head (as llama: q/k/v, rope, f16 KV cache) or `deepseek2` latent
//              (attention_mla.cpp, the cache holds the latent and rope key);
//   feed-forward: dense SwiGLU in the leading blocks, routed + shared experts after them (moe.cpp).
// Early exit, the lens and deepen() work unchanged: they only run fewer or more of these blocks.

#include <navee/core/dtype.hpp>
#include <navee/kernels/matmul.hpp>
#include <navee/kernels/ops.hpp>
#include <navee/model/decoder_session.hpp>

#include "model/deepseek_forward.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace navee {

namespace {

// Floats cached per position of one block: K and V rows for MHA, [latent | rope key] for latent attention.
std::pair<size_t, size_t> deepseek_cache_widths(const LlamaHparams& hp) {
  if (hp.deepseek->mla) return {static_cast<size_t>(hp.deepseek->mla_cache_width()), 0};
  const auto kv = static_cast<size_t>(hp.n_head_kv) * static_cast<size_t>(hp.head_dim);
  return {kv, kv};
}

}  // namespace

void DecoderSession::allocate_deepseek_cache() {
  const auto [k, v] = deepseek_cache_widths(model_->hparams());
  for (int l = 0; l < max_depth_; ++l) {
    ds_k_cache_.emplace_back(new float[static_cast<size_t>(n_ctx_) * k]);
    if (v > 0) ds_v_cache_.emplace_back(new float[static_cast<size_t>(n_ctx_) * v]);
  }
}

uint64_t DecoderSession::deepseek_cache_bytes() const {
  const auto [k, v] = deepseek_cache_widths(model_->hparams());
  return sizeof(float) * static_cast<uint64_t>(max_depth_) * static_cast<uint64_t>(n_ctx_) * (k + v);
}

void DecoderSession::run_deepseek_block(int layer, std::vector<float>& x, int64_t n, int64_t pos0) {
  const auto& hp = model_->hparams();
  const DeepseekHparams& ds = *hp.deepseek;
  const LlamaBlock& b = model_->block(layer);
  const int64_t n_embd = hp.n_embd;
  const auto un = static_cast<size_t>(n);
  const auto l = static_cast<size_t>(layer);
  if (xn_.size() < un * static_cast<size_t>(n_embd)) xn_.resize(un * static_cast<size_t>(n_embd));

  for (int64_t t = 0; t < n; ++t)
    rms_norm(x.data() + t * n_embd, b.attn_norm.data, n_embd, hp.rms_eps, xn_.data() + t * n_embd);
  const bool round = numerics_ == Numerics::LlamaCpp;
  if (ds.mla) {
    deepseek::mla_attention(*model_, layer, xn_.data(), n, pos0, ds_k_cache_[l].get(), round, xn_.data(), pool_);
  } else {
    const int64_t q_dim = int64_t{hp.n_head} * hp.head_dim;
    const int64_t kv_dim = int64_t{hp.n_head_kv} * hp.head_dim;
    for (auto* v : {&q_, &attn_}) v->resize(std::max(v->size(), un * static_cast<size_t>(q_dim)));
    float* k_rows = ds_k_cache_[l].get() + pos0 * kv_dim;
    float* v_rows = ds_v_cache_[l].get() + pos0 * kv_dim;
    matmul(b.wq, xn_.data(), n, q_.data(), q_dim, pool_);
    matmul(b.wk, xn_.data(), n, k_rows, kv_dim, pool_);
    matmul(b.wv, xn_.data(), n, v_rows, kv_dim, pool_);
    for (int64_t t = 0; t < n; ++t) {
      rope(q_.data() + t * q_dim, hp.n_head, hp.head_dim, pos0 + t, hp.rope);
      rope(k_rows + t * kv_dim, hp.n_head_kv, hp.head_dim, pos0 + t, hp.rope);
    }
    if (round)
      for (int64_t i = 0; i < n * kv_dim; ++i) {
        k_rows[i] = f16_to_f32(f32_to_f16(k_rows[i]));
        v_rows[i] = f16_to_f32(f32_to_f16(v_rows[i]));
      }
    AttentionShape shape;
    shape.n_q = n;
    shape.pos0 = pos0;
    shape.n_kv = pos0 + n;
    shape.n_heads = hp.n_head;
    shape.n_kv_heads = hp.n_head_kv;
    shape.head_dim = hp.head_dim;
    shape.scale = 1.0f / std::sqrt(static_cast<float>(hp.head_dim));
    attention(q_.data(), ds_k_cache_[l].get(), ds_v_cache_[l].get(), attn_.data(), shape, pool_);
    matmul(b.wo, attn_.data(), n, xn_.data(), n_embd, pool_);
  }
  kv_len_[l] = pos0 + n;
  add(x.data(), xn_.data(), n * n_embd, x.data());

  for (int64_t t = 0; t < n; ++t)
    rms_norm(x.data() + t * n_embd, b.ffn_norm.data, n_embd, hp.rms_eps, xn_.data() + t * n_embd);
  if (ds.moe_block(layer)) {
    std::vector<float> y(un * static_cast<size_t>(n_embd));
    deepseek::moe_ffn(*model_, layer, xn_.data(), n, y.data(), pool_);
    add(x.data(), y.data(), n * n_embd, x.data());
    return;
  }
  for (auto* v : {&gate_, &up_}) v->resize(std::max(v->size(), un * static_cast<size_t>(hp.n_ff)));
  matmul(b.w_gate, xn_.data(), n, gate_.data(), hp.n_ff, pool_);
  matmul(b.w_up, xn_.data(), n, up_.data(), hp.n_ff, pool_);
  swiglu(gate_.data(), up_.data(), n * hp.n_ff, gate_.data());
  matmul(b.w_down, gate_.data(), n, xn_.data(), n_embd, pool_);
  add(x.data(), xn_.data(), n * n_embd, x.data());
}

}  // namespace navee
