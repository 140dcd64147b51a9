#pragma once
// A llama-family decoder's weights as views into the GGUF memory map.
//
// Loading validates every tensor's presence, type and shape but touches no weight data: a block's pages
// are read from disk only when a forward pass first runs that block, so exiting at K never reads blocks
// K and deeper.

#include <navee/kernels/matmul.hpp>
#include <navee/model/llama_hparams.hpp>

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace navee::gguf {
class Reader;
}

namespace navee {

// A 1-D f32 weight (norm scales). Points into the map when stored as F32; converted once otherwise.
struct NormWeight {
  const float* data = nullptr;
  std::vector<float> converted;
  int64_t n = 0;
};

struct LlamaBlock {
  NormWeight attn_norm;
  WeightMatrix wq, wk, wv, wo;  // attn_q [n_head*head_dim x n_embd], attn_k/v [n_head_kv*head_dim x n_embd]
  NormWeight ffn_norm;
  WeightMatrix w_gate, w_up;    // [n_ff x n_embd]
  WeightMatrix w_down;          // [n_embd x n_ff]
};

// Equally shaped matrices stacked in one 3-D GGUF tensor {cols, rows, n}: the routed experts of a block,
// and latent attention's per-head k_b / v_b.
struct MatrixStack {
  WeightMatrix all;       // n * rows_each rows of cols
  int64_t rows_each = 0;
  int64_t n = 0;
  WeightMatrix at(int64_t i) const {
    WeightMatrix w = all;
    w.rows = rows_each;
    w.data = all.data + static_cast<size_t>(i * rows_each) * all.row_bytes();
    return w;
  }
};

// The DeepSeekMoE parts of a block (LlamaHparams::deepseek set). `deepseek` keeps its attention in the
// LlamaBlock (attn_q/k/v/output); `deepseek2` uses LlamaBlock::wq (without q-LoRA) and wo, plus these.
struct DeepseekBlock {
  // Latent attention (deepseek2).
  WeightMatrix wq_a, wq_b;  // q-LoRA: attn_q_a [q_lora x n_embd], attn_q_b [n_head*(nope+rope) x q_lora]
  NormWeight q_a_norm;
  WeightMatrix wkv_a;       // attn_kv_a_mqa [kv_lora + rope x n_embd]: the latent, then the shared rope key
  NormWeight kv_a_norm;     // [kv_lora]
  MatrixStack k_b;          // per head [kv_lora x nope]: W_uk transposed, folded into the query
  MatrixStack v_b;          // per head [v_head x kv_lora]: W_uv, applied after attending to the latent
  std::vector<float> split_kv_b;  // owns k_b and v_b (F32) when the file has the older fused attn_kv_b

  // Feed-forward: dense (LlamaBlock::w_gate/up/down) in the leading blocks, experts after them.
  bool moe = false;
  WeightMatrix gate_inp;            // router [n_expert x n_embd], F32: the reference scores experts in fp32
  std::vector<float> gate_inp_f32;  // owns gate_inp when the file stores it in another type
  NormWeight exp_probs_b;           // optional expert-selection bias (n == 0 when absent)
  MatrixStack gate_exps, up_exps;   // per expert [n_ff_exp x n_embd]
  MatrixStack down_exps;            // per expert [n_embd x n_ff_exp]
  WeightMatrix gate_shexp, up_shexp, down_shexp;  // shared experts as one MLP; rows == 0 when there are none
};

class LlamaModel {
 public:
  static std::shared_ptr<const LlamaModel> load(const std::filesystem::path& path);
  static std::shared_ptr<const LlamaModel> from_reader(std::shared_ptr<const gguf::Reader> file);

  const LlamaHparams& hparams() const { return hp_; }
  const gguf::Reader& file() const { return *file_; }
  std::shared_ptr<const gguf::Reader> file_ptr() const { return file_; }
  int n_layer() const { return hp_.n_layer; }
  int64_t n_embd() const { return hp_.n_embd; }
  int64_t n_vocab() const { return hp_.n_vocab; }

  const WeightMatrix& token_embd() const { return token_embd_; }
  const NormWeight& output_norm() const { return output_norm_; }
  // output.weight, or token_embd.weight when the file has no output.weight (tied head).
  const WeightMatrix& output() const { return output_; }
  bool tied_output() const { return tied_output_; }
  const LlamaBlock& block(int i) const { return blocks_.at(static_cast<size_t>(i)); }
  // DeepSeekMoE models only (hparams().deepseek set).
  const DeepseekBlock& deepseek_block(int i) const { return deepseek_blocks_.at(static_cast<size_t>(i)); }

  // The mapped bytes of block i's weight matrices (norm scales are tiny and left out; seven for llama,
  // all experts included for DeepSeekMoE), and of the head's output matrix: what paging in a block, or
  // checking that it is resident, covers.
  std::vector<std::span<const std::byte>> block_bytes(int i) const;
  std::span<const std::byte> head_bytes() const;

 private:
  LlamaModel() = default;
  std::shared_ptr<const gguf::Reader> file_;
  LlamaHparams hp_;
  WeightMatrix token_embd_;
  NormWeight output_norm_;
  WeightMatrix output_;
  bool tied_output_ = false;
  std::vector<LlamaBlock> blocks_;
  std::vector<DeepseekBlock> deepseek_blocks_;
};

}  // namespace navee
