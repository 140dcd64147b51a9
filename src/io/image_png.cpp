// PNG decoding with libpng into RGB8, as PIL's open(...).convert('RGB') gives it: 16-bit samples keep the
// high byte, low-bit gray is scaled to 0..255, palettes are looked up, alpha and tRNS are dropped.
//
// libpng reports errors through png_error, which must not return: we longjmp back (png_jmpbuf). As in
// image_jpeg.cpp, each setjmp sits in a small function whose frame has no C++ object with a destructor;
// the libpng structs and all buffers are owned by RAII objects in the caller's frame.

#include <navee/core/error.hpp>

#include "io/image_codecs.hpp"

#include <png.h>

#include <cstdio>
#include <cstring>
#include <vector>

namespace navee::image_detail {
namespace {

struct PngSource {
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t offset = 0;
};

// Owns the read structs; the message of the last error is kept here for the caller.
struct PngDecoder {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngSource source;
  char message[256] = {};

  PngDecoder() = default;
  PngDecoder(const PngDecoder&) = delete;
  PngDecoder& operator=(const PngDecoder&) = delete;
  ~PngDecoder() {
    if (png != nullptr) png_destroy_read_struct(&png, info != nullptr ? &info : nullptr, nullptr);
  }
};

void on_error(png_structp png, png_const_charp text) {
  auto* d = static_cast<PngDecoder*>(png_get_error_ptr(png));
  std::snprintf(d->message, sizeof d->message, "%s", text != nullptr ? text : "unknown libpng error");
  png_longjmp(png, 1);
}

// Warnings (bad ancillary chunks, e.g. a broken CRC in a text chunk) do not change the pixels: ignored,
// as PIL ignores them, rather than printed to stderr.
void on_warning(png_structp, png_const_charp) {}

void on_read(png_structp png, png_bytep out, size_t count) {
  auto* source = static_cast<PngSource*>(png_get_io_ptr(png));
  if (count > source->size - source->offset) png_error(png, "file is truncated (unexpected end of data)");
  std::memcpy(out, source->data + source->offset, count);
  source->offset += count;
}

struct PngLayout {
  png_uint_32 width = 0;
  png_uint_32 height = 0;
  int channels = 0;  // after the transforms below: 1 gray, 2 gray+alpha, 3 RGB, 4 RGBA; 8 bits each
  size_t row_bytes = 0;
};

// Creates the reader and reads the header. False (with d.message set) on error.
bool read_header(PngDecoder& d, png_uint_32* width, png_uint_32* height) {
  d.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &d, on_error, on_warning);
  if (d.png == nullptr) {
    std::snprintf(d.message, sizeof d.message, "cannot create the libpng reader");
    return false;
  }
  d.info = png_create_info_struct(d.png);
  if (d.info == nullptr) {
    std::snprintf(d.message, sizeof d.message, "cannot create the libpng info struct");
    return false;
  }
  if (setjmp(png_jmpbuf(d.png)) != 0) return false;
  png_set_read_fn(d.png, &d.source, on_read);
  // We check the pixel count ourselves (check_image_dimensions); lift libpng's own 1M x 1M default so the
  // refusal comes from our guard with our message.
  png_set_user_limits(d.png, PNG_UINT_31_MAX, PNG_UINT_31_MAX);
  png_read_info(d.png, d.info);
  *width = png_get_image_width(d.png, d.info);
  *height = png_get_image_height(d.png, d.info);
  return true;
}

// Sets the transforms to 8-bit gray/gray+alpha/RGB/RGBA and reports the resulting layout. False on error.
bool set_transforms(PngDecoder& d, PngLayout* layout) {
  if (setjmp(png_jmpbuf(d.png)) != 0) return false;
  const int color_type = png_get_color_type(d.png, d.info);
  const int bit_depth = png_get_bit_depth(d.png, d.info);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(d.png);
  if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(d.png);
  if (bit_depth == 16) png_set_strip_16(d.png);  // keeps the high byte, as PIL's ";16B" raw modes do
  png_set_interlace_handling(d.png);
  png_read_update_info(d.png, d.info);
  layout->width = png_get_image_width(d.png, d.info);
  layout->height = png_get_image_height(d.png, d.info);
  layout->channels = png_get_channels(d.png, d.info);
  layout->row_bytes = png_get_rowbytes(d.png, d.info);
  if (png_get_bit_depth(d.png, d.info) != 8 || layout->channels < 1 || layout->channels > 4 ||
      layout->row_bytes != static_cast<size_t>(layout->width) * static_cast<size_t>(layout->channels)) {
    std::snprintf(d.message, sizeof d.message, "unexpected layout after transforms (%d channels, %zu bytes a row)",
                  layout->channels, layout->row_bytes);
    return false;
  }
  return true;
}

// Reads all rows (every interlace pass) into `rows`. False on error.
bool read_rows(PngDecoder& d, png_bytepp rows) {
  if (setjmp(png_jmpbuf(d.png)) != 0) return false;
  png_read_image(d.png, rows);
  return true;
}

// Gray -> R=G=B; alpha dropped (PIL's convert('RGB') neither composites nor premultiplies).
void to_rgb(const uint8_t* in, int channels, uint8_t* out, size_t pixels) {
  for (size_t i = 0; i < pixels; ++i, in += channels, out += 3) {
    if (channels <= 2) {
      out[0] = out[1] = out[2] = in[0];
    } else {
      out[0] = in[0];
      out[1] = in[1];
      out[2] = in[2];
    }
  }
}

uint32_t big_endian_u32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

// The dimensions from IHDR, which the PNG spec requires right after the 8-byte signature. libpng's
// png_read_info only returns after reading up to the first IDAT; checking IHDR ourselves refuses a bomb
// from its first 24 bytes, whatever follows.
void check_ihdr_dimensions(std::span<const uint8_t> bytes, std::string_view name, const ImageLimits& limits) {
  constexpr size_t kIhdrEnd = 8 + 4 + 4 + 8;  // signature, chunk length, "IHDR", width, height
  if (bytes.size() < kIhdrEnd || std::memcmp(bytes.data() + 12, "IHDR", 4) != 0) return;  // libpng reports it
  check_image_dimensions(big_endian_u32(bytes.data() + 16), big_endian_u32(bytes.data() + 20), name, "PNG", limits);
}

}  // namespace

