#pragma once
// Deterministic random-weight llama GGUF files of any shape and weight mix: what the tests, the demo and
// the benchmarks run when no real model is at hand (real shapes, real layouts, random numbers).

#include <navee/core/dtype.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

namespace navee {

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
};

// Writes the model (atomically) and returns its size in bytes. Throws navee::Error when a type has no
// quantizer or a dimension is not a multiple of the type's block size.
uint64_t write_random_llama(const std::filesystem::path& path, const RandomLlamaSpec& spec);

// The spec's text form for logs: "TinyLlama-shape q4_K_M (2048 x 22 blocks, vocab 32000)".
std::string describe(const RandomLlamaSpec& spec);

}  // namespace navee
