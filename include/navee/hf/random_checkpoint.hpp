#pragma once
// Deterministic random-weight DeepSeek-VL2 Hugging Face folders (config.json, model.safetensors in BF16,
// tokenizer.json + tokenizer_config.json + special_tokens_map.json + processor_config.json) of any shape,
// real shapes included: what the benches convert with `navee convert` and run when no real checkpoint is
// at hand (real layout and key names, random numbers: latency is real, answers are not).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace navee::hf {

struct RandomDsvl2Spec {
  std::string name = "random-dsvl2";
  // language_config (configuration_deepseek.py names)
  int64_t vocab_size = 768;
  int64_t hidden_size = 128;
  int64_t intermediate_size = 320;      // the dense first layers
  int64_t moe_intermediate_size = 32;   // one routed expert
  int num_hidden_layers = 4;
  int num_attention_heads = 4;
  int first_k_dense_replace = 1;
  int n_routed_experts = 8;
  int num_experts_per_tok = 2;
  int n_shared_experts = 2;
  bool use_mla = false;                 // false: MHA (Tiny); true: MLA (Small), with the four below
  int64_t kv_lora_rank = 64;
  int64_t qk_nope_head_dim = 32;
  int64_t qk_rope_head_dim = 16;
  int64_t v_head_dim = 32;
  // vision_config (SigLIP at 384 px, patch 14) and the projector to hidden_size
  int64_t vision_width = 64;
  int vision_layers = 2;
  int vision_heads = 4;
  double mlp_ratio = 3.7362;
  uint64_t seed = 7;
};

// "tiny" (the shared fixtures' shape), "vl2-tiny" (deepseek-vl2-tiny: MHA, 1280 x 12 layers, 64 experts
// top-6 + 2 shared, vocab 129280; ~3.4 B parameters, 6.7 GB), "vl2-small" (deepseek-vl2-small: MLA,
// 2048 x 27 layers, vocab 102400; ~16 B parameters, 32 GB). Both real ones have the so400m tower
// (1152 x 27 blocks, 16 heads). Throws navee::Error naming the presets for another name.
RandomDsvl2Spec random_dsvl2_preset(std::string_view name);

// The parameter count (every tensor the folder holds).
int64_t random_dsvl2_parameters(const RandomDsvl2Spec& spec);

// Writes the folder (created if needed; its files replaced atomically). The tokenizer is byte-level BPE
// over the 256 byte symbols (no merges) with the real special tokens, so prompts tokenise; config.json's
// vocab_size rows exist whatever the tokenizer's size, as in the real checkpoints. Shows progress on a
// terminal. Throws navee::Error for an inconsistent spec or a write failure.
void write_random_dsvl2_folder(const std::filesystem::path& dir, const RandomDsvl2Spec& spec);

}  // namespace navee::hf
