// LLaVA-1.6 anyres geometry: HF select_best_resolution, get_patch_output_size, _pad_for_patching and
// LlavaNextModel's unpad_image, with Python's float arithmetic reproduced (all of it is IEEE double, so
// the same operations in the same order give the same numbers).

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/anyres.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace navee {
namespace {

constexpr int kMaxDimension = 65535;
// Real grids stop at a few thousand pixels (LLaVA-NeXT 1008, OneVision 2304, Granite 3840); a hostile
// file must not make us allocate gigabytes for a canvas.
constexpr int64_t kMaxPinpoint = 8192;
constexpr const char* kPinpointsKey = "clip.vision.image_grid_pinpoints";

// Python's int(round(x, 7)) for x >= 0: round to 7 decimals first so that products such as
// 720 * (48 / 1280) = 26.999999999999996 count as the integer they stand for, then truncate.
int int_round7(double x) { return static_cast<int>(std::round(x * 1e7) / 1e7); }

}  // namespace

std::vector<HeightWidth> grid_pinpoints_from_flat(std::span<const int64_t> flat, int tile_size, const char* source) {
  if (tile_size <= 0) fail("{}: tile size {} must be positive", source, tile_size);
  if (flat.size() % 2 != 0)
    fail("{}: {} values, expected (height, width) pairs (an even count)", source, flat.size());
  std::vector<HeightWidth> out;
  out.reserve(flat.size() / 2);
  for (size_t i = 0; i < flat.size(); i += 2) {
    for (size_t j = i; j < i + 2; ++j)
      if (flat[j] <= 0 || flat[j] > kMaxPinpoint || flat[j] % tile_size != 0)
        fail("{}: value {} (index {}) must be a positive multiple of the tile size {} up to {}", source, flat[j], j,
             tile_size, kMaxPinpoint);
    out.push_back({static_cast<int>(flat[i]), static_cast<int>(flat[i + 1])});
  }
  return out;
}

std::vector<HeightWidth> grid_pinpoints_from_gguf(const gguf::Reader& file, int tile_size) {
  const gguf::Array* arr = file.get_array(kPinpointsKey);
  if (arr == nullptr) return {};
  std::vector<int64_t> flat;
  flat.reserve(arr->items.size());
  for (size_t i = 0; i < arr->items.size(); ++i) {
    const auto v = arr->items[i].as_int();
    if (!v || arr->items[i].as_bool())
      fail("{}: {}[{}] is {}, expected an integer", file.display_name(), kPinpointsKey, i,
           arr->items[i].to_display());
    flat.push_back(*v);
  }
  const std::string source = file.display_name() + ": " + kPinpointsKey;
  return grid_pinpoints_from_flat(flat, tile_size, source.c_str());
}

HeightWidth select_best_resolution(int width, int height, std::span<const HeightWidth> pinpoints) {
  if (pinpoints.empty()) fail("anyres: no grid resolutions (image_grid_pinpoints is empty)");
  if (width <= 0 || height <= 0) fail("anyres: image size {}x{} must be positive", width, height);
  HeightWidth best{};
  int64_t max_effective = 0;
  int64_t min_wasted = std::numeric_limits<int64_t>::max();
  const int64_t original_area = int64_t{width} * height;
  for (const HeightWidth& p : pinpoints) {
    const double scale = std::min(static_cast<double>(p.width) / width, static_cast<double>(p.height) / height);
    const auto down_w = static_cast<int64_t>(width * scale);
    const auto down_h = static_cast<int64_t>(height * scale);
    const int64_t effective = std::min(down_w * down_h, original_area);
    const int64_t wasted = int64_t{p.width} * p.height - effective;
    if (effective > max_effective || (effective == max_effective && wasted < min_wasted)) {
      max_effective = effective;
      min_wasted = wasted;
      best = p;
    }
  }
  // Every pinpoint of an image smaller than one pixel after scaling: HF returns None and fails later.
  if (best.width == 0) fail("anyres: no grid resolution keeps any pixel of a {}x{} image", width, height);
  return best;
}

AnyresGeometry compute_anyres_geometry(int width, int height, std::span<const HeightWidth> pinpoints, int tile_size,
                                       int patch_size) {
  if (width <= 0 || height <= 0 || width > kMaxDimension || height > kMaxDimension)
    fail("anyres: image size {}x{} is outside 1..{} pixels per side", width, height, kMaxDimension);
  if (tile_size <= 0 || patch_size <= 0 || tile_size % patch_size != 0)
    fail("anyres: tile size {} must be a positive multiple of the patch size {}", tile_size, patch_size);
  for (const HeightWidth& p : pinpoints)
    if (p.height <= 0 || p.width <= 0 || p.height % tile_size != 0 || p.width % tile_size != 0)
      fail("anyres: grid resolution {}x{} (height x width) is not a positive multiple of the tile size {}", p.height,
           p.width, tile_size);

  AnyresGeometry g;
  g.width = width;
  g.height = height;
  g.tile_size = tile_size;
  g.tokens_per_side = tile_size / patch_size;
  g.best_resolution_hw = select_best_resolution(width, height, pinpoints);
  const HeightWidth canvas = g.best_resolution_hw;

  // get_patch_output_size: the limiting side fills the canvas, the other is ceil(side * scale).
  const double scale_w = static_cast<double>(canvas.width) / width;
  const double scale_h = static_cast<double>(canvas.height) / height;
  if (scale_w < scale_h) {
    g.resized_hw.width = canvas.width;
    g.resized_hw.height = std::min(static_cast<int>(std::ceil(height * scale_w)), canvas.height);
  } else {
    g.resized_hw.height = canvas.height;
    g.resized_hw.width = std::min(static_cast<int>(std::ceil(width * scale_h)), canvas.width);
  }
  // A 1-pixel-high panorama can scale to 0 rows; PIL cannot resize to 0, so keep one.
  g.resized_hw.height = std::max(g.resized_hw.height, 1);
  g.resized_hw.width = std::max(g.resized_hw.width, 1);

  // _pad_for_patching: divmod(canvas - size, 2), the remainder added after (bottom / right).
  g.pad_top = (canvas.height - g.resized_hw.height) / 2;
  g.pad_left = (canvas.width - g.resized_hw.width) / 2;

  g.grid_hw = {canvas.height / tile_size, canvas.width / tile_size};
  g.n_tiles_with_base = 1 + g.grid_hw.height * g.grid_hw.width;

  // unpad_image on the (rows * 24) x (cols * 24) feature map with the original (height, width).
  const int cur_h = g.grid_hw.height * g.tokens_per_side;
  const int cur_w = g.grid_hw.width * g.tokens_per_side;
  const double original_aspect = static_cast<double>(width) / height;
  const double current_aspect = static_cast<double>(cur_w) / cur_h;
  g.unpadded_cols = cur_w;
  g.unpadded_rows = cur_h;
  if (original_aspect > current_aspect) {
    const double scale = static_cast<double>(cur_w) / width;
    const int new_h = int_round7(height * scale);
    const int padding = (cur_h - new_h) / 2;  // new_h <= cur_h: floor division equals C's here
    g.unpadded_row_begin = padding;
    g.unpadded_rows = cur_h - 2 * padding;
  } else {
    const double scale = static_cast<double>(cur_h) / height;
    const int new_w = int_round7(width * scale);
    const int padding = (cur_w - new_w) / 2;
    g.unpadded_col_begin = padding;
    g.unpadded_cols = cur_w - 2 * padding;
  }
  const int64_t base_tokens = int64_t{g.tokens_per_side} * g.tokens_per_side;
  g.n_tokens = base_tokens + int64_t{g.unpadded_rows} * (g.unpadded_cols + 1);
  return g;
}

}  // namespace navee
