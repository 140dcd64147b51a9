// DeepSeekMoE hyper-parameters with llama.cpp's keys (src/llama-model.cpp, LLM_ARCH_DEEPSEEK/DEEPSEEK2;
// conversion/deepseek.py writes them): defaults are llama.cpp's where it has one.

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>

#include "model/deepseek_load.hpp"

#include <cmath>
#include <string>

namespace navee {

namespace {

int64_t in_range(const gguf::Reader& f, const std::string& key, int64_t v, int64_t lo, int64_t hi) {
  if (v < lo || v > hi) fail("{}: metadata '{}' = {}: expected {} .. {}", f.display_name(), key, v, lo, hi);
  return v;
}

int64_t required(const gguf::Reader& f, const std::string& key, int64_t lo, int64_t hi) {
  return in_range(f, key, f.require_int(key), lo, hi);
}

}  // namespace

void read_deepseek2_attention(const gguf::Reader& f, LlamaHparams& hp) {
  const std::string a = hp.architecture + ".";
  DeepseekHparams& ds = hp.deepseek.emplace();
  ds.mla = true;
  constexpr int64_t kMaxHead = 65536;
  if (const auto q_lora = f.get_int(a + "attention.q_lora_rank"))
    ds.q_lora_rank = static_cast<int>(in_range(f, a + "attention.q_lora_rank", *q_lora, 0, kMaxHead));
  ds.kv_lora_rank = static_cast<int>(required(f, a + "attention.kv_lora_rank", 1, kMaxHead));
  ds.qk_rope = static_cast<int>(required(f, a + "rope.dimension_count", 2, kMaxHead));
  if (ds.qk_rope % 2 != 0) fail("{}: {}rope.dimension_count {} must be even", f.display_name(), a, ds.qk_rope);
  // Files written since llama.cpp's MLA change store the per-head dims as *_mla and the cache row
  // (kv_lora + rope, one "head") as key_length; older files store the per-head dims as key/value_length.
  const bool split_keys = f.find(a + "attention.key_length_mla") != nullptr;
  const std::string k_key = a + (split_keys ? "attention.key_length_mla" : "attention.key_length");
  const std::string v_key = a + (split_keys ? "attention.value_length_mla" : "attention.value_length");
  const int qk_head = static_cast<int>(required(f, k_key, ds.qk_rope + 1, kMaxHead));
  ds.v_head_dim = static_cast<int>(required(f, v_key, 1, kMaxHead));
  ds.qk_nope = qk_head - ds.qk_rope;
  if (split_keys) {
    if (const auto kl = f.get_int(a + "attention.key_length"); kl && *kl != ds.mla_cache_width())
      fail("{}: {}attention.key_length {} is not kv_lora_rank + rope.dimension_count = {}", f.display_name(), a, *kl,
           ds.mla_cache_width());
  }
  hp.head_dim = qk_head;

  // Rope on the rope slice only, ggml's "normal" rotation of pairs (2i, 2i+1): the reference's
  // de-interleave + rotate-half permutes q_pe and k_pe the same way, so every score is the same.
  hp.rope.style = RopeStyle::Adjacent;
  hp.rope.n_rot = ds.qk_rope;
  hp.rope.freq_base = static_cast<float>(f.get_float(a + "rope.freq_base").value_or(10000.0));
  if (!(hp.rope.freq_base > 0.0f)) fail("{}: {}rope.freq_base must be positive", f.display_name(), a);
  hp.rope.freq_scale = 1.0f;
  const auto scaling = f.get_string(a + "rope.scaling.type");
  if (scaling && *scaling != "none")
    fail("{}: {}rope.scaling.type '{}': navee runs deepseek2 without rope scaling (YaRN is not implemented; "
         "DeepSeek-VL2-Small has none)",
         f.display_name(), a, *scaling);
  ds.kq_scale = 1.0f / std::sqrt(static_cast<float>(qk_head));
}

void read_deepseek_moe(const gguf::Reader& f, LlamaHparams& hp) {
  const std::string a = hp.architecture + ".";
  DeepseekHparams& ds = hp.deepseek ? *hp.deepseek : hp.deepseek.emplace();
  ds.n_leading_dense = static_cast<int>(
      in_range(f, a + "leading_dense_block_count", f.get_int(a + "leading_dense_block_count").value_or(0), 0, hp.n_layer));
  constexpr int64_t kMaxExperts = 4096;
  ds.n_expert = static_cast<int>(required(f, a + "expert_count", 1, kMaxExperts));
  ds.n_expert_used = static_cast<int>(required(f, a + "expert_used_count", 1, ds.n_expert));
  ds.n_expert_shared = static_cast<int>(
      in_range(f, a + "expert_shared_count", f.get_int(a + "expert_shared_count").value_or(0), 0, kMaxExperts));
  ds.n_ff_exp = required(f, a + "expert_feed_forward_length", 1, int64_t{1} << 20);
  ds.expert_weights_scale = static_cast<float>(f.get_float(a + "expert_weights_scale").value_or(1.0));
  // llama.cpp reads 0 as "not set" for this key's older writers.
  if (ds.expert_weights_scale == 0.0f) ds.expert_weights_scale = 1.0f;
  if (!(ds.expert_weights_scale > 0.0f) || !std::isfinite(ds.expert_weights_scale))
    fail("{}: {}expert_weights_scale must be a positive number", f.display_name(), a);
  ds.expert_weights_norm = f.get_bool(a + "expert_weights_norm").value_or(false);
  // 0 (none) or absent: llama.cpp's default for deepseek2, softmax.
  const int64_t gating = f.get_int(a + "expert_gating_func").value_or(0);
  if (gating == 0 || gating == 1) {
    ds.gating = ExpertGating::Softmax;
  } else if (gating == 2) {
    ds.gating = ExpertGating::Sigmoid;
  } else {
    fail("{}: {}expert_gating_func = {}: expected 1 (softmax) or 2 (sigmoid)", f.display_name(), a, gating);
  }
  for (const char* key : {"expert_group_count", "expert_group_used_count"})
    if (const auto v = f.get_int(a + key); v && *v > 1)
      fail("{}: {}{} = {}: group-limited expert routing is not supported (navee runs greedy top-k)",
           f.display_name(), a, key, *v);
}

}  // namespace navee
