// PIL's bicubic resample (Pillow src/libImaging/Resample.c), reproduced arithmetic for arithmetic so that
// our tiles equal the reference processor's: the model only ever saw PIL's pixels.
//
// Per output coordinate PIL computes, in double: the centre of the output pixel in input coordinates,
// the window of input pixels the (possibly widened) kernel touches, the kernel weights normalised to sum
// 1; then converts each weight to a signed 22-bit fixed-point integer (rounding half away from zero).
// The horizontal pass runs first, over only the input rows the vertical pass will read, and stores 8-bit
// clipped values; the vertical pass then filters that intermediate. Every step below mirrors one of PIL's.

#include <navee/core/error.hpp>
#include <navee/model/image_preprocess.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace navee {
namespace {

// 32 bits minus 8 for the pixel value minus 2 so that kernels with negative lobes (sums above 1 in
// magnitude) cannot overflow an int accumulator.
constexpr int kPrecisionBits = 32 - 8 - 2;
constexpr int kMaxDimension = 65535;
// The same bound as io's decompression-bomb guard: no resize may allocate more than a decoded image could.
constexpr int64_t kMaxPixels = 100'000'000;

// Keys' cubic convolution kernel with a = -0.5 (PIL's BICUBIC), support 2.
double bicubic_kernel(double x) {
  constexpr double a = -0.5;
  if (x < 0.0) x = -x;
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1.0;
  if (x < 2.0) return (((x - 5.0) * x + 8.0) * x - 4.0) * a;
  return 0.0;
}
constexpr double kBicubicSupport = 2.0;

// One axis of the resample: for each output index, the first input index and how many follow, and
// `ksize` fixed-point weights (unused tail entries are zero).
struct AxisFilter {
  int ksize = 0;
  std::vector<int> first;
  std::vector<int> count;
  std::vector<int32_t> weights;
};

// PIL's precompute_coeffs followed by normalize_coeffs_8bpc, for the whole-image box [0, in_size).
AxisFilter precompute_axis(int in_size, int out_size) {
  // PIL keeps the box in float; in_size is far below 2^24, so the float is exact.
  const float box_begin = 0.0f;
  const auto box_end = static_cast<float>(in_size);
  const double scale = static_cast<double>(box_end - box_begin) / out_size;
  const double filter_scale = std::max(scale, 1.0);  // widen the kernel only when shrinking
  const double support = kBicubicSupport * filter_scale;

  AxisFilter f;
  f.ksize = static_cast<int>(std::ceil(support)) * 2 + 1;
  f.first.resize(static_cast<size_t>(out_size));
  f.count.resize(static_cast<size_t>(out_size));
  f.weights.assign(static_cast<size_t>(out_size) * static_cast<size_t>(f.ksize), 0);

  std::vector<double> k(static_cast<size_t>(f.ksize));
  for (int xx = 0; xx < out_size; ++xx) {
    const double center = box_begin + (xx + 0.5) * scale;
    const double inv_filter_scale = 1.0 / filter_scale;
    // (int) truncates toward zero, as in C; negative values are clamped right after.
    int xmin = static_cast<int>(center - support + 0.5);
    xmin = std::max(xmin, 0);
    int xmax = static_cast<int>(center + support + 0.5);
    xmax = std::min(xmax, in_size);
    xmax -= xmin;

    double sum = 0.0;
    for (int x = 0; x < xmax; ++x) {
      const double w = bicubic_kernel((x + xmin - center + 0.5) * inv_filter_scale);
      k[static_cast<size_t>(x)] = w;
      sum += w;
    }
    int32_t* out = f.weights.data() + static_cast<size_t>(xx) * static_cast<size_t>(f.ksize);
    for (int x = 0; x < xmax; ++x) {
      double w = k[static_cast<size_t>(x)];
      if (sum != 0.0) w /= sum;
      const double fixed = w * static_cast<double>(1 << kPrecisionBits);
      out[x] = static_cast<int32_t>(w < 0 ? -0.5 + fixed : 0.5 + fixed);
    }
    f.first[static_cast<size_t>(xx)] = xmin;
    f.count[static_cast<size_t>(xx)] = xmax;
  }
  return f;
}

// PIL's clip8: drop the fraction (arithmetic shift, i.e. floor) and clamp to 0..255. The accumulator
// started at one half, so this rounds.
uint8_t clip8(int64_t acc) {
  const int64_t v = acc >> kPrecisionBits;
  return static_cast<uint8_t>(std::clamp<int64_t>(v, 0, 255));
}

// One output pixel: n source pixels `step` bytes apart weighted by k, as PIL's ImagingResample* sum them.
void weighted_pixel(const uint8_t* p, size_t step, const int32_t* k, int n, uint8_t* o) {
  constexpr int64_t half = int64_t{1} << (kPrecisionBits - 1);
  int64_t r = half, g = half, b = half;
  for (int i = 0; i < n; ++i, p += step) {
    r += int64_t{p[0]} * k[i];
    g += int64_t{p[1]} * k[i];
    b += int64_t{p[2]} * k[i];
  }
  o[0] = clip8(r);
  o[1] = clip8(g);
  o[2] = clip8(b);
}

// Rows [row_begin, row_begin + dst.height) of src filtered along x into dst.
void resample_horizontal(const ImageRGB8& src, int row_begin, const AxisFilter& f, ImageRGB8& dst) {
  for (int yy = 0; yy < dst.height; ++yy) {
    const uint8_t* row = src.at(0, row_begin + yy);
    for (int xx = 0; xx < dst.width; ++xx) {
      const int xmin = f.first[static_cast<size_t>(xx)];
      const int32_t* k = f.weights.data() + static_cast<size_t>(xx) * static_cast<size_t>(f.ksize);
      weighted_pixel(row + static_cast<size_t>(xmin) * 3, 3, k, f.count[static_cast<size_t>(xx)], dst.at(xx, yy));
    }
  }
}

// src filtered along y into dst; f.first is relative to src's first row.
void resample_vertical(const ImageRGB8& src, const AxisFilter& f, ImageRGB8& dst) {
  const size_t stride = static_cast<size_t>(src.width) * 3;
  for (int yy = 0; yy < dst.height; ++yy) {
    const int n = f.count[static_cast<size_t>(yy)];
    const int32_t* k = f.weights.data() + static_cast<size_t>(yy) * static_cast<size_t>(f.ksize);
    const uint8_t* top = src.at(0, f.first[static_cast<size_t>(yy)]);
    for (int xx = 0; xx < dst.width; ++xx) weighted_pixel(top + static_cast<size_t>(xx) * 3, stride, k, n, dst.at(xx, yy));
  }
}

void check_source(const ImageRGB8& src) {
  if (src.width <= 0 || src.height <= 0 || src.width > kMaxDimension || src.height > kMaxDimension)
    fail("resize: source image is {}x{}, expected 1..{} pixels per side", src.width, src.height, kMaxDimension);
  const size_t expected = static_cast<size_t>(src.width) * static_cast<size_t>(src.height) * 3;
  if (src.pixels.size() != expected)
    fail("resize: source image {}x{} holds {} bytes, expected {} (RGB8)", src.width, src.height, src.pixels.size(),
         expected);
}

}  // namespace

