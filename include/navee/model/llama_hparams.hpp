#pragma once
// Hyper-parameters of a llama-family decoder (llama, LLaMA-2, Vicuna, Mistral: all `llama` in GGUF; and
// the DeepSeekMoE decoders `deepseek` / `deepseek2`), read with llama.cpp's key names and defaults.

#include <navee/kernels/ops.hpp>
#include <navee/model/deepseek_hparams.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace navee::gguf {
class Reader;
}

namespace navee {

struct LlamaHparams {
  std::string architecture;  // general.architecture
  int64_t n_vocab = 0;       // rows of token_embd.weight
  int64_t n_ctx_train = 0;   // <arch>.context_length
  int64_t n_embd = 0;        // <arch>.embedding_length
  int n_layer = 0;           // <arch>.block_count
  int64_t n_ff = 0;          // <arch>.feed_forward_length
  int n_head = 0;            // <arch>.attention.head_count
  int n_head_kv = 0;         // <arch>.attention.head_count_kv (default: n_head)
  int head_dim = 0;          // <arch>.attention.key_length (default: n_embd / n_head)
  float rms_eps = 1e-5f;     // <arch>.attention.layer_norm_rms_epsilon
  RopeParams rope;           // <arch>.rope.{dimension_count,freq_base,scaling.*}
  // Set for `deepseek` / `deepseek2`: routed experts and, for deepseek2, latent attention. For deepseek2
  // head_dim is the query/key head (nope + rope) and rope covers the rope slice only.
  std::optional<DeepseekHparams> deepseek;

  // Throws navee::Error naming the file and key for a missing or inconsistent value, and for
  // architectures or features navee does not run (with what it does run).
  static LlamaHparams from_gguf(const gguf::Reader& file);
};

}  // namespace navee
