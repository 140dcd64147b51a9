// DeepSeek-VL2 tiling and token layout (reference: deepseek-ai/DeepSeek-VL2 processing_deepseek_vl_v2.py
// select_best_resolution / tokenize_with_images, PIL ImageOps.pad/contain, modeling_deepseek_vl_v2.py
// prepare_inputs_embeds with tile_tag "2D", global_view_pos "head").

#include <navee/core/error.hpp>
#include <navee/core/stopwatch.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/dsvl2_image.hpp>
#include <navee/model/image_preprocess.hpp>
#include <navee/model/llava_image.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace navee {

Dsvl2Canvas dsvl2_select_canvas(int width, int height, const Dsvl2Tiling& tiling) {
  if (width <= 0 || height <= 0) fail("deepseek-vl2 tiling: image size {}x{} is empty", width, height);
  if (tiling.candidates.empty()) fail("deepseek-vl2 tiling: no candidate resolutions");
  if (tiling.tile_size <= 0) fail("deepseek-vl2 tiling: tile size {} must be positive", tiling.tile_size);
  const int64_t original = int64_t{width} * height;
  int64_t best_effective = -1;
  int64_t best_waste = std::numeric_limits<int64_t>::max();
  std::array<int, 2> best{};
  for (const auto& [cw, ch] : tiling.candidates) {
    // Python floats: scale in double, int() truncates toward zero.
    const double scale = std::min(static_cast<double>(cw) / width, static_cast<double>(ch) / height);
    const auto dw = static_cast<int64_t>(width * scale);
    const auto dh = static_cast<int64_t>(height * scale);
    const int64_t effective = std::min(dw * dh, original);
    const int64_t waste = int64_t{cw} * ch - effective;
    if (effective > best_effective || (effective == best_effective && waste < best_waste)) {
      best_effective = effective;
      best_waste = waste;
      best = {cw, ch};
    }
  }
  if (best[0] % tiling.tile_size != 0 || best[1] % tiling.tile_size != 0)
    fail("deepseek-vl2 tiling: canvas {}x{} is not a whole number of {}-pixel tiles", best[0], best[1],
         tiling.tile_size);
  return {best[0], best[1], best[0] / tiling.tile_size, best[1] / tiling.tile_size};
}

namespace {

// Python's round(): half to even (the default floating-point rounding mode).
int py_round(double v) { return static_cast<int>(std::nearbyint(v)); }

}  // namespace

ImageRGB8 pil_pad(const ImageRGB8& src, int width, int height, std::array<uint8_t, 3> color) {
  if (src.width <= 0 || src.height <= 0) fail("pad: the image is empty");
  // ImageOps.contain: keep the aspect ratio, fit inside (width, height).
  int new_w = width, new_h = height;
  const double im_ratio = static_cast<double>(src.width) / src.height;
  const double dest_ratio = static_cast<double>(width) / height;
  if (im_ratio != dest_ratio) {
    if (im_ratio > dest_ratio) {
      new_h = std::max(1, py_round(static_cast<double>(src.height) / src.width * width));
    } else {
      new_w = std::max(1, py_round(static_cast<double>(src.width) / src.height * height));
    }
  }
  ImageRGB8 resized = resize_bicubic_pil(src, new_w, new_h);
  if (new_w == width && new_h == height) return resized;
  // Centred paste: centering (0.5, 0.5), round() of the offset.
  const int x = new_w != width ? py_round((width - new_w) * 0.5) : 0;
  const int y = new_w != width ? 0 : py_round((height - new_h) * 0.5);
  return paste_on_canvas(resized, width, height, x, y, color);
}

Dsvl2Tiles dsvl2_tiles(const ImageRGB8& image, const Dsvl2Tiling& tiling, bool cropping) {
  Dsvl2Tiles out;
  const int ts = tiling.tile_size;
  out.canvas = cropping ? dsvl2_select_canvas(image.width, image.height, tiling) : Dsvl2Canvas{ts, ts, 1, 1};
  out.tiles.push_back(pil_pad(image, ts, ts, tiling.pad_color));
  const ImageRGB8 local = pil_pad(image, out.canvas.width, out.canvas.height, tiling.pad_color);
  for (int i = 0; i < out.canvas.tiles_h; ++i)
    for (int j = 0; j < out.canvas.tiles_w; ++j) out.tiles.push_back(crop(local, j * ts, i * ts, ts, ts));
  return out;
}

