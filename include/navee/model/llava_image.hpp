#pragma once
// An image through LLaVA's vision side: preprocessing, CLIP + projector per tile, and the packing that
// turns tile features into the rows the language model reads.
//
// LLaVA-1.5 files (no grid pinpoints): one 336x336 tile, 576 rows. LLaVA-1.6 files (anyres with
// mm_patch_merge_type spatial_unpad): the base tile's 576 rows, then the grid tiles' feature map unpadded
// to the image's aspect ratio, row by row, each row followed by the image-newline vector (HF
// LlavaNextModel.pack_image_features; llama.cpp skips the unpadding and the newlines).

#include <navee/core/image.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/model/anyres.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/image_preprocess.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace navee {

struct LlavaImageOptions {
  // For files without grid pinpoints. Unset: what the file says (llava15_mode_of).
  std::optional<Llava15Mode> llava15_mode;
  // deepseek-vl2 files: false when the conversation holds more than two images (the reference then gives
  // every image the 1x1 canvas instead of its best tiling).
  bool dsvl2_cropping = true;
};

// How the file's LLaVA-1.5 tiles are made when the caller does not say: pad-to-square when its
// clip.vision.image_aspect_ratio is "pad" (original LLaVA-1.5's image_aspect_ratio, which navee's trained
// embedded model declares), HF's centre crop otherwise.
Llava15Mode llava15_mode_of(const ClipVisionModel& clip);

struct ImageEmbedding {
  std::vector<float> rows;  // [n_rows][n_embd]
  int64_t n_rows = 0;
  int64_t n_embd = 0;
  int n_tiles = 0;                          // tiles encoded (base included)
  std::optional<AnyresGeometry> geometry;   // LLaVA-1.6 files only
  std::string layout;                       // how the rows were made, for reports ("DeepSeek-VL2 4x2 tiles")
  double preprocess_ms = 0;
  double vision_ms = 0;
};

// True when the mmproj describes a LLaVA-1.6 anyres model (grid pinpoints present). Throws for an anyres
// file whose mm_patch_merge_type navee does not implement (only spatial_unpad, what LLaVA-1.6 uses).
bool is_anyres(const ClipVisionModel& clip);

ImageEmbedding embed_image(const ClipVisionModel& clip, const ImageRGB8& image, const LlavaImageOptions& options,
                           ThreadPool& pool);

// The packing step alone: tile_features [n_tiles][tokens_per_side^2][n_embd] (base first) -> packed rows.
std::vector<float> pack_anyres_features(const AnyresGeometry& g, std::span<const float> tile_features,
                                        std::span<const float> image_newline, int64_t n_embd);

}  // namespace navee
