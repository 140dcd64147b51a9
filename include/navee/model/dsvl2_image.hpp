#pragma once
// DeepSeek-VL2's image side without the networks (reference: processing_deepseek_vl_v2.py, PIL's
// ImageOps.pad, modeling_deepseek_vl_v2.py prepare_inputs_embeds): which canvas an image gets, the padded
// global view and row-major local tiles, how many tokens the image takes, and the 2D layout of the
// projected tiles with image_newline and view_seperator.

#include <navee/core/image.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/model/clip_model.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace navee {

// The tiling an mmproj declares (clip.vision.deepseek_vl2.*).
struct Dsvl2Tiling {
  std::vector<std::array<int, 2>> candidates;  // [width, height] canvases, list order (ties pick the earlier)
  std::array<uint8_t, 3> pad_color{127, 127, 127};
  int tile_size = 384;  // clip.vision.image_size
};

struct Dsvl2Canvas {
  int width = 0, height = 0;    // the chosen candidate
  int tiles_w = 0, tiles_h = 0; // width / tile_size, height / tile_size
};

// select_best_resolution: per candidate, scale = min(cw / W, ch / H), the image scaled with int()
// truncation, effective = min(scaled area, W * H), waste = canvas area - effective; the largest effective
// area wins, then the smallest waste, then the earlier candidate. Throws for an empty list or image.
Dsvl2Canvas dsvl2_select_canvas(int width, int height, const Dsvl2Tiling& tiling);

// PIL's ImageOps.pad(image, (width, height), color): the image resized to fit (keeping its aspect ratio,
// the other side round()ed half to even; PIL bicubic) and pasted centred (offset round((size - new) / 2))
// on a canvas of `color`.
ImageRGB8 pil_pad(const ImageRGB8& src, int width, int height, std::array<uint8_t, 3> color);

struct Dsvl2Tiles {
  std::vector<ImageRGB8> tiles;  // [global view, local tiles row-major], each tile_size x tile_size
  Dsvl2Canvas canvas;
};

// The reference processor's tiles for one image. cropping: the conversation has at most two images;
// otherwise every image gets the 1x1 canvas (a global view and one identical local tile).
Dsvl2Tiles dsvl2_tiles(const ImageRGB8& image, const Dsvl2Tiling& tiling, bool cropping = true);

// Tokens the image takes in the prompt, for `side` x `side` projected tokens per tile:
// side * (side + 1) (global rows + newlines) + 1 (separator) + (th * side) * (tw * side + 1).
int64_t dsvl2_image_tokens(const Dsvl2Canvas& canvas, int side);

// The rows that replace the image's tokens: tile_rows [1 + tw * th][side * side][n_embd] (global first)
// laid out as global rows each followed by image_newline, view_seperator, then the local canvas stitched
// row by row ((th * side) rows of tw * side tokens), each followed by image_newline.
std::vector<float> dsvl2_layout(std::span<const float> tile_rows, const Dsvl2Canvas& canvas, int side,
                                std::span<const float> image_newline, std::span<const float> view_separator,
                                int64_t n_embd);

struct ImageEmbedding;

// The whole image through a deepseek-vl2 mmproj: tiles, (v/255 - mean)/std, SigLIP + projector per tile,
// then the layout above: the rows that replace the image's <image> tokens (embed_image() dispatches here
// for clip.projector_type "deepseek-vl2").
ImageEmbedding embed_image_dsvl2(const ClipVisionModel& clip, const ImageRGB8& image, bool cropping, ThreadPool& pool);

}  // namespace navee
