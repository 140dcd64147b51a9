#pragma once
// LLaVA-1.6 (LLaVA-NeXT) "anyres" image geometry and tiles, as HF transformers' LlavaNextImageProcessor and
// LlavaNextModel compute them (the reference model; llama.cpp skips the unpadding):
//
//   1. best resolution: among the grid pinpoints (height, width), the one whose aspect-preserving
//      downscale keeps the most original pixels, ties broken by the least wasted canvas, then by order;
//   2. the image resized (PIL bicubic) to fit it: the side that limits the scale fills the canvas, the
//      other is ceil(side * scale), at most the canvas;
//   3. that resize centred on a black canvas of the best resolution (offsets (canvas - size) // 2, the odd
//      pixel going to the bottom/right), cut into row-major tile x tile tiles;
//   4. the base tile: the whole image resized (PIL bicubic) to tile x tile, placed first;
//   5. after the encoder, the (rows * 24) x (cols * 24) feature map of the grid tiles is unpadded back to
//      the original aspect ratio, and each remaining row gets the image-newline vector:
//      n_tokens = 576 + unpadded_rows * (unpadded_cols + 1).
//
// Field names mirror golden/anyres/*/meta.json.

#include <navee/core/image.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::gguf {
class Reader;
}

namespace navee {

struct HeightWidth {
  int height = 0;
  int width = 0;
  bool operator==(const HeightWidth&) const = default;
};

// `clip.vision.image_grid_pinpoints` of an mmproj file: a flat integer array of (height, width) pairs
// (HF's image_grid_pinpoints flattened in order). Empty when the key is absent (not an anyres file).
// Throws navee::Error naming the file and key for a non-integer array, an odd count, or a value that is
// not a positive multiple of `tile_size` up to 8192.
std::vector<HeightWidth> grid_pinpoints_from_gguf(const gguf::Reader& file, int tile_size);
// The same checks on an array already in memory; `source` names it in errors.
std::vector<HeightWidth> grid_pinpoints_from_flat(std::span<const int64_t> flat, int tile_size,
                                                  const char* source = "image_grid_pinpoints");

// HF select_best_resolution for an image of width x height. Throws for an empty list.
HeightWidth select_best_resolution(int width, int height, std::span<const HeightWidth> pinpoints);

struct AnyresGeometry {
  int width = 0;   // original image
  int height = 0;
  HeightWidth best_resolution_hw;  // the canvas
  HeightWidth resized_hw;          // the image resized for patching
  int pad_top = 0;                 // where the resized image sits on the canvas
  int pad_left = 0;
  HeightWidth grid_hw;             // tiles: rows x cols
  int tile_size = 0;               // 336
  int tokens_per_side = 0;         // tile_size / patch_size = 24
  // The grid feature map is (grid rows * tokens_per_side) x (grid cols * tokens_per_side); unpadding
  // keeps rows [unpadded_row_begin, + unpadded_rows) and columns [unpadded_col_begin, + unpadded_cols).
  int unpadded_row_begin = 0;
  int unpadded_col_begin = 0;
  int unpadded_rows = 0;
  int unpadded_cols = 0;
  int n_tiles_with_base = 0;       // 1 + rows * cols
  int64_t n_tokens = 0;            // tokens_per_side^2 + unpadded_rows * (unpadded_cols + 1)
};

// Throws for image sizes outside 1..65535, an empty pinpoint list, or a tile size that patch_size does
// not divide.
AnyresGeometry compute_anyres_geometry(int width, int height, std::span<const HeightWidth> pinpoints, int tile_size,
                                       int patch_size);

// The geometry as golden/anyres/*/meta.json writes it (the keys and order of that file): what
// `navee embed-image --meta-out` saves. `image_name` is the file name recorded under "image".
std::string anyres_meta_json(const AnyresGeometry& g, std::string_view image_name, int64_t n_embd);

struct AnyresTiles {
  AnyresGeometry geometry;
  std::vector<ImageRGB8> tiles;  // [0] the base tile, then the grid tiles row-major; all tile x tile
};

AnyresTiles make_anyres_tiles(const ImageRGB8& image, std::span<const HeightWidth> pinpoints, int tile_size,
                              int patch_size);

}  // namespace navee