int64_t dsvl2_image_tokens(const Dsvl2Canvas& c, int side) {
  const int64_t s = side;
  return s * (s + 1) + 1 + (c.tiles_h * s) * (c.tiles_w * s + 1);
}

std::vector<float> dsvl2_layout(std::span<const float> tile_rows, const Dsvl2Canvas& c, int side,
                                std::span<const float> image_newline, std::span<const float> view_separator,
                                int64_t n_embd) {
  const int64_t n_tiles = 1 + int64_t{c.tiles_w} * c.tiles_h;
  const int64_t per_tile = int64_t{side} * side;
  if (static_cast<int64_t>(tile_rows.size()) != n_tiles * per_tile * n_embd)
    fail("deepseek-vl2 layout: {} values for {} tiles of {} x {} rows of {}, expected {}", tile_rows.size(), n_tiles,
         side, side, n_embd, n_tiles * per_tile * n_embd);
  if (static_cast<int64_t>(image_newline.size()) != n_embd || static_cast<int64_t>(view_separator.size()) != n_embd)
    fail("deepseek-vl2 layout: image_newline has {} and view_seperator {} values, expected {}", image_newline.size(),
         view_separator.size(), n_embd);
  std::vector<float> out;
  out.reserve(static_cast<size_t>(dsvl2_image_tokens(c, side) * n_embd));
  const auto row = [&](int64_t tile, int64_t r, int64_t col) {
    const auto begin = tile_rows.begin() + ((tile * per_tile) + r * side + col) * n_embd;
    out.insert(out.end(), begin, begin + n_embd);
  };
  for (int64_t r = 0; r < side; ++r) {
    for (int64_t col = 0; col < side; ++col) row(0, r, col);
    out.insert(out.end(), image_newline.begin(), image_newline.end());
  }
  out.insert(out.end(), view_separator.begin(), view_separator.end());
  for (int64_t r = 0; r < int64_t{c.tiles_h} * side; ++r) {
    for (int64_t tw = 0; tw < c.tiles_w; ++tw)
      for (int64_t col = 0; col < side; ++col) row(1 + (r / side) * c.tiles_w + tw, r % side, col);
    out.insert(out.end(), image_newline.begin(), image_newline.end());
  }
  return out;
}

ImageEmbedding embed_image_dsvl2(const ClipVisionModel& clip, const ImageRGB8& image, bool cropping, ThreadPool& pool) {
  using Clock = std::chrono::steady_clock;
  const auto& hp = clip.hparams();
  if (hp.projector != ClipProjector::DeepseekVl2)
    fail("{}: not a deepseek-vl2 mmproj (clip.projector_type)", clip.file().display_name());
  const auto newline = clip.image_newline();
  const auto separator = clip.view_separator();
  if (!newline || !separator)
    fail("{}: deepseek-vl2 layout needs v.image_newline and v.view_seperator", clip.file().display_name());
  ImageEmbedding e;
  e.n_embd = clip.n_output_embd();
  auto t0 = Clock::now();
  Dsvl2Tiling tiling;
  tiling.candidates = hp.dsvl2.candidates;
  tiling.pad_color = hp.dsvl2.pad_color;
  tiling.tile_size = static_cast<int>(hp.image_size);
  const Dsvl2Tiles tiles = dsvl2_tiles(image, tiling, cropping);
  e.n_tiles = static_cast<int>(tiles.tiles.size());
  e.layout = fmt::format("DeepSeek-VL2, global view + {}x{} local tiles", tiles.canvas.tiles_w, tiles.canvas.tiles_h);
  const ImageNormalization norm{hp.image_mean, hp.image_std};
  const auto tile_floats = static_cast<size_t>(clip.tile_floats());
  std::vector<float> pixels(tile_floats * tiles.tiles.size());
  for (size_t i = 0; i < tiles.tiles.size(); ++i)
    normalize_to_chw(tiles.tiles[i], norm, std::span<float>(pixels).subspan(i * tile_floats, tile_floats));
  e.preprocess_ms = ms_since(t0);

  t0 = Clock::now();
  const std::vector<float> features = clip.encode(pixels, e.n_tiles, pool);
  const auto side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(clip.n_image_tokens()))));
  e.rows = dsvl2_layout(features, tiles.canvas, side, *newline, *separator, e.n_embd);
  e.n_rows = static_cast<int64_t>(e.rows.size()) / e.n_embd;
  e.vision_ms = ms_since(t0);
  return e;
}

}  // namespace navee
