#pragma once
// Image files (JPEG via libjpeg-turbo, PNG via libpng) into core's ImageRGB8, decoded the way PIL decodes
// them, because the reference LLaVA processors open images with PIL and our tiles must match theirs:
//
// - The format comes from the magic bytes, never from the file name's extension.
// - JPEG: libjpeg's defaults (ISLOW integer DCT, fancy upsampling) straight to RGB, which is what PIL uses.
//   Grayscale becomes R=G=B. CMYK and YCCK (Adobe files) are converted as PIL's convert('RGB') does:
//   Adobe's inverted CMYK, R = (255-C)(255-K)/255 rounded. EXIF orientation is NOT applied (PIL does not
//   rotate unless ImageOps.exif_transpose is called), so the pixels are in stored order.
// - PNG: gray, gray+alpha, RGB, RGBA, palette (with or without tRNS), 1/2/4/8/16 bits, interlaced.
//   16-bit samples keep their high byte (>>8), as PIL's "RGB;16B"/"LA;16B" unpacking does; 1/2/4-bit gray
//   is scaled to 0..255 (x255, x85, x17). (PIL opens 16-bit gray as mode "I;16", whose convert('RGB')
//   has clamped instead of shifting in some Pillow versions; we shift, for every 16-bit layout alike.)
//   Alpha and tRNS are DROPPED, not composited (PIL's convert('RGB') drops them); gAMA/iCCP are ignored
//   (PIL does not colour-manage either).
// - Every input is untrusted: truncated or corrupt data, empty files and unknown formats throw
//   navee::Error naming the file and the decoder's message; images above ImageLimits::max_pixels are
//   refused from the header's dimensions, before any pixel buffer is allocated.

#include <navee/core/image.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

namespace navee {

struct ImageLimits {
  // Decompression-bomb guard: a 40-byte PNG header can claim 100000x100000 pixels (30 GB of RGB).
  // 100 M pixels is far above any camera frame (a 4K frame is 8.3 M) and still fits in memory.
  uint64_t max_pixels = 100'000'000;
  // Files are read whole into memory; refuse anything bigger before reading it.
  uint64_t max_file_bytes = 512ull * 1024 * 1024;
};

// Reads and decodes an image file. Throws navee::Error naming `path` on every failure.
ImageRGB8 decode_image_file(const std::filesystem::path& path, const ImageLimits& limits = {});

// Decodes an image held in memory; `name` is what error messages call it (usually its file name).
ImageRGB8 decode_image_bytes(std::span<const std::byte> bytes, std::string_view name, const ImageLimits& limits = {});

// An uncompressed camera image as ROS carries it (sensor_msgs/Image): rows of `step` bytes in one of the
// encodings rgb8, bgr8, rgba8, bgra8, mono8 (rgb16/bgr16/mono16 and Bayer patterns are refused by name).
struct RawImageView {
  std::string_view encoding;
  uint32_t width = 0, height = 0, step = 0;
  bool big_endian = false;
  std::span<const uint8_t> data;
};
// Converts to RGB; throws navee::Error naming `name` when the encoding is unsupported, the step is shorter
// than a row or the data shorter than height rows, or the size passes the limits.
ImageRGB8 decode_raw_image(const RawImageView& raw, std::string_view name, const ImageLimits& limits = {});

// Writes an 8-bit RGB PNG (for looking at tiles while debugging). Atomic: the image is written to a
// temporary file beside `path` and renamed over it, so a reader never sees a half-written file.
void write_png(const std::filesystem::path& path, const ImageRGB8& image);

}  // namespace navee
