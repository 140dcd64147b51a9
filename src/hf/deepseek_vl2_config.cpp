// DeepseekVl2Config::from_dir: config.json's language_config / vision_config / projector_config and
// processor_config.json, with the reference's defaults and checks for what navee cannot run.

#include <navee/hf/deepseek_vl2_config.hpp>

#include "hf/json_fields.hpp"

#include <navee/core/file_io.hpp>

namespace navee::hf {
namespace detail {

json read_json_file(const std::filesystem::path& path) {
  const std::string text = read_text_file(path, 512u << 20);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    fail("{}: not valid JSON: {}", path.string(), e.what());
  }
}

}  // namespace detail

namespace {

using detail::json;
using detail::JsonObject;

constexpr int64_t kMaxDim = int64_t{1} << 20;      // widths, ranks, head dims
constexpr int64_t kMaxCount = int64_t{1} << 16;    // layers, heads, experts

DeepseekV2TextConfig read_text(const JsonObject& c) {
  DeepseekV2TextConfig t;
  t.use_mla = c.bool_or("use_mla", true);
  t.vocab_size = c.int_or("vocab_size", t.vocab_size, 1, detail::kMaxVocab);
  t.hidden_size = c.int_or("hidden_size", t.hidden_size, 1, kMaxDim);
  t.intermediate_size = c.int_or("intermediate_size", t.intermediate_size, 1, kMaxDim);
  t.moe_intermediate_size = c.int_or("moe_intermediate_size", t.moe_intermediate_size, 1, kMaxDim);
  t.num_hidden_layers = c.int_or("num_hidden_layers", t.num_hidden_layers, 1, kMaxCount);
  t.num_attention_heads = c.int_or("num_attention_heads", t.num_attention_heads, 1, kMaxCount);
  t.num_key_value_heads = c.int_or("num_key_value_heads", t.num_attention_heads, 1, kMaxCount);
  t.max_position_embeddings = c.int_or("max_position_embeddings", t.max_position_embeddings, 1, int64_t{1} << 31);
  t.n_routed_experts = c.int_or("n_routed_experts", 0, 1, kMaxCount);
  t.n_shared_experts = c.int_or("n_shared_experts", 0, 0, kMaxCount);
  t.num_experts_per_tok = c.int_or("num_experts_per_tok", 0, 1, kMaxCount);
  t.first_k_dense_replace = c.int_or("first_k_dense_replace", 0, 0, t.num_hidden_layers);
  t.routed_scaling_factor = c.number_or("routed_scaling_factor", 1.0);
  t.norm_topk_prob = c.bool_or("norm_topk_prob", false);
  t.scoring_func = c.string_or("scoring_func", "softmax");
  if (c.find("q_lora_rank") == nullptr) {
    // null and absent differ: null means "no q LoRA", absent means the default 1536.
    const auto it = c.value->find("q_lora_rank");
    if (it != c.value->end()) t.q_lora_rank.reset();
  } else {
    t.q_lora_rank = c.require_int("q_lora_rank", 1, kMaxDim);
  }
  t.rope_theta = c.number_or("rope_theta", t.rope_theta);
  t.rms_norm_eps = c.number_or("rms_norm_eps", t.rms_norm_eps);
  t.bos_token_id = c.int_or("bos_token_id", t.bos_token_id, 0, detail::kMaxVocab);
  t.eos_token_id = c.int_or("eos_token_id", t.eos_token_id, 0, detail::kMaxVocab);
  t.tie_word_embeddings = c.bool_or("tie_word_embeddings", false);

  if (c.find("rope_scaling") != nullptr)
    fail("{}: rope scaling (YaRN) is not supported; DeepSeek-VL2 Tiny and Small have none", c.path("rope_scaling"));
  if (t.rope_theta <= 0) fail("{} is {}, expected a positive number", c.path("rope_theta"), t.rope_theta);
  if (t.rms_norm_eps <= 0) fail("{} is {}, expected a positive number", c.path("rms_norm_eps"), t.rms_norm_eps);
  if (t.scoring_func != "softmax" && t.scoring_func != "sigmoid")
    fail("{} is '{}', expected softmax or sigmoid", c.path("scoring_func"), t.scoring_func);
  if (t.n_routed_experts > 0) {
    const std::string topk = c.string_or("topk_method", "gready");
    if (topk != "greedy") {
      fail("{} is '{}'{}: only greedy top-k routing is supported", c.path("topk_method"), topk,
           c.find("topk_method") == nullptr ? " (the reference's default, which its MoEGate cannot run)" : "");
    }
    if (c.int_or("n_group", 1, 1, kMaxCount) != 1 || c.int_or("topk_group", 1, 1, kMaxCount) != 1)
      fail("{}: expert groups (n_group/topk_group above 1) are not supported", c.where);
    if (c.int_or("moe_layer_freq", 1, 1, kMaxCount) != 1)
      fail("{} must be 1 (every layer after the dense ones is MoE)", c.path("moe_layer_freq"));
    if (t.num_experts_per_tok == 0) fail("{} is missing for a MoE model", c.path("num_experts_per_tok"));
    if (t.num_experts_per_tok > t.n_routed_experts)
      fail("{} is {}, more than n_routed_experts {}", c.path("num_experts_per_tok"), t.num_experts_per_tok,
           t.n_routed_experts);
    if (t.routed_scaling_factor <= 0)
      fail("{} is {}, expected a positive number", c.path("routed_scaling_factor"), t.routed_scaling_factor);
  }
  if (t.use_mla) {
    t.kv_lora_rank = c.int_or("kv_lora_rank", t.kv_lora_rank, 1, kMaxDim);
    t.qk_nope_head_dim = c.int_or("qk_nope_head_dim", t.qk_nope_head_dim, 1, kMaxDim);
    t.qk_rope_head_dim = c.int_or("qk_rope_head_dim", t.qk_rope_head_dim, 2, kMaxDim);
    t.v_head_dim = c.int_or("v_head_dim", t.v_head_dim, 1, kMaxDim);
    if (t.qk_rope_head_dim % 2 != 0) fail("{} is {}, expected an even number", c.path("qk_rope_head_dim"), t.qk_rope_head_dim);
  } else {
    if (t.hidden_size % t.num_attention_heads != 0 || t.head_dim() % 2 != 0)
      fail("{}: hidden_size {} does not split into {} heads of an even size", c.where, t.hidden_size,
           t.num_attention_heads);
    if (t.num_attention_heads % t.num_key_value_heads != 0)
      fail("{}: num_attention_heads {} is not a multiple of num_key_value_heads {}", c.where, t.num_attention_heads,
           t.num_key_value_heads);
  }
  return t;
}

DeepseekVl2VisionConfig read_vision(const JsonObject& c) {
  DeepseekVl2VisionConfig v;
  // VL2's configs state these four; the reference's VisionEncoderConfig defaults (a different, 16-px tower)
  // would silently build the wrong model, so they are required.
  v.patch_size = c.require_int("patch_size", 1, 1024);
  v.width = c.require_int("width", 1, kMaxDim);
  v.layers = c.require_int("layers", 1, kMaxCount);
  v.mlp_ratio = c.require_number("mlp_ratio");
  v.image_size = c.int_or("image_size", 384, 1, 8192);
  v.heads = c.int_or("heads", 16, 1, kMaxCount);
  if (v.mlp_ratio <= 0 || v.n_ff() < 1) fail("{} is {}, expected a positive number", c.path("mlp_ratio"), v.mlp_ratio);
  if (v.width % v.heads != 0) fail("{}: width {} does not split into {} heads", c.where, v.width, v.heads);
  if (v.image_size < v.patch_size)
    fail("{}: image_size {} is smaller than patch_size {}", c.where, v.image_size, v.patch_size);
  if (c.bool_or("class_token", false)) fail("{}: a class token is not supported (DeepSeek-VL2 has none)", c.path("class_token"));
  if (!c.bool_or("ignore_head", true)) fail("{} is false: the MAP pooling head is not supported", c.path("ignore_head"));
  return v;
}

DeepseekVl2ProjectorConfig read_projector(const JsonObject& c) {
  DeepseekVl2ProjectorConfig p;
  if (!c.present()) return p;  // MlpProjectorConfig's defaults
  const std::string type = c.string_or("projector_type", "downsample_mlp_gelu");
  if (type != "downsample_mlp_gelu") fail("{} is '{}', only downsample_mlp_gelu is supported", c.path("projector_type"), type);
  if (c.int_or("depth", 2, 1, 64) != 2) fail("{} must be 2 (Linear, GELU, Linear)", c.path("depth"));
  if (c.int_or("mlp_ratio", 1, 1, 64) != 1) fail("{} must be 1", c.path("mlp_ratio"));
  if (c.bool_or("token_pooling", false)) fail("{} is not supported", c.path("token_pooling"));
  p.input_dim = c.int_or("input_dim", p.input_dim, 1, kMaxDim);
  p.n_embed = c.int_or("n_embed", p.n_embed, 1, kMaxDim);
  p.downsample_ratio = c.int_or("downsample_ratio", p.downsample_ratio, 1, 16);
  return p;
}

void read_rgb(const JsonObject& c, std::string_view key, float (&out)[3]) {
  const json* v = c.find(key);
  if (v == nullptr) return;
  if (!v->is_array() || v->size() != 3) fail("{} is {}, expected three numbers (R, G, B)", c.path(key), v->dump().substr(0, 60));
  for (size_t i = 0; i < 3; ++i) {
    if (!(*v)[i].is_number()) fail("{} entry {} is not a number", c.path(key), i);
    out[i] = (*v)[i].get<float>();
  }
}

}  // namespace

