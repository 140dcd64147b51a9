#include <navee/core/error.hpp>
#include <navee/core/stopwatch.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/dsvl2_image.hpp>
#include <navee/model/llava_image.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cstring>

namespace navee {

namespace {

using Clock = std::chrono::steady_clock;


}  // namespace

bool is_anyres(const ClipVisionModel& clip) {
  const auto& f = clip.file();
  const auto* pinpoints = f.get_array("clip.vision.image_grid_pinpoints");
  if (pinpoints == nullptr || pinpoints->items.empty()) return false;
  const std::string merge = f.get_string("clip.vision.mm_patch_merge_type").value_or("flat");
  if (merge != "spatial_unpad")
    fail("{}: clip.vision.mm_patch_merge_type '{}' with image_grid_pinpoints: navee runs LLaVA-1.6's "
         "'spatial_unpad' anyres packing only",
         f.display_name(), merge);
  return true;
}

std::vector<float> pack_anyres_features(const AnyresGeometry& g, std::span<const float> tile_features,
                                        std::span<const float> image_newline, int64_t n_embd) {
  const int64_t side = g.tokens_per_side;
  const int64_t per_tile = side * side;
  const int64_t n_tiles = g.n_tiles_with_base;
  if (static_cast<int64_t>(tile_features.size()) != n_tiles * per_tile * n_embd)
    fail("anyres packing: {} floats of tile features, expected {} tiles x {} tokens x {}", tile_features.size(),
         n_tiles, per_tile, n_embd);
  if (static_cast<int64_t>(image_newline.size()) != n_embd)
    fail("anyres packing: image newline has {} values, expected n_embd {}", image_newline.size(), n_embd);
  std::vector<float> out(static_cast<size_t>(g.n_tokens * n_embd));
  float* dst = out.data();
  const auto put = [&](const float* src) {
    std::memcpy(dst, src, static_cast<size_t>(n_embd) * sizeof(float));
    dst += n_embd;
  };
  for (int64_t t = 0; t < per_tile; ++t) put(tile_features.data() + t * n_embd);  // the base tile
  // The grid's feature map: row r, column c lie in tile (r / side, c / side) at patch (r % side, c % side).
  for (int64_t r = g.unpadded_row_begin; r < g.unpadded_row_begin + g.unpadded_rows; ++r) {
    for (int64_t c = g.unpadded_col_begin; c < g.unpadded_col_begin + g.unpadded_cols; ++c) {
      const int64_t tile = 1 + (r / side) * g.grid_hw.width + c / side;
      const int64_t token = (r % side) * side + c % side;
      put(tile_features.data() + (tile * per_tile + token) * n_embd);
    }
    put(image_newline.data());
  }
  if (dst != out.data() + out.size())
    fail("anyres packing: geometry gives {} rows but n_tokens is {}", (dst - out.data()) / n_embd, g.n_tokens);
  return out;
}

Llava15Mode llava15_mode_of(const ClipVisionModel& clip) {
  const auto ratio = clip.file().get_string("clip.vision.image_aspect_ratio");
  return ratio && *ratio == "pad" ? Llava15Mode::kPadToSquare : Llava15Mode::kCenterCrop;
}

ImageEmbedding embed_image(const ClipVisionModel& clip, const ImageRGB8& image, const LlavaImageOptions& options,
                           ThreadPool& pool) {
  const auto& hp = clip.hparams();
  if (hp.projector == ClipProjector::DeepseekVl2) return embed_image_dsvl2(clip, image, options.dsvl2_cropping, pool);
  const int tile = static_cast<int>(hp.image_size);
  const ImageNormalization norm{hp.image_mean, hp.image_std};
  ImageEmbedding e;
  e.n_embd = clip.n_output_embd();

  auto t0 = Clock::now();
  std::vector<ImageRGB8> tiles;
  if (is_anyres(clip)) {
    const auto pinpoints = grid_pinpoints_from_gguf(clip.file(), tile);
    AnyresTiles at = make_anyres_tiles(image, pinpoints, tile, static_cast<int>(hp.patch_size));
    e.geometry = at.geometry;
    e.layout = fmt::format("LLaVA-1.6 anyres, {} tiles", at.tiles.size());
    tiles = std::move(at.tiles);
  } else {
    e.layout = "LLaVA-1.5";
    tiles.push_back(preprocess_llava15(image, tile, options.llava15_mode.value_or(llava15_mode_of(clip)), norm));
  }
  e.n_tiles = static_cast<int>(tiles.size());
  std::vector<float> pixels(static_cast<size_t>(clip.tile_floats()) * tiles.size());
  for (size_t i = 0; i < tiles.size(); ++i)
    normalize_to_chw(tiles[i], norm,
                     std::span<float>(pixels).subspan(i * static_cast<size_t>(clip.tile_floats()),
                                                      static_cast<size_t>(clip.tile_floats())));
  e.preprocess_ms = ms_since(t0);

  t0 = Clock::now();
  std::vector<float> features = clip.encode(pixels, e.n_tiles, pool);
  if (e.geometry) {
    const auto newline = clip.image_newline();
    if (!newline)
      fail("{}: LLaVA-1.6 anyres packing needs the image-newline vector (model.image_newline or v.image_newline)",
           clip.file().display_name());
    e.rows = pack_anyres_features(*e.geometry, features, *newline, e.n_embd);
  } else {
    e.rows = std::move(features);
  }
  e.n_rows = static_cast<int64_t>(e.rows.size()) / e.n_embd;
  e.vision_ms = ms_since(t0);
  return e;
}

}  // namespace navee
