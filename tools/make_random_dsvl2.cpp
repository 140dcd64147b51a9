// navee-random-dsvl2: writes a deterministic random-weight DeepSeek-VL2 Hugging Face folder of a real
// model's shape (config.json, BF16 model.safetensors, tokenizer files), for `navee convert` and the
// benches (real shapes and layouts, random numbers: latency is real, answers are not).

#include <navee/core/error.hpp>
#include <navee/hf/random_checkpoint.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  CLI::App app{"Write a deterministic random-weight DeepSeek-VL2 Hugging Face folder of a real model's shape"};
  std::string preset = "vl2-tiny", out;
  uint64_t seed = 7;
  int layers = 0, vision_layers = 0;
  app.add_option("--preset", preset,
                 "tiny (the fixtures' shape) | vl2-tiny (deepseek-vl2-tiny, 6.7 GB) | vl2-small (deepseek-vl2-small, 32 GB)")
      ->capture_default_str();
  app.add_option("--layers", layers, "override the language model's number of layers");
  app.add_option("--vision-layers", vision_layers, "override the vision tower's number of blocks");
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  app.add_option("--out,-o", out, "output folder")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    navee::hf::RandomDsvl2Spec s = navee::hf::random_dsvl2_preset(preset);
    if (layers > 0) s.num_hidden_layers = layers;
    if (vision_layers > 0) s.vision_layers = vision_layers;
    s.seed = seed;
    const double params = static_cast<double>(navee::hf::random_dsvl2_parameters(s));
    std::fprintf(stderr, "writing %s: %s, %.2f B parameters (%.1f GB in BF16)\n", out.c_str(), s.name.c_str(),
                 params / 1e9, params * 2 / 1e9);
    navee::hf::write_random_dsvl2_folder(out, s);
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "navee-random-dsvl2: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