int64_t DeepseekVl2VisionConfig::n_ff() const { return static_cast<int64_t>(static_cast<double>(width) * mlp_ratio); }

DeepseekVl2Config DeepseekVl2Config::from_dir(const std::filesystem::path& dir) {
  const auto path = dir / "config.json";
  const json root = detail::read_json_file(path);
  if (!root.is_object()) fail("{}: expected a JSON object", path.string());
  const JsonObject top{&root, path.string()};
  const std::string model_type = top.string_or("model_type", "");
  if (model_type != "deepseek_vl_v2")
    fail("{}: model_type is '{}', expected 'deepseek_vl_v2' (DeepSeek-VL2)", path.string(), model_type);

  DeepseekVl2Config cfg;
  cfg.text = read_text(top.object("language_config"));
  cfg.vision = read_vision(top.object("vision_config"));
  cfg.projector = read_projector(top.object("projector_config", true));
  cfg.tile_tag = top.string_or("tile_tag", "2D");
  cfg.global_view_pos = top.string_or("global_view_pos", "head");
  if (cfg.tile_tag != "2D") fail("{} is '{}', only the 2D layout is supported", top.path("tile_tag"), cfg.tile_tag);
  if (cfg.global_view_pos != "head")
    fail("{} is '{}', only 'head' is supported", top.path("global_view_pos"), cfg.global_view_pos);

  if (const json* cr = top.find("candidate_resolutions")) {
    if (!cr->is_array() || cr->empty())
      fail("{} is {}, expected a list of [width, height] pairs", top.path("candidate_resolutions"), cr->dump().substr(0, 60));
    for (size_t i = 0; i < cr->size(); ++i) {
      const json& p = (*cr)[i];
      if (!p.is_array() || p.size() != 2 || !p[0].is_number_unsigned() || !p[1].is_number_unsigned() ||
          p[0].get<uint64_t>() == 0 || p[1].get<uint64_t>() == 0 || p[0].get<uint64_t>() > 65536 ||
          p[1].get<uint64_t>() > 65536)
        fail("{} entry {} is {}, expected [width, height] of positive integers", top.path("candidate_resolutions"), i,
             p.dump().substr(0, 60));
      cfg.candidate_resolutions.emplace_back(p[0].get<int64_t>(), p[1].get<int64_t>());
    }
  } else {
    cfg.candidate_resolutions = {{384, 384}};  // DeepseekVLV2Config's default
  }

  const auto proc_path = dir / "processor_config.json";
  if (std::filesystem::exists(proc_path)) {
    const json proc = detail::read_json_file(proc_path);
    if (!proc.is_object()) fail("{}: expected a JSON object", proc_path.string());
    const JsonObject p{&proc, proc_path.string()};
    read_rgb(p, "image_mean", cfg.image_mean);
    read_rgb(p, "image_std", cfg.image_std);
    for (int i = 0; i < 3; ++i) {
      if (!(cfg.image_std[i] > 0)) fail("{} entry {} is {}, expected a positive number", p.path("image_std"), i, cfg.image_std[i]);
      if (!(cfg.image_mean[i] >= 0 && cfg.image_mean[i] <= 1))
        fail("{} entry {} is {}, expected a number in [0, 1]", p.path("image_mean"), i, cfg.image_mean[i]);
    }
  }
  // The processor pads with tuple(int(x * 255) for x in image_mean).
  for (int i = 0; i < 3; ++i) cfg.pad_color[i] = static_cast<int>(static_cast<double>(cfg.image_mean[i]) * 255.0);
  return cfg;
}

}  // namespace navee::hf
