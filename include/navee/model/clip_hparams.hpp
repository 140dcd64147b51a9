#pragma once
// Hyper-parameters of a CLIP ViT vision encoder + LLaVA projector from an mmproj GGUF (llama.cpp's
// `clip` architecture), read with llama.cpp's key names.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace navee::gguf {
class Reader;
}

namespace navee {

// clip.use_gelu / clip.use_silu; neither: quick-GELU. A deepseek-vl2 mmproj's SigLIP tower uses the tanh
// approximation (timm's GELU(approximate='tanh'): docs/deepseek-vl2.md), whatever the keys say.
enum class ClipActivation { QuickGelu, Gelu, Silu, GeluTanh };
// clip.projector_type "mlp" / "mlp_norm" / "deepseek-vl2" (SigLIP tower, 2x2 unfold + MLP).
enum class ClipProjector { Mlp, MlpNorm, DeepseekVl2 };

// DeepSeek-VL2's dynamic tiling (clip.vision.deepseek_vl2.*): the canvases a local view may take, the
// ImageOps.pad fill, and the projector's unfold size.
struct DeepseekVl2Tiling {
  std::vector<std::array<int, 2>> candidates;  // [width, height], list order (ties pick the earlier)
  std::array<uint8_t, 3> pad_color{127, 127, 127};
  int downsample = 2;
};

struct ClipHparams {
  int64_t image_size = 0;      // clip.vision.image_size (336)
  int64_t patch_size = 0;      // clip.vision.patch_size (14)
  int64_t n_embd = 0;          // clip.vision.embedding_length
  int64_t n_ff = 0;            // clip.vision.feed_forward_length
  int n_layer = 0;             // clip.vision.block_count: blocks STORED in the file
  int n_head = 0;              // clip.vision.attention.head_count
  int head_dim = 0;            // n_embd / n_head
  float eps = 1e-5f;           // clip.vision.attention.layer_norm_epsilon
  int64_t projection_dim = 0;  // clip.vision.projection_dim as written (legacy files write 768 whatever the
                               // projector's real width: the model takes that from the projector tensors)
  std::array<float, 3> image_mean{};  // clip.vision.image_mean
  std::array<float, 3> image_std{};   // clip.vision.image_std
  // clip.vision.feature_layer: k = the hidden state after k blocks (0 = embeddings after pre-LN), as HF's
  // hidden_states[k]; several are concatenated along the features. Absent: {n_layer}, every stored block
  // (the legacy converter already dropped CLIP's last block; llama.cpp drops one more, wrongly).
  std::vector<int> feature_layers;
  ClipActivation activation = ClipActivation::QuickGelu;
  ClipProjector projector = ClipProjector::Mlp;
  bool class_embd = true;    // CLIP's CLS token at position 0; SigLIP (deepseek-vl2) has none
  DeepseekVl2Tiling dsvl2;   // deepseek-vl2 only

  // Whole patches per side: SigLIP-384/14 covers pixels 0..377 and ignores the rest, as timm does.
  int64_t patches_per_side() const { return image_size / patch_size; }
  int64_t n_patches() const { return patches_per_side() * patches_per_side(); }  // 576 image tokens
  int64_t n_positions() const { return n_patches() + (class_embd ? 1 : 0); }     // + CLS
  // Rows the projector gives per tile: every patch, or deepseek-vl2's ceil(side / 2)^2 unfolded blocks.
  int64_t n_tile_tokens() const {
    if (projector != ClipProjector::DeepseekVl2) return n_patches();
    const int64_t s = (patches_per_side() + dsvl2.downsample - 1) / dsvl2.downsample;
    return s * s;
  }
  int blocks_to_run() const;  // the deepest feature layer

  // Throws navee::Error naming the file and key for a missing, ill-typed or inconsistent value.
  static ClipHparams from_gguf(const gguf::Reader& file);
};

}  // namespace navee
