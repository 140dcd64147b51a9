#include <navee/core/error.hpp>
#include <navee/core/image.hpp>

#include <algorithm>
#include <cstring>

namespace navee {

ImageRGB8 crop_image(const ImageRGB8& image, int x, int y, int w, int h) {
  if (w <= 0 || h <= 0 || x < 0 || y < 0 || x > image.width - w || y > image.height - h)
    fail("crop {}x{} at ({}, {}) does not lie inside the {}x{} image", w, h, x, y, image.width, image.height);
  ImageRGB8 out(w, h);
  const size_t row_bytes = static_cast<size_t>(w) * 3;
  for (int r = 0; r < h; ++r) std::memcpy(out.at(0, r), image.at(x, y + r), row_bytes);
  return out;
}

}  // namespace navee
