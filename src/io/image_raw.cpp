// Uncompressed camera images (sensor_msgs/Image layouts) into RGB.

#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>

#include <string>

namespace navee {
namespace {

struct Layout {
  int channels;
  int r, g, b;  // byte offsets of the colours within a pixel (mono: all 0)
};

bool layout_of(std::string_view encoding, Layout& out) {
  if (encoding == "rgb8") out = {3, 0, 1, 2};
  else if (encoding == "bgr8") out = {3, 2, 1, 0};
  else if (encoding == "rgba8") out = {4, 0, 1, 2};
  else if (encoding == "bgra8") out = {4, 2, 1, 0};
  else if (encoding == "mono8" || encoding == "8UC1") out = {1, 0, 0, 0};
  else if (encoding == "8UC3") out = {3, 2, 1, 0};  // OpenCV's default channel order, as cv_bridge reads it
  else return false;
  return true;
}

}  // namespace

ImageRGB8 decode_raw_image(const RawImageView& raw, std::string_view name, const ImageLimits& limits) {
  Layout layout{};
  if (!layout_of(raw.encoding, layout))
    fail("{}: image encoding '{}' is not supported (expected rgb8, bgr8, rgba8, bgra8, mono8; a Bayer or 16-bit "
         "camera needs a debayer/convert node before navee)",
         name, raw.encoding);
  if (raw.width == 0 || raw.height == 0) fail("{}: empty image ({}x{})", name, raw.width, raw.height);
  if (uint64_t(raw.width) * raw.height > limits.max_pixels)
    fail("{}: {}x{} pixels exceeds the limit of {}", name, raw.width, raw.height, limits.max_pixels);
  const uint64_t row = uint64_t(raw.width) * uint64_t(layout.channels);
  if (raw.step < row) fail("{}: step {} is shorter than a row of {} {} pixels ({} bytes)", name, raw.step, raw.width, raw.encoding, row);
  const uint64_t need = uint64_t(raw.step) * (raw.height - 1) + row;
  if (raw.data.size() < need)
    fail("{}: {} data bytes for {}x{} {} with step {} (needs {})", name, raw.data.size(), raw.width, raw.height,
         raw.encoding, raw.step, need);
  ImageRGB8 img(int(raw.width), int(raw.height));
  for (uint32_t y = 0; y < raw.height; ++y) {
    const uint8_t* src = raw.data.data() + uint64_t(y) * raw.step;
    uint8_t* dst = img.at(0, int(y));
    for (uint32_t x = 0; x < raw.width; ++x, src += layout.channels, dst += 3) {
      dst[0] = src[layout.r];
      dst[1] = src[layout.g];
      dst[2] = src[layout.b];
    }
  }
  return img;
}

}  // namespace navee
