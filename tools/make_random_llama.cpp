// navee-random-llama: writes a deterministic random-weight llama GGUF of a real model's shape, for the
// demo and benchmarks (real shapes and layouts, random numbers: latency is real, answers are not).

#include <navee/core/error.hpp>
#include <navee/model/random_llama.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>

int main(int argc, char** argv) {
  CLI::App app{"Write a deterministic random-weight llama GGUF of a real model's shape"};
  std::string preset = "tinyllama", type, vocab, out;
  uint64_t seed = 42;
  int layers = 0;
  app.add_option("--preset", preset,
                 "tiny | tiny-llava (LLaVA-1.6-Vicuna text scaled down, F16, demo vocabulary) | "
                 "tinyllama (TinyLlama-1.1B) | vicuna7b (Vicuna-7B / LLaVA-1.6 text)")
      ->capture_default_str();
  app.add_option("--type", type,
                 "f32 f16 bf16 q8_0 q4_0 q4_k q6_k q4_k_m (Q4_K + Q6_K mix); default: q4_k_m, f16 for tiny-llava");
  app.add_option("--vocab", vocab,
                 "none (no tokenizer metadata) | demo (a built-in word-level vocabulary, so prompts tokenise); "
                 "default: demo for tiny-llava, none otherwise")
      ->check(CLI::IsMember({"none", "demo"}));
  std::string vocab_from;
  app.add_option("--vocab-from", vocab_from,
                 "copy every tokenizer.* key of this GGUF (e.g. a LLaMA-2 model's 32000-piece vocabulary); the "
                 "model gets one token row per piece")
      ->excludes("--vocab");
  app.add_option("--layers", layers, "override the number of blocks");
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  app.add_option("--out,-o", out, "output .gguf")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    navee::RandomLlamaSpec s = navee::random_llama_preset(preset);
    if (layers > 0) s.n_layer = layers;
    s.seed = seed;
    // tiny-llava's preset carries its own type; the others keep the tool's historical default.
    if (!type.empty()) {
      navee::set_random_llama_type(s, type);
    } else if (preset != "tiny-llava") {
      navee::set_random_llama_type(s, "q4_k_m");
    }
    if (!vocab.empty()) navee::set_random_llama_vocabulary(s, vocab);
    if (!vocab_from.empty()) {
      s.vocabulary = navee::RandomVocabulary::File;
      s.vocabulary_file = vocab_from;
    }
    std::fprintf(stderr, "writing %s: %s\n", out.c_str(), navee::describe(s).c_str());
    const auto bytes = navee::write_random_llama(out, s);
    std::fprintf(stderr, "wrote %.1f MiB\n", static_cast<double>(bytes) / (1024.0 * 1024.0));
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "navee-random-llama: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
