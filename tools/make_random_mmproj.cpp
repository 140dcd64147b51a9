// navee-random-mmproj: writes a deterministic random-weight mmproj GGUF (CLIP ViT + LLaVA MLP projector,
// the legacy converter's layout) for the demo and benchmarks: real shapes and image geometry, random
// numbers, so vision latency is real and the image rows mean nothing.

#include <navee/core/error.hpp>
#include <navee/model/random_clip.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  CLI::App app{"Write a deterministic random-weight LLaVA mmproj GGUF (CLIP ViT + MLP projector)"};
  std::string preset = "tiny", out;
  bool llava15 = false;
  uint64_t seed = 7;
  app.add_option("--preset", preset,
                 "tiny (the fixtures' shape: projector to 128, fits tiny-llava) | vit-l-336 (CLIP ViT-L/14-336 as "
                 "LLaVA-1.6 uses it, projector to 4096)")
      ->capture_default_str();
  app.add_flag("--llava15", llava15,
               "LLaVA-1.5 file: one 336x336 image, no anyres grid pinpoints or image newline (default: LLaVA-1.6)");
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  app.add_option("--out,-o", out, "output .gguf")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    navee::RandomClipSpec s = navee::random_clip_preset(preset);
    s.anyres = !llava15;
    s.seed = seed;
    std::fprintf(stderr, "writing %s: %s (%s), width %lld x %d blocks, projector to %lld\n", out.c_str(),
                 s.name.c_str(), s.anyres ? "LLaVA-1.6 anyres" : "LLaVA-1.5", static_cast<long long>(s.n_embd),
                 s.n_layer, static_cast<long long>(s.n_out));
    const auto bytes = navee::write_random_clip(out, s);
    std::fprintf(stderr, "wrote %.1f MiB\n", static_cast<double>(bytes) / (1024.0 * 1024.0));
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "navee-random-mmproj: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
