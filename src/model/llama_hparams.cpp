#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/llama_hparams.hpp>

#include "model/deepseek_load.hpp"

#include <cmath>

namespace navee {

namespace {

int64_t positive(const gguf::Reader& f, const std::string& key, int64_t v, int64_t max) {
  if (v <= 0 || v > max) fail("{}: metadata '{}' = {}: expected 1 .. {}", f.display_name(), key, v, max);
  return v;
}

}  // namespace

LlamaHparams LlamaHparams::from_gguf(const gguf::Reader& f) {
  LlamaHparams hp;
  hp.architecture = f.require_string("general.architecture");
  // Every llama-family model (LLaMA, LLaMA-2, Vicuna, Mistral-7B, TinyLlama) is "llama" in GGUF; the
  // DeepSeekMoE decoders share its block skeleton (RMSNorm, residuals, SwiGLU experts).
  const bool deepseek = hp.architecture == "deepseek" || hp.architecture == "deepseek2";
  if (hp.architecture != "llama" && !deepseek)
    fail("{}: general.architecture is '{}'; navee's decoder runs 'llama' (LLaMA, LLaMA-2, Vicuna, Mistral), "
         "'deepseek' and 'deepseek2' (DeepSeekMoE, e.g. DeepSeek-VL2)",
         f.display_name(), hp.architecture);
  const std::string a = hp.architecture + ".";

  constexpr int64_t kMaxDim = int64_t{1} << 20;
  hp.n_embd = positive(f, a + "embedding_length", f.require_int(a + "embedding_length"), kMaxDim);
  hp.n_layer = static_cast<int>(positive(f, a + "block_count", f.require_int(a + "block_count"), 4096));
  hp.n_ff = positive(f, a + "feed_forward_length", f.require_int(a + "feed_forward_length"), kMaxDim);
  hp.n_head = static_cast<int>(positive(f, a + "attention.head_count", f.require_int(a + "attention.head_count"), 4096));
  hp.n_head_kv = static_cast<int>(
      positive(f, a + "attention.head_count_kv", f.get_int(a + "attention.head_count_kv").value_or(hp.n_head), 4096));
  hp.n_ctx_train = positive(f, a + "context_length", f.get_int(a + "context_length").value_or(4096), int64_t{1} << 26);
  if (hp.n_head % hp.n_head_kv != 0)
    fail("{}: attention.head_count {} is not a multiple of attention.head_count_kv {}", f.display_name(), hp.n_head,
         hp.n_head_kv);
  hp.rms_eps = static_cast<float>(f.get_float(a + "attention.layer_norm_rms_epsilon").value_or(1e-5));
  if (!(hp.rms_eps > 0.0f) || !std::isfinite(hp.rms_eps))
    fail("{}: attention.layer_norm_rms_epsilon must be a positive number", f.display_name());
  // Latent attention has its own head geometry and rope slice (deepseek_hparams.cpp).
  if (hp.architecture == "deepseek2") {
    read_deepseek2_attention(f, hp);
    read_deepseek_moe(f, hp);
    return hp;
  }
  if (const auto kl = f.get_int(a + "attention.key_length")) {
    hp.head_dim = static_cast<int>(positive(f, a + "attention.key_length", *kl, 65536));
    if (const auto vl = f.get_int(a + "attention.value_length"); vl && *vl != *kl)
      fail("{}: attention.value_length {} differs from key_length {}; not a llama-family layout", f.display_name(), *vl,
           *kl);
  } else {
    if (hp.n_embd % hp.n_head != 0)
      fail("{}: embedding_length {} is not a multiple of attention.head_count {}", f.display_name(), hp.n_embd,
           hp.n_head);
    hp.head_dim = static_cast<int>(hp.n_embd / hp.n_head);
  }

  // Rope: llama uses ggml's "normal" (adjacent pairs) rotation; the converter already permuted q/k.
  hp.rope.style = RopeStyle::Adjacent;
  hp.rope.n_rot = static_cast<int>(f.get_int(a + "rope.dimension_count").value_or(hp.head_dim));
  if (hp.rope.n_rot <= 0 || hp.rope.n_rot > hp.head_dim || hp.rope.n_rot % 2 != 0)
    fail("{}: rope.dimension_count {} must be even and in 2 .. head_dim {}", f.display_name(), hp.rope.n_rot,
         hp.head_dim);
  hp.rope.freq_base = static_cast<float>(f.get_float(a + "rope.freq_base").value_or(10000.0));
  if (!(hp.rope.freq_base > 0.0f)) fail("{}: rope.freq_base must be positive", f.display_name());

  // Rope scaling as llama.cpp reads it: rope.scaling.type + factor, or the older rope.scale_linear.
  float factor = 1.0f;
  const auto scaling_type = f.get_string(a + "rope.scaling.type");
  if (scaling_type && *scaling_type != "none" && *scaling_type != "linear")
    fail("{}: rope.scaling.type '{}' is not supported (navee runs 'none' and 'linear')", f.display_name(),
         *scaling_type);
  if (!scaling_type || *scaling_type == "linear") {
    if (const auto s = f.get_float(a + "rope.scaling.factor")) factor = static_cast<float>(*s);
    else if (const auto s2 = f.get_float(a + "rope.scale_linear")) factor = static_cast<float>(*s2);
  }
  if (factor == 0.0f) factor = 1.0f;  // llama.cpp treats 0 as "not set"
  if (!(factor > 0.0f)) fail("{}: rope scaling factor must be positive", f.display_name());
  hp.rope.freq_scale = 1.0f / factor;

  // `deepseek` is llama attention (the converter permuted q/k for adjacent-pair rope, as for llama) with
  // DeepSeekMoE feed-forward blocks.
  if (deepseek) {
    read_deepseek_moe(f, hp);
    return hp;
  }
  if (f.find(a + "expert_count") != nullptr && f.get_int(a + "expert_count").value_or(0) > 0)
    fail("{}: mixture-of-experts models ({}expert_count) are not supported for architecture '{}' (navee runs "
         "experts for 'deepseek' and 'deepseek2')",
         f.display_name(), a, hp.architecture);
  return hp;
}

}  // namespace navee
