// A DeepSeekMoE block's weights as views into the GGUF map, with llama.cpp's tensor names and shapes
// (ggml order {cols, rows[, n]}): conversion/deepseek.py stacks the experts into 3-D tensors and, for
// latent attention, splits kv_b_proj per head into attn_k_b (transposed) and attn_v_b.

#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>
#include <navee/gguf/reader.hpp>

#include "model/deepseek_load.hpp"
#include "model/weight_views.hpp"

#include <fmt/format.h>

#include <string>

namespace navee {

namespace {

using weights::matrix;

MatrixStack stack(const gguf::Reader& f, const std::string& name, int64_t cols, int64_t rows, int64_t n) {
  const auto& t = weights::find_checked(f, name, {cols, rows, n});
  MatrixStack s;
  s.all = weights::as_matrix(f, t, cols, rows * n);
  s.rows_each = rows;
  s.n = n;
  return s;
}

// The older single attn_kv_b [n_head * (nope + v_head) x kv_lora] split into what the absorbed path
// multiplies: k_b[h] = W_uk[h] transposed ([kv_lora x nope]) and v_b[h] = W_uv[h] ([v_head x kv_lora]), in
// F32 (a few MB per block; converting once keeps the per-token work the same as for split files).
void split_fused_kv_b(const gguf::Reader& f, const std::string& name, const DeepseekHparams& ds, int n_head,
                      DeepseekBlock& d) {
  const int64_t r = ds.kv_lora_rank, nope = ds.qk_nope, vh = ds.v_head_dim;
  const WeightMatrix kv_b = matrix(f, name, r, n_head * (nope + vh));
  const auto k_size = static_cast<size_t>(n_head * r * nope);
  d.split_kv_b.assign(k_size + static_cast<size_t>(n_head * vh * r), 0.0f);
  float* k_b = d.split_kv_b.data();
  float* v_b = k_b + k_size;
  std::vector<float> row(static_cast<size_t>(r));
  for (int64_t h = 0; h < n_head; ++h) {
    for (int64_t i = 0; i < nope + vh; ++i) {
      const int64_t src = h * (nope + vh) + i;
      dequantize_row(kv_b.type, kv_b.data + static_cast<size_t>(src) * kv_b.row_bytes(), row.data(), r);
      if (i < nope) {
        for (int64_t c = 0; c < r; ++c) k_b[(h * r + c) * nope + i] = row[static_cast<size_t>(c)];
      } else {
        std::copy(row.begin(), row.end(), v_b + (h * vh + (i - nope)) * r);
      }
    }
  }
  const auto view = [](const float* data, int64_t rows, int64_t cols, int64_t n) {
    MatrixStack s;
    s.all.type = DType::F32;
    s.all.data = reinterpret_cast<const std::byte*>(data);
    s.all.rows = rows * n;
    s.all.cols = cols;
    s.rows_each = rows;
    s.n = n;
    return s;
  };
  d.k_b = view(k_b, r, nope, n_head);
  d.v_b = view(v_b, vh, r, n_head);
}

void load_latent_attention(const gguf::Reader& f, const LlamaHparams& hp, const std::string& p, LlamaBlock& b,
                           DeepseekBlock& d) {
  const DeepseekHparams& ds = *hp.deepseek;
  const int64_t q_dim = int64_t{hp.n_head} * (ds.qk_nope + ds.qk_rope);
  if (ds.q_lora_rank > 0) {
    d.wq_a = matrix(f, p + "attn_q_a.weight", hp.n_embd, ds.q_lora_rank);
    d.q_a_norm = weights::vector(f, p + "attn_q_a_norm.weight", ds.q_lora_rank);
    d.wq_b = matrix(f, p + "attn_q_b.weight", ds.q_lora_rank, q_dim);
  } else {
    b.wq = matrix(f, p + "attn_q.weight", hp.n_embd, q_dim);
  }
  d.wkv_a = matrix(f, p + "attn_kv_a_mqa.weight", hp.n_embd, ds.mla_cache_width());
  d.kv_a_norm = weights::vector(f, p + "attn_kv_a_norm.weight", ds.kv_lora_rank);
  if (f.find_tensor(p + "attn_k_b.weight") != nullptr || f.find_tensor(p + "attn_kv_b.weight") == nullptr) {
    d.k_b = stack(f, p + "attn_k_b.weight", ds.qk_nope, ds.kv_lora_rank, hp.n_head);
    d.v_b = stack(f, p + "attn_v_b.weight", ds.kv_lora_rank, ds.v_head_dim, hp.n_head);
  } else {
    split_fused_kv_b(f, p + "attn_kv_b.weight", ds, hp.n_head, d);
  }
  b.wo = matrix(f, p + "attn_output.weight", int64_t{hp.n_head} * ds.v_head_dim, hp.n_embd);
}

void load_experts(const gguf::Reader& f, const LlamaHparams& hp, const std::string& p, DeepseekBlock& d) {
  const DeepseekHparams& ds = *hp.deepseek;
  d.moe = true;
  const auto& gate = weights::find_checked(f, p + "ffn_gate_inp.weight", {hp.n_embd, ds.n_expert});
  if (gate.type == DType::F32) {
    d.gate_inp = weights::as_matrix(f, gate, hp.n_embd, ds.n_expert);
  } else {
    // The reference scores experts in fp32 (MoEGate: x.float() @ W.float()); a BF16/F16 router multiplied
    // through its companion format would round the activations and can flip a near-tied choice.
    const WeightMatrix src = weights::as_matrix(f, gate, hp.n_embd, ds.n_expert);
    d.gate_inp_f32.resize(static_cast<size_t>(hp.n_embd * ds.n_expert));
    for (int64_t e = 0; e < ds.n_expert; ++e)
      dequantize_row(src.type, src.data + static_cast<size_t>(e) * src.row_bytes(),
                     d.gate_inp_f32.data() + e * hp.n_embd, hp.n_embd);
    d.gate_inp.type = DType::F32;
    d.gate_inp.data = reinterpret_cast<const std::byte*>(d.gate_inp_f32.data());
    d.gate_inp.rows = ds.n_expert;
    d.gate_inp.cols = hp.n_embd;
  }
  if (f.find_tensor(p + "exp_probs_b.bias") != nullptr)
    d.exp_probs_b = weights::vector(f, p + "exp_probs_b.bias", ds.n_expert);
  d.gate_exps = stack(f, p + "ffn_gate_exps.weight", hp.n_embd, ds.n_ff_exp, ds.n_expert);
  d.up_exps = stack(f, p + "ffn_up_exps.weight", hp.n_embd, ds.n_ff_exp, ds.n_expert);
  d.down_exps = stack(f, p + "ffn_down_exps.weight", ds.n_ff_exp, hp.n_embd, ds.n_expert);
  if (ds.n_expert_shared > 0) {
    const int64_t width = ds.n_ff_exp * ds.n_expert_shared;
    d.gate_shexp = matrix(f, p + "ffn_gate_shexp.weight", hp.n_embd, width);
    d.up_shexp = matrix(f, p + "ffn_up_shexp.weight", hp.n_embd, width);
    d.down_shexp = matrix(f, p + "ffn_down_shexp.weight", width, hp.n_embd);
  }
}

}  // namespace

DeepseekBlock load_deepseek_block(const gguf::Reader& f, const LlamaHparams& hp, int layer, LlamaBlock& b) {
  const DeepseekHparams& ds = *hp.deepseek;
  const std::string p = fmt::format("blk.{}.", layer);
  DeepseekBlock d;
  if (ds.mla) {
    load_latent_attention(f, hp, p, b, d);
  } else {
    const int64_t q_dim = int64_t{hp.n_head} * hp.head_dim;
    const int64_t kv_dim = int64_t{hp.n_head_kv} * hp.head_dim;
    b.wq = matrix(f, p + "attn_q.weight", hp.n_embd, q_dim);
    b.wk = matrix(f, p + "attn_k.weight", hp.n_embd, kv_dim);
    b.wv = matrix(f, p + "attn_v.weight", hp.n_embd, kv_dim);
    b.wo = matrix(f, p + "attn_output.weight", q_dim, hp.n_embd);
  }
  if (ds.moe_block(layer)) {
    load_experts(f, hp, p, d);
  } else {
    b.w_gate = matrix(f, p + "ffn_gate.weight", hp.n_embd, hp.n_ff);
    b.w_up = matrix(f, p + "ffn_up.weight", hp.n_embd, hp.n_ff);
    b.w_down = matrix(f, p + "ffn_down.weight", hp.n_ff, hp.n_embd);
  }
  return d;
}

}  // namespace navee