ImageRGB8 decode_png(std::span<const uint8_t> bytes, std::string_view name, const ImageLimits& limits) {
  check_ihdr_dimensions(bytes, name, limits);
  PngDecoder d;
  d.source = PngSource{bytes.data(), bytes.size(), 0};
  png_uint_32 width = 0;
  png_uint_32 height = 0;
  if (!read_header(d, &width, &height)) fail("{}: cannot read PNG header: {}", name, d.message);
  check_image_dimensions(width, height, name, "PNG", limits);

  PngLayout layout;
  if (!set_transforms(d, &layout)) fail("{}: cannot decode PNG: {}", name, d.message);
  ImageRGB8 image(static_cast<int>(layout.width), static_cast<int>(layout.height));
  const size_t pixels = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);

  // RGB rows land directly in the image; other layouts go through one full buffer (interlaced files need
  // the whole image anyway, since every pass touches every row).
  std::vector<uint8_t> staging(layout.channels == 3 ? 0 : pixels * static_cast<size_t>(layout.channels));
  uint8_t* target = layout.channels == 3 ? image.pixels.data() : staging.data();
  std::vector<png_bytep> rows(layout.height);
  for (size_t y = 0; y < rows.size(); ++y) rows[y] = target + y * layout.row_bytes;
  if (!read_rows(d, rows.data())) fail("{}: cannot decode PNG: {}", name, d.message);
  if (layout.channels != 3) to_rgb(staging.data(), layout.channels, image.pixels.data(), pixels);
  return image;
}

}  // namespace navee::image_detail
