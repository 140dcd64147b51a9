#pragma once
// A CLIP ViT vision encoder and its LLaVA projector, loaded from an mmproj GGUF, weights as views into the
// map. Follows the reference model (HF CLIPVisionModel + LlavaMultiModalProjector), not llama.cpp's graph:
// the CLS token comes first at position 0, and the projector sees the patch rows only.
//
// Legacy mmproj quirks accepted: CLIP's fc1 (n_embd -> n_ff) stored as ffn_down and fc2 as ffn_up
// (told apart by shape), the newline vector as model.image_newline (newer files: v.image_newline).

#include <navee/core/thread_pool.hpp>
#include <navee/kernels/gemm.hpp>
#include <navee/kernels/matmul.hpp>
#include <navee/model/clip_hparams.hpp>
#include <navee/model/llama_model.hpp>  // NormWeight: a 1-D f32 vector (norm scales, biases)

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace navee::gguf {
class Reader;
}

namespace navee {

struct ClipLinear {
  WeightMatrix w;  // [rows = out][cols = in]
  NormWeight b;    // [out]; n == 0 when the file has no bias
};

struct ClipNorm {
  NormWeight w, b;
};

struct ClipBlock {
  ClipNorm ln1, ln2;
  ClipLinear q, k, v, out;
  ClipLinear fc1;  // n_embd -> n_ff
  ClipLinear fc2;  // n_ff -> n_embd
};

class ClipVisionModel {
 public:
  // precision: how the linear layers may round (gemm.hpp): Bf16 runs F16 weights as bf16 pairs where the
  // CPU has AVX-512 BF16, about twice as fast and off by bf16 rounding (docs/numerics.md).
  static std::shared_ptr<const ClipVisionModel> load(const std::filesystem::path& path,
                                                     GemmPrecision precision = GemmPrecision::Exact);
  static std::shared_ptr<const ClipVisionModel> from_reader(std::shared_ptr<const gguf::Reader> file,
                                                            GemmPrecision precision = GemmPrecision::Exact);

  const ClipHparams& hparams() const { return hp_; }
  GemmPrecision precision() const { return precision_; }
  const gguf::Reader& file() const { return *file_; }
  int64_t n_image_tokens() const { return hp_.n_tile_tokens(); }  // rows per tile (576; deepseek-vl2: 196)
  int64_t n_output_embd() const { return n_out_; }           // projector output width (= text n_embd)
  int64_t tile_floats() const { return 3 * hp_.image_size * hp_.image_size; }
  // model.image_newline / v.image_newline [n_output_embd], or nullopt when the file has none.
  std::optional<std::span<const float>> image_newline() const;
  const ClipBlock& block(int i) const { return blocks_.at(static_cast<size_t>(i)); }
  // deepseek-vl2: v.view_seperator [n_output_embd] (between the global view and the local tiles).
  std::optional<std::span<const float>> view_separator() const;
  // deepseek-vl2: the SigLIP tower's output after its final LayerNorm, [n_tiles][n_patches][n_embd] (the
  // projector's input; siglip_forward.cpp).
  std::vector<float> tower_features(std::span<const float> pixels, int64_t n_tiles, ThreadPool& pool) const;

  // Encodes n_tiles tiles of normalised pixels, each [3][image_size][image_size] (planar RGB,
  // (x/255 - mean) / std), into out = [n_tiles][n_image_tokens][n_output_embd]. Throws navee::Error when
  // the spans have the wrong size.
  void encode(std::span<const float> pixels, int64_t n_tiles, std::span<float> out, ThreadPool& pool) const;
  std::vector<float> encode(std::span<const float> pixels, int64_t n_tiles, ThreadPool& pool) const;

 private:
  ClipVisionModel() = default;
  friend struct ClipLoader;
  // The deepseek-vl2 forward (siglip_forward.cpp); tower_out receives the tower features when set.
  void encode_siglip(std::span<const float> pixels, int64_t n_tiles, std::span<float> out,
                     std::vector<float>* tower_out, ThreadPool& pool) const;
  // The ViT trunk both towers share (clip_model_forward.cpp). embed_patches: the tiles' patch rows (the
  // conv as one product), CLS first where the tower has one, position embeddings, pre-LN where present:
  // [n_tiles][n_positions][n_embd]. run_blocks: blocks 0 .. n_blocks-1 on those rows in place (products
  // on every tile's rows at once, attention per tile), after_block(l) after block l-1 (l = 1 .. n_blocks).
  std::vector<float> embed_patches(std::span<const float> pixels, int64_t n_tiles, ThreadPool& pool) const;
  void run_blocks(std::vector<float>& x, int64_t n_tiles, int n_blocks, const std::function<void(int)>& after_block,
                  ThreadPool& pool) const;

  std::shared_ptr<const gguf::Reader> file_;
  ClipHparams hp_;
  WeightMatrix patch_embd_;  // [n_embd][3 * patch * patch], each row ordered channel, y, x (ggml's conv kernel)
  NormWeight patch_bias_;    // n == 0 when absent
  NormWeight class_embd_;
  WeightMatrix position_embd_;  // [n_positions][n_embd]
  ClipNorm pre_ln_, post_ln_;   // n == 0 when absent
  std::vector<ClipBlock> blocks_;
  // Projector: mlp = mm0, GELU, mm2; mlp_norm = mm0, LN(mm1), GELU, mm3, LN(mm4).
  ClipLinear mm_a_, mm_b_;
  ClipNorm mm_norm_a_, mm_norm_b_;
  NormWeight image_newline_;
  NormWeight view_separator_;  // deepseek-vl2 only
  int64_t n_out_ = 0;
  GemmPrecision precision_ = GemmPrecision::Exact;
};

}  // namespace navee
