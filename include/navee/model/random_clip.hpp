#pragma once
// Deterministic random-weight mmproj GGUF files (CLIP ViT + LLaVA MLP projector) in the legacy converter's
// layout that downloaded LLaVA files have: for benchmarks and the demo when no real mmproj is at hand.

#include <navee/core/dtype.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace navee {

struct RandomClipSpec {
  std::string name = "random-clip";
  int64_t image_size = 336;
  int64_t patch_size = 14;
  int64_t n_embd = 64;
  int64_t n_ff = 256;
  int n_layer = 3;         // blocks stored (the legacy converter already dropped CLIP's last one)
  int n_head = 4;
  int64_t n_out = 128;     // projector output = the text model's n_embd
  bool anyres = true;      // LLaVA-1.6: grid pinpoints, spatial_unpad, image newline
  DType type = DType::F16; // 2-D weights; norms and biases stay f32
  uint64_t seed = 7;
};

// "tiny" (the fixtures' shape) or "vit-l-336" (CLIP ViT-L/14-336 as LLaVA-1.6 uses it: width 1024,
// 23 stored blocks, 16 heads, n_ff 4096, projector to 4096). Throws for other names.
RandomClipSpec random_clip_preset(std::string_view name);

uint64_t write_random_clip(const std::filesystem::path& path, const RandomClipSpec& spec);

}  // namespace navee
