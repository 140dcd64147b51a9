#pragma once
// Deterministic random-weight llama GGUF files of any shape and weight mix: what the tests, the demo and
// the benchmarks run when no real model is at hand (real shapes, real layouts, random numbers).

#include <navee/core/dtype.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace navee {

// Which tokenizer metadata the file gets. None: no tokenizer.ggml.* keys (weights only, for kernels and
// latency). Demo: the built-in demo vocabulary (model/demo_vocabulary.hpp), so that prompts tokenise and
// `navee run` / `navee profile` work; n_vocab is then the vocabulary's size. File: every tokenizer.* key
// of another GGUF (`vocabulary_file`, e.g. a LLaMA-2 model's 32000 pieces), so that tools that refuse a
// file without a vocabulary (llama.cpp's llama-bench) run it; n_vocab is then that vocabulary's size.
enum class RandomVocabulary { None, Demo, File };

struct RandomLlamaSpec {
  std::string name = "random-llama";
  int64_t n_vocab = 1024;
  int64_t n_embd = 256;
  int n_layer = 4;
  int n_head = 8;
  int n_head_kv = 2;
  int64_t n_ff = 512;
  int64_t n_ctx = 4096;
  float rope_freq_base = 10000.0f;
  float rms_eps = 1e-5f;
  uint64_t seed = 42;
  bool tied_output = false;  // omit output.weight (the head reuses token_embd)
  // Weight types. `mix_q6k` makes a llama.cpp-style Q4_K_M mix: output.weight, and attn_v / ffn_down of
  // every other block, in Q6_K; the rest in `type`.
  DType type = DType::F32;
  bool mix_q6k = false;
  RandomVocabulary vocabulary = RandomVocabulary::None;
  std::filesystem::path vocabulary_file;  // for RandomVocabulary::File
};

// Real models' shapes: "tiny" (the fixtures' layout), "tinyllama" (TinyLlama-1.1B: 2048 x 22 blocks, 32
// heads / 4 KV heads, n_ff 5632, vocab 32000), "vicuna7b" (Vicuna-7B / LLaVA-1.6 text: 4096 x 32, 32 / 32,
// 11008, vocab 32000), "tiny-llava" (LLaVA-1.6-Vicuna's text model scaled down as the fixtures are:
// 128 x 8 blocks, 4 heads / 4 KV heads, n_ff 384, F16, with the demo vocabulary). Throws navee::Error
// naming the presets for an unknown name.
RandomLlamaSpec random_llama_preset(std::string_view name);
// Sets the weight type from ggml's names, plus "q4_k_m" (Q4_K with the Q6_K mix). Throws for unknown names.
void set_random_llama_type(RandomLlamaSpec& spec, std::string_view type);
// "none" or "demo"; "demo" also sets n_vocab to the demo vocabulary's size. Throws for other names.
void set_random_llama_vocabulary(RandomLlamaSpec& spec, std::string_view vocabulary);

// Writes the model (atomically) and returns its size in bytes. With a vocabulary, token_embd and output
// have one row per piece of it, whatever spec.n_vocab says. Throws navee::Error when a type has no
// quantizer or a dimension is not a multiple of the type's block size.
uint64_t write_random_llama(const std::filesystem::path& path, const RandomLlamaSpec& spec);

// The spec's text form for logs: "TinyLlama-shape q4_K_M (2048 x 22 blocks, vocab 32000)".
std::string describe(const RandomLlamaSpec& spec);

}  // namespace navee
