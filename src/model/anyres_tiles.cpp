// LLaVA-1.6 tiles: HF LlavaNextImageProcessor.get_image_patches on uint8 pixels — the base tile first
// (the whole image resized to tile x tile), then the grid tiles cut row-major from the image resized for
// patching and centred on a black canvas.

#include <navee/core/error.hpp>
#include <navee/model/anyres.hpp>
#include <navee/model/image_preprocess.hpp>

namespace navee {

AnyresTiles make_anyres_tiles(const ImageRGB8& image, std::span<const HeightWidth> pinpoints, int tile_size,
                              int patch_size) {
  AnyresTiles out;
  out.geometry = compute_anyres_geometry(image.width, image.height, pinpoints, tile_size, patch_size);
  const AnyresGeometry& g = out.geometry;

  out.tiles.reserve(static_cast<size_t>(g.n_tiles_with_base));
  out.tiles.push_back(resize_bicubic_pil(image, tile_size, tile_size));

  const ImageRGB8 resized = resize_bicubic_pil(image, g.resized_hw.width, g.resized_hw.height);
  const ImageRGB8 canvas = paste_on_canvas(resized, g.best_resolution_hw.width, g.best_resolution_hw.height,
                                           g.pad_left, g.pad_top, {0, 0, 0});
  for (int r = 0; r < g.grid_hw.height; ++r)
    for (int c = 0; c < g.grid_hw.width; ++c)
      out.tiles.push_back(crop(canvas, c * tile_size, r * tile_size, tile_size, tile_size));
  return out;
}

}  // namespace navee
