#pragma once
// The DeepSeekMoE part of a decoder's hyper-parameters: GGUF arch `deepseek` (multi-head attention, as
// DeepSeek-VL2-Tiny's language model) and `deepseek2` (multi-head latent attention, as DeepSeek-V2-Lite and
// DeepSeek-VL2-Small), read with llama.cpp's key names and defaults.

#include <cstdint>

namespace navee {

// llama.cpp's LLAMA_EXPERT_GATING_FUNC_TYPE values (<arch>.expert_gating_func).
enum class ExpertGating { Softmax = 1, Sigmoid = 2 };

struct DeepseekHparams {
  bool mla = false;                 // deepseek2: latent attention; deepseek: plain q/k/v/o
  int n_leading_dense = 0;          // <arch>.leading_dense_block_count: blocks 0..n-1 have a dense FFN
  int64_t n_ff_exp = 0;             // <arch>.expert_feed_forward_length (one routed expert's width)
  int n_expert = 0;                 // <arch>.expert_count
  int n_expert_used = 0;            // <arch>.expert_used_count (top-k)
  int n_expert_shared = 0;          // <arch>.expert_shared_count (one MLP of n_ff_exp * n_shared)
  float expert_weights_scale = 1.0f;  // <arch>.expert_weights_scale (routed_scaling_factor)
  bool expert_weights_norm = false;   // <arch>.expert_weights_norm (norm_topk_prob)
  ExpertGating gating = ExpertGating::Softmax;

  // MLA only (zero otherwise).
  int q_lora_rank = 0;   // <arch>.attention.q_lora_rank: 0 = plain attn_q
  int kv_lora_rank = 0;  // <arch>.attention.kv_lora_rank: width of the cached latent
  int qk_nope = 0;       // per-head query/key dims without rope (key_length_mla - rope.dimension_count)
  int qk_rope = 0;       // <arch>.rope.dimension_count: per-head rope dims; one rope key shared by all heads
  int v_head_dim = 0;    // <arch>.attention.value_length_mla
  float kq_scale = 0.0f; // softmax scale: 1/sqrt(qk_nope + qk_rope) (times mscale^2 under YaRN)

  bool moe_block(int layer) const { return layer >= n_leading_dense; }
  // Floats cached per position in one block: MLA the normalised latent and the roped key.
  int64_t mla_cache_width() const { return int64_t{kv_lora_rank} + qk_rope; }
};

}  // namespace navee