ImageRGB8 resize_bicubic_pil(const ImageRGB8& src, int width, int height) {
  check_source(src);
  if (width <= 0 || height <= 0 || width > kMaxDimension || height > kMaxDimension)
    fail("resize: target size {}x{} is outside 1..{} pixels per side", width, height, kMaxDimension);
  if (int64_t{width} * height > kMaxPixels)
    fail("resize: target size {}x{} is above the limit of {} pixels", width, height, kMaxPixels);
  // Image.resize returns a copy when neither size changes (no filtering at all).
  if (width == src.width && height == src.height) return src;

  const bool need_horizontal = width != src.width;
  const bool need_vertical = height != src.height;

  AxisFilter vertical = precompute_axis(src.height, height);
  // The input rows the vertical pass reads: the horizontal pass only needs to produce those.
  const int row_begin = vertical.first.front();
  const int row_end = vertical.first.back() + vertical.count.back();

  ImageRGB8 horizontal_out;
  const ImageRGB8* stage = &src;
  if (need_horizontal) {
    const AxisFilter horizontal = precompute_axis(src.width, width);
    for (int& y : vertical.first) y -= row_begin;
    horizontal_out = ImageRGB8(width, row_end - row_begin);
    resample_horizontal(src, row_begin, horizontal, horizontal_out);
    stage = &horizontal_out;
  }
  if (!need_vertical) return horizontal_out;  // need_horizontal is true here: the sizes differ

  ImageRGB8 out(stage->width, height);
  resample_vertical(*stage, vertical, out);
  return out;
}

}  // namespace navee
