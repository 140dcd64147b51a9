#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/llama_model.hpp>

#include "model/deepseek_load.hpp"
#include "model/weight_views.hpp"

#include <fmt/format.h>

namespace navee {

namespace {

using weights::matrix;

NormWeight norm(const gguf::Reader& f, const std::string& name, int64_t n) { return weights::vector(f, name, n); }

}  // namespace

std::shared_ptr<const LlamaModel> LlamaModel::load(const std::filesystem::path& path) {
  return from_reader(gguf::Reader::open(path));
}

std::shared_ptr<const LlamaModel> LlamaModel::from_reader(std::shared_ptr<const gguf::Reader> file) {
  const gguf::Reader& f = *file;
  std::shared_ptr<LlamaModel> m(new LlamaModel());
  m->file_ = file;
  m->hp_ = LlamaHparams::from_gguf(f);
  auto& hp = m->hp_;

  const gguf::TensorInfo* embd = f.find_tensor("token_embd.weight");
  if (embd == nullptr) fail("{}: tensor 'token_embd.weight' is missing", f.display_name());
  if (embd->ne.size() != 2 || embd->ne[0] != hp.n_embd)
    fail("{}: tensor 'token_embd.weight' has shape {}, expected [{}, n_vocab]", f.display_name(),
         embd->shape_string(), hp.n_embd);
  hp.n_vocab = embd->ne[1];
  if (const auto* toks = f.get_array("tokenizer.ggml.tokens");
      toks != nullptr && static_cast<int64_t>(toks->items.size()) != hp.n_vocab)
    fail("{}: tokenizer.ggml.tokens has {} entries but token_embd.weight has {} rows", f.display_name(),
         toks->items.size(), hp.n_vocab);
  if (f.find_tensor("rope_freqs.weight") != nullptr)
    fail("{}: tensor 'rope_freqs.weight' (Llama-3.1-style rope frequency factors) is not supported",
         f.display_name());

  m->token_embd_ = matrix(f, "token_embd.weight", hp.n_embd, hp.n_vocab);
  m->output_norm_ = norm(f, "output_norm.weight", hp.n_embd);
  if (f.find_tensor("output.weight") != nullptr) {
    m->output_ = matrix(f, "output.weight", hp.n_embd, hp.n_vocab);
  } else {
    m->output_ = m->token_embd_;
    m->tied_output_ = true;
  }

  const int64_t q_dim = int64_t{hp.n_head} * hp.head_dim;
  const int64_t kv_dim = int64_t{hp.n_head_kv} * hp.head_dim;
  m->blocks_.resize(static_cast<size_t>(hp.n_layer));
  if (hp.deepseek) m->deepseek_blocks_.reserve(static_cast<size_t>(hp.n_layer));
  for (int i = 0; i < hp.n_layer; ++i) {
    const std::string p = fmt::format("blk.{}.", i);
    LlamaBlock& b = m->blocks_[static_cast<size_t>(i)];
    b.attn_norm = norm(f, p + "attn_norm.weight", hp.n_embd);
    if (hp.deepseek) {
      b.ffn_norm = norm(f, p + "ffn_norm.weight", hp.n_embd);
      m->deepseek_blocks_.push_back(load_deepseek_block(f, hp, i, b));
      continue;
    }
    b.wq = matrix(f, p + "attn_q.weight", hp.n_embd, q_dim);
    b.wk = matrix(f, p + "attn_k.weight", hp.n_embd, kv_dim);
    b.wv = matrix(f, p + "attn_v.weight", hp.n_embd, kv_dim);
    b.wo = matrix(f, p + "attn_output.weight", q_dim, hp.n_embd);
    b.ffn_norm = norm(f, p + "ffn_norm.weight", hp.n_embd);
    if (f.find_tensor(p + "ffn_gate_exps.weight") != nullptr)
      fail("{}: tensor '{}ffn_gate_exps.weight': mixture-of-experts blocks are not supported", f.display_name(), p);
    b.w_gate = matrix(f, p + "ffn_gate.weight", hp.n_embd, hp.n_ff);
    b.w_up = matrix(f, p + "ffn_up.weight", hp.n_embd, hp.n_ff);
    b.w_down = matrix(f, p + "ffn_down.weight", hp.n_ff, hp.n_embd);
  }
  return m;
}

namespace {
std::span<const std::byte> matrix_bytes(const WeightMatrix& w) {
  return {w.data, w.row_bytes() * static_cast<size_t>(w.rows)};
}
}  // namespace

std::vector<std::span<const std::byte>> LlamaModel::block_bytes(int i) const {
  const LlamaBlock& b = block(i);
  std::vector<std::span<const std::byte>> parts;
  // Matrices a block does not have (rows == 0, e.g. MLA's wk/wv or a MoE block's dense FFN) are skipped.
  const auto push = [&](const WeightMatrix& w) {
    if (w.rows > 0 && w.data != nullptr) parts.push_back(matrix_bytes(w));
  };
  for (const WeightMatrix* w : {&b.wq, &b.wk, &b.wv, &b.wo, &b.w_gate, &b.w_up, &b.w_down}) push(*w);
  if (hp_.deepseek) {
    const DeepseekBlock& d = deepseek_block(i);
    for (const WeightMatrix* w : {&d.wq_a, &d.wq_b, &d.wkv_a, &d.gate_exps.all, &d.up_exps.all, &d.down_exps.all,
                                  &d.gate_shexp, &d.up_shexp, &d.down_shexp})
      push(*w);
    // Copies converted at load time live in memory, not in the map: nothing to page.
    if (d.split_kv_b.empty()) {
      push(d.k_b.all);
      push(d.v_b.all);
    }
    if (d.gate_inp_f32.empty()) push(d.gate_inp);
  }
  return parts;
}

std::span<const std::byte> LlamaModel::head_bytes() const { return matrix_bytes(output_); }

}  // namespace navee
