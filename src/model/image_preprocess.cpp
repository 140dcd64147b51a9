// Crops, canvases and the LLaVA-1.5 tile: the integer geometry of HF CLIPImageProcessor and original
// LLaVA's expand2square, plus the float normalisation into the CLIP input.

#include <navee/core/error.hpp>
#include <navee/model/image_preprocess.hpp>

#include <algorithm>
#include <cstring>

namespace navee {
namespace {

constexpr int kMaxDimension = 65535;
constexpr int64_t kMaxPixels = 100'000'000;  // as in resize_bicubic_pil

void check_image(const ImageRGB8& img, const char* what) {
  if (img.width <= 0 || img.height <= 0 || img.width > kMaxDimension || img.height > kMaxDimension)
    fail("{}: image is {}x{}, expected 1..{} pixels per side", what, img.width, img.height, kMaxDimension);
  const size_t expected = static_cast<size_t>(img.width) * static_cast<size_t>(img.height) * 3;
  if (img.pixels.size() != expected)
    fail("{}: image {}x{} holds {} bytes, expected {} (RGB8)", what, img.width, img.height, img.pixels.size(),
         expected);
}

void check_size(int width, int height, const char* what) {
  if (width <= 0 || height <= 0 || width > kMaxDimension || height > kMaxDimension)
    fail("{}: size {}x{} is outside 1..{} pixels per side", what, width, height, kMaxDimension);
  if (int64_t{width} * height > kMaxPixels)
    fail("{}: size {}x{} is above the limit of {} pixels", what, width, height, kMaxPixels);
}

}  // namespace

ImageRGB8 crop(const ImageRGB8& src, int x, int y, int width, int height) {
  check_image(src, "crop");
  check_size(width, height, "crop");
  if (x < 0 || y < 0 || x > src.width - width || y > src.height - height)
    fail("crop: window {}x{} at ({}, {}) does not lie inside the {}x{} image", width, height, x, y, src.width,
         src.height);
  ImageRGB8 out(width, height);
  const size_t row_bytes = static_cast<size_t>(width) * 3;
  for (int r = 0; r < height; ++r) std::memcpy(out.at(0, r), src.at(x, y + r), row_bytes);
  return out;
}

ImageRGB8 paste_on_canvas(const ImageRGB8& src, int width, int height, int x, int y, std::array<uint8_t, 3> fill) {
  check_image(src, "paste");
  check_size(width, height, "paste canvas");
  ImageRGB8 out(width, height);
  for (size_t i = 0; i < out.pixels.size(); i += 3) std::memcpy(out.pixels.data() + i, fill.data(), 3);
  // The part of src that lands on the canvas, in canvas coordinates (64-bit: x + src.width may not fit).
  const int64_t x0 = std::max<int64_t>(x, 0), x1 = std::min<int64_t>(int64_t{x} + src.width, width);
  const int64_t y0 = std::max<int64_t>(y, 0), y1 = std::min<int64_t>(int64_t{y} + src.height, height);
  if (x0 >= x1 || y0 >= y1) return out;
  const size_t row_bytes = static_cast<size_t>(x1 - x0) * 3;
  for (int64_t r = y0; r < y1; ++r)
    std::memcpy(out.at(static_cast<int>(x0), static_cast<int>(r)),
                src.at(static_cast<int>(x0 - x), static_cast<int>(r - y)), row_bytes);
  return out;
}

ImageSize shortest_edge_size(int width, int height, int shortest_edge) {
  check_size(width, height, "shortest-edge resize");
  check_size(shortest_edge, shortest_edge, "shortest-edge resize target");
  const bool portrait = width <= height;
  const int64_t short_side = portrait ? width : height;
  const int64_t long_side = portrait ? height : width;
  // Python: int(requested_new_short * long / short): an exact integer product divided in double.
  const double scaled = static_cast<double>(shortest_edge * long_side) / static_cast<double>(short_side);
  if (scaled > kMaxDimension)
    fail("shortest-edge resize: {}x{} with short side {} gives a long side of {:.0f}, above {}", width, height,
         shortest_edge, scaled, kMaxDimension);
  const int new_long = static_cast<int>(scaled);
  return portrait ? ImageSize{shortest_edge, new_long} : ImageSize{new_long, shortest_edge};
}

ImageRGB8 clip_resize_and_center_crop(const ImageRGB8& src, int shortest_edge, int crop_size) {
  check_image(src, "CLIP preprocessing");
  const ImageSize size = shortest_edge_size(src.width, src.height, shortest_edge);
  const ImageRGB8 resized = resize_bicubic_pil(src, size.width, size.height);
  if (crop_size > resized.width || crop_size > resized.height)
    fail("CLIP preprocessing: crop {} is larger than the resized image {}x{}", crop_size, resized.width,
         resized.height);
  // HF center_crop: top = (h - crop) // 2, left = (w - crop) // 2 (both non-negative here).
  return crop(resized, (resized.width - crop_size) / 2, (resized.height - crop_size) / 2, crop_size, crop_size);
}

ImageRGB8 expand_to_square(const ImageRGB8& src, std::array<uint8_t, 3> fill) {
  check_image(src, "expand to square");
  if (src.width == src.height) return src;
  if (src.width > src.height) return paste_on_canvas(src, src.width, src.width, 0, (src.width - src.height) / 2, fill);
  return paste_on_canvas(src, src.height, src.height, (src.height - src.width) / 2, 0, fill);
}

std::array<uint8_t, 3> mean_fill_color(const ImageNormalization& norm) {
  std::array<uint8_t, 3> c{};
  for (size_t i = 0; i < 3; ++i) {
    // Python's int() truncates; the mean of a real file lies in [0, 1], anything else is clamped.
    const double v = static_cast<double>(norm.mean[i]) * 255.0;
    c[i] = static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
  }
  return c;
}

ImageRGB8 preprocess_llava15(const ImageRGB8& src, int tile_size, Llava15Mode mode, const ImageNormalization& norm) {
  switch (mode) {
    case Llava15Mode::kCenterCrop:
      return clip_resize_and_center_crop(src, tile_size, tile_size);
    case Llava15Mode::kPadToSquare:
      return clip_resize_and_center_crop(expand_to_square(src, mean_fill_color(norm)), tile_size, tile_size);
  }
  fail("LLaVA-1.5 preprocessing: unknown mode {}", static_cast<int>(mode));
}

void normalize_to_chw(const ImageRGB8& src, const ImageNormalization& norm, std::span<float> out) {
  check_image(src, "normalize");
  const size_t plane = static_cast<size_t>(src.width) * static_cast<size_t>(src.height);
  if (out.size() != plane * 3)
    fail("normalize: output holds {} floats, expected 3 x {} x {} = {}", out.size(), src.height, src.width, plane * 3);
  for (size_t c = 0; c < 3; ++c)
    if (!(norm.std[c] != 0.0f))
      fail("normalize: image_std[{}] is {}, expected a non-zero number", c, norm.std[c]);
  // The per-pixel value depends only on (channel, byte): tabulate 3 x 256 values once.
  std::array<std::array<float, 256>, 3> table{};
  for (size_t c = 0; c < 3; ++c)
    for (int v = 0; v < 256; ++v) {
      // HF rescale: uint8 -> float64 times 1/255, then float32; normalize runs in float32.
      const auto scaled = static_cast<float>(static_cast<double>(v) * (1.0 / 255.0));
      table[c][static_cast<size_t>(v)] = (scaled - norm.mean[c]) / norm.std[c];
    }
  for (size_t i = 0; i < plane; ++i) {
    const uint8_t* p = src.pixels.data() + i * 3;
    for (size_t c = 0; c < 3; ++c) out[c * plane + i] = table[c][p[c]];
  }
}

std::vector<float> normalize_to_chw(const ImageRGB8& src, const ImageNormalization& norm) {
  check_image(src, "normalize");
  std::vector<float> out(static_cast<size_t>(src.width) * static_cast<size_t>(src.height) * 3);
  normalize_to_chw(src, norm, out);
  return out;
}

}  // namespace navee
