#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/core/quant.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>
#include <navee/model/demo_vocabulary.hpp>
#include <navee/model/random_llama.hpp>

#include "model/random_weights.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

namespace navee {

using random_weights::ModelBuilder;

RandomLlamaSpec random_llama_preset(std::string_view name) {
  RandomLlamaSpec s;
  if (name == "tinyllama") {
    s.name = "TinyLlama-1.1B-shape";
    s.n_vocab = 32000, s.n_embd = 2048, s.n_layer = 22, s.n_head = 32, s.n_head_kv = 4, s.n_ff = 5632;
    s.n_ctx = 2048;
  } else if (name == "vicuna7b") {
    s.name = "Vicuna-7B-shape";
    s.n_vocab = 32000, s.n_embd = 4096, s.n_layer = 32, s.n_head = 32, s.n_head_kv = 32, s.n_ff = 11008;
    s.n_ctx = 4096;
  } else if (name == "tiny-llava") {
    s.name = "tiny-LLaVA-1.6-Vicuna-shape";
    s.n_embd = 128, s.n_layer = 8, s.n_head = 4, s.n_head_kv = 4, s.n_ff = 384;
    s.type = DType::F16;
    set_random_llama_vocabulary(s, "demo");
  } else if (name != "tiny") {
    fail("unknown model shape '{}': expected tiny, tiny-llava, tinyllama or vicuna7b", name);
  }
  return s;
}

void set_random_llama_type(RandomLlamaSpec& spec, std::string_view type) {
  if (type == "q4_k_m") {
    spec.type = DType::Q4_K;
    spec.mix_q6k = true;
    return;
  }
  const auto t = dtype_from_name(type);
  if (!t) fail("unknown weight type '{}' (ggml's names such as f16, q8_0, q4_k, or q4_k_m)", type);
  spec.type = *t;
  spec.mix_q6k = false;
}

void set_random_llama_vocabulary(RandomLlamaSpec& spec, std::string_view vocabulary) {
  if (vocabulary == "none") {
    spec.vocabulary = RandomVocabulary::None;
  } else if (vocabulary == "demo") {
    spec.vocabulary = RandomVocabulary::Demo;
    spec.n_vocab = demo_vocabulary().size();
  } else {
    fail("unknown vocabulary '{}': expected none or demo", vocabulary);
  }
}

std::string describe(const RandomLlamaSpec& s) {
  return fmt::format("{} {}{} ({} x {} blocks, {} heads / {} kv, n_ff {}, vocab {})", s.name, dtype_name(s.type),
                     s.mix_q6k ? "+q6_K mix" : "", s.n_embd, s.n_layer, s.n_head, s.n_head_kv, s.n_ff, s.n_vocab) +
         (s.vocabulary == RandomVocabulary::Demo ? ", demo vocabulary" : "") +
         (s.vocabulary == RandomVocabulary::File ? ", vocabulary of " + s.vocabulary_file.string() : "");
}

uint64_t write_random_llama(const std::filesystem::path& path, const RandomLlamaSpec& s) {
  if (s.n_head <= 0 || s.n_head_kv <= 0 || s.n_head % s.n_head_kv != 0 || s.n_embd % s.n_head != 0)
    fail("random model '{}': heads {} / kv heads {} do not divide n_embd {}", s.name, s.n_head, s.n_head_kv, s.n_embd);
  ModelBuilder b(s.name, s.seed);
  auto& w = b.writer();
  w.set_string("general.architecture", "llama");
  w.set_string("general.name", s.name);
  w.set_u32("llama.context_length", static_cast<uint32_t>(s.n_ctx));
  w.set_u32("llama.embedding_length", static_cast<uint32_t>(s.n_embd));
  w.set_u32("llama.block_count", static_cast<uint32_t>(s.n_layer));
  w.set_u32("llama.feed_forward_length", static_cast<uint32_t>(s.n_ff));
  w.set_u32("llama.attention.head_count", static_cast<uint32_t>(s.n_head));
  w.set_u32("llama.attention.head_count_kv", static_cast<uint32_t>(s.n_head_kv));
  w.set_u32("llama.rope.dimension_count", static_cast<uint32_t>(s.n_embd / s.n_head));
  w.set_f32("llama.rope.freq_base", s.rope_freq_base);
  w.set_f32("llama.attention.layer_norm_rms_epsilon", s.rms_eps);
  w.set_u32("general.quantization_version", 2);
  int64_t n_vocab = s.n_vocab;
  if (s.vocabulary == RandomVocabulary::Demo) {
    const SentencePieceVocabulary vocabulary = demo_vocabulary();
    set_tokenizer_metadata(w, vocabulary);
    n_vocab = vocabulary.size();
  } else if (s.vocabulary == RandomVocabulary::File) {
    const auto donor = gguf::Reader::open(s.vocabulary_file);
    const gguf::Array& tokens = donor->require_array("tokenizer.ggml.tokens");
    if (tokens.items.empty()) fail("{}: tokenizer.ggml.tokens is empty", s.vocabulary_file.string());
    for (const auto& [key, value] : donor->metadata())
      if (key.rfind("tokenizer.", 0) == 0) w.set(key, value);
    n_vocab = static_cast<int64_t>(tokens.items.size());
  }

  const DType q6 = s.mix_q6k ? DType::Q6_K : s.type;
  const int64_t head_dim = s.n_embd / s.n_head;
  const int64_t kv_dim = head_dim * s.n_head_kv;
  b.matrix("token_embd.weight", s.n_embd, n_vocab, s.type);
  b.norm("output_norm.weight", s.n_embd);
  if (!s.tied_output) b.matrix("output.weight", s.n_embd, n_vocab, q6);
  for (int i = 0; i < s.n_layer; ++i) {
    const std::string p = fmt::format("blk.{}.", i);
    // llama.cpp's Q4_K_M keeps attn_v and ffn_down in Q6_K for part of the blocks; every other one here.
    const DType sensitive = (i % 2 == 0) ? q6 : s.type;
    b.norm(p + "attn_norm.weight", s.n_embd);
    b.matrix(p + "attn_q.weight", s.n_embd, s.n_embd, s.type);
    b.matrix(p + "attn_k.weight", s.n_embd, kv_dim, s.type);
    b.matrix(p + "attn_v.weight", s.n_embd, kv_dim, sensitive);
    b.matrix(p + "attn_output.weight", s.n_embd, s.n_embd, s.type);
    b.norm(p + "ffn_norm.weight", s.n_embd);
    b.matrix(p + "ffn_gate.weight", s.n_embd, s.n_ff, s.type);
    b.matrix(p + "ffn_up.weight", s.n_embd, s.n_ff, s.type);
    b.matrix(p + "ffn_down.weight", s.n_ff, s.n_embd, sensitive);
  }
  Progress progress(fmt::format("writing {}", path.filename().string()), b.n_sources(), "tensors");
  b.set_progress(&progress);
  w.write(path);
  progress.finish();
  return std::filesystem::file_size(path);
}

}  // namespace navee
