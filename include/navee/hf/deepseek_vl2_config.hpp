#pragma once
// DeepSeek-VL2's config.json (model_type "deepseek_vl_v2") and processor_config.json, with the reference's
// defaults (deepseek-ai/DeepSeek-VL2 configuration_deepseek.py, modeling_deepseek_vl_v2.py) applied to
// every key a config leaves out: VL2-Small's config omits vocab_size, kv_lora_rank, the MLA head dims,
// bos/eos, use_mla and the projector's n_embed, and relies on those defaults.
//
// What navee cannot represent is refused here with the field's name: rope_scaling, a topk_method other
// than greedy (the default 'gready' included: the reference itself cannot run it), moe_layer_freq != 1,
// a projector other than downsample_mlp_gelu of depth 2 and mlp_ratio 1, token pooling, a 1D tile tag,
// a vision tower with a class token or its MAP head in use.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace navee::hf {

struct DeepseekV2TextConfig {
  bool use_mla = true;
  int64_t vocab_size = 102400;
  int64_t hidden_size = 4096;
  int64_t intermediate_size = 11008;  // dense layers
  int64_t moe_intermediate_size = 1407;
  int64_t num_hidden_layers = 30;
  int64_t num_attention_heads = 32;
  int64_t num_key_value_heads = 32;  // absent: num_attention_heads
  int64_t max_position_embeddings = 2048;
  // MoE; n_routed_experts 0 = no MoE (the reference's None): every layer dense.
  int64_t n_routed_experts = 0;
  int64_t n_shared_experts = 0;
  int64_t num_experts_per_tok = 0;
  int64_t first_k_dense_replace = 0;
  double routed_scaling_factor = 1.0;
  bool norm_topk_prob = false;
  std::string scoring_func = "softmax";  // or "sigmoid"
  bool has_e_score_correction_bias = false;  // topk_method noaux_tc is refused, so always false today
  // MLA (use_mla)
  std::optional<int64_t> q_lora_rank = 1536;  // null in the config: no q LoRA (plain q_proj)
  int64_t kv_lora_rank = 512;
  int64_t qk_nope_head_dim = 128;
  int64_t qk_rope_head_dim = 64;
  int64_t v_head_dim = 128;
  double rope_theta = 10000.0;
  double rms_norm_eps = 1e-6;
  int64_t bos_token_id = 100000;
  int64_t eos_token_id = 100001;
  bool tie_word_embeddings = false;

  int64_t head_dim() const { return hidden_size / num_attention_heads; }  // MHA
  int64_t n_dense_layers() const { return n_routed_experts == 0 ? num_hidden_layers : first_k_dense_replace; }
};

struct DeepseekVl2VisionConfig {
  int64_t image_size = 384;
  int64_t patch_size = 14;
  int64_t width = 1152;
  int64_t layers = 27;
  int64_t heads = 16;
  double mlp_ratio = 3.7362;
  int64_t n_ff() const;  // int(width * mlp_ratio), as timm's Mlp sizes fc1
  int64_t grid() const { return image_size / patch_size; }  // 27: the conv never pads
};

struct DeepseekVl2ProjectorConfig {
  int64_t input_dim = 1152;
  int64_t n_embed = 2048;
  int64_t downsample_ratio = 2;
};

struct DeepseekVl2Config {
  DeepseekV2TextConfig text;
  DeepseekVl2VisionConfig vision;
  DeepseekVl2ProjectorConfig projector;
  std::vector<std::pair<int64_t, int64_t>> candidate_resolutions;  // (width, height), list order
  std::string tile_tag = "2D";
  std::string global_view_pos = "head";
  // processor_config.json (defaults when the file is absent)
  float image_mean[3] = {0.5f, 0.5f, 0.5f};
  float image_std[3] = {0.5f, 0.5f, 0.5f};
  int pad_color[3] = {127, 127, 127};  // int(255 * mean), ImageOps.pad's fill

  // Reads DIR/config.json (required) and DIR/processor_config.json (optional). Throws navee::Error naming
  // the file and the dotted field, e.g. "config.json: language_config.hidden_size is "x", expected ...".
  static DeepseekVl2Config from_dir(const std::filesystem::path& dir);
};

}  // namespace navee::hf
