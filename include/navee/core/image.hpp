#pragma once
// An 8-bit RGB image in memory: what image decoding produces and preprocessing consumes. Lives in core so
// that the model's preprocessing does not depend on the file decoders in io/.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace navee {

struct ImageRGB8 {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;  // row-major, 3 bytes per pixel (R, G, B), no row padding

  ImageRGB8() = default;
  ImageRGB8(int w, int h) : width(w), height(h), pixels(static_cast<size_t>(w) * static_cast<size_t>(h) * 3) {}
  uint8_t* at(int x, int y) { return pixels.data() + (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 3; }
  const uint8_t* at(int x, int y) const {
    return pixels.data() + (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 3;
  }
};

// The w x h region at (x, y), copied; the region must lie inside the image (checked, naming both sizes).
ImageRGB8 crop_image(const ImageRGB8& image, int x, int y, int w, int h);

}  // namespace navee
