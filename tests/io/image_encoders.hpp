#pragma once
// Test-only encoders: PNG and JPEG files of every layout the decoder must handle, made in memory with
// libpng and libjpeg-turbo, so the tests control exactly what is stored.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace navee::test {

struct PngSpec {
  int width = 0;
  int height = 0;
  int color_type = 0;  // PNG_COLOR_TYPE_*
  int bit_depth = 8;
  bool interlaced = false;
  std::vector<uint8_t> rows;     // packed as PNG stores them (16-bit samples big-endian), no padding
  std::vector<uint8_t> palette;  // R, G, B per entry (palette images)
  std::vector<uint8_t> trns;     // palette alpha entries (palette images)
};

// Throws std::runtime_error on a libpng error.
std::vector<std::byte> encode_png(const PngSpec& spec);

// Only the signature and IHDR chunk of a PNG claiming width x height 8-bit RGB pixels (a bomb header).
std::vector<std::byte> png_header_only(uint32_t width, uint32_t height);

struct JpegSpec {
  int width = 0;
  int height = 0;
  int components = 3;       // 1 gray, 3 RGB (stored as YCbCr), 4 CMYK
  bool store_ycck = false;  // with components == 4: store as YCCK instead of CMYK
  bool progressive = false;
  bool full_chroma = false;  // 4:4:4 instead of libjpeg's default 4:2:0
  int quality = 90;
  std::vector<uint8_t> pixels;  // width * height * components
  std::vector<uint8_t> app1;    // written as an APP1 marker when not empty (e.g. an Exif block)
};

std::vector<std::byte> encode_jpeg(const JpegSpec& spec);

std::vector<std::byte> read_bytes(const std::string& path);
void write_bytes(const std::string& path, std::span<const std::byte> bytes);

}  // namespace navee::test
