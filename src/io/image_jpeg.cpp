// JPEG decoding with libjpeg-turbo, configured as PIL configures it (libjpeg's defaults: ISLOW DCT, fancy
// upsampling, RGB output), so that our pixels are PIL's pixels.
//
// libjpeg reports errors by calling error_exit, which must not return: we longjmp back. To make that safe,
// every setjmp lives in a small function whose frame holds no C++ object with a destructor, and everything
// that must be released on every path (the decompressor, the buffers) is owned by RAII objects in the
// caller's frame, outside the jump.

#include <navee/core/error.hpp>

#include "io/image_codecs.hpp"

#include <csetjmp>
#include <cstdio>
#include <string>
#include <vector>

// jpeglib.h needs size_t and FILE declared first.
#include <jerror.h>
#include <jpeglib.h>

namespace navee::image_detail {
namespace {

// A progressive file can hold thousands of tiny scans, each re-walking the whole coefficient buffer: a CPU
// bomb in a small file. libjpeg-turbo's own TurboJPEG API suggests 500 as a scan limit; real encoders
// write about 10.
constexpr int kMaxProgressiveScans = 500;

struct JpegErrorSink {
  jpeg_error_mgr mgr{};  // first member: libjpeg hands us a jpeg_error_mgr* that we cast back
  std::jmp_buf jump{};
  char message[JMSG_LENGTH_MAX] = {};
};

// All the C state of one decode, owned by the caller's frame; its destructor releases libjpeg's memory.
struct JpegDecoder {
  jpeg_decompress_struct cinfo{};
  JpegErrorSink errors;
  jpeg_progress_mgr progress{};
  bool created = false;

  JpegDecoder() = default;
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;
  ~JpegDecoder() {
    if (created) jpeg_destroy_decompress(&cinfo);
  }
};

[[noreturn]] void jump_with_libjpeg_message(j_common_ptr cinfo) {
  auto* sink = reinterpret_cast<JpegErrorSink*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, sink->message);
  std::longjmp(sink->jump, 1);
}

void on_error_exit(j_common_ptr cinfo) { jump_with_libjpeg_message(cinfo); }

// libjpeg keeps going after "corrupt data" warnings (as PIL does), but running out of data is a truncated
// file, which PIL refuses ("image file is truncated"): turn that warning into an error. Other messages are
// dropped instead of going to stderr.
void on_emit_message(j_common_ptr cinfo, int msg_level) {
  if (msg_level < 0 && cinfo->err->msg_code == JWRN_JPEG_EOF) jump_with_libjpeg_message(cinfo);
}

void on_progress(j_common_ptr cinfo) {
  if (!cinfo->is_decompressor) return;
  const auto* dinfo = reinterpret_cast<j_decompress_ptr>(cinfo);
  if (dinfo->input_scan_number > kMaxProgressiveScans) {
    auto* sink = reinterpret_cast<JpegErrorSink*>(cinfo->err);
    std::snprintf(sink->message, sizeof sink->message, "more than %d progressive scans (a CPU bomb?)",
                  kMaxProgressiveScans);
    std::longjmp(sink->jump, 1);
  }
}

// Creates the decompressor over `bytes` and reads the header. False (with the message in d.errors) on error.
bool read_header(JpegDecoder& d, const uint8_t* bytes, unsigned long size) {
  d.cinfo.err = jpeg_std_error(&d.errors.mgr);
  d.errors.mgr.error_exit = on_error_exit;
  d.errors.mgr.emit_message = on_emit_message;
  if (setjmp(d.errors.jump) != 0) return false;
  jpeg_create_decompress(&d.cinfo);
  d.created = true;
  d.progress.progress_monitor = on_progress;
  d.cinfo.progress = &d.progress;
  jpeg_mem_src(&d.cinfo, bytes, size);
  jpeg_read_header(&d.cinfo, TRUE);
  return true;
}

// Chooses the output colour space (RGB, or CMYK that we convert ourselves). False on error.
bool choose_output(JpegDecoder& d, bool* cmyk) {
  if (setjmp(d.errors.jump) != 0) return false;
  *cmyk = d.cinfo.jpeg_color_space == JCS_CMYK || d.cinfo.jpeg_color_space == JCS_YCCK;
  d.cinfo.out_color_space = *cmyk ? JCS_CMYK : JCS_RGB;
  jpeg_calc_output_dimensions(&d.cinfo);
  return true;
}

// Decodes every scanline into `rows` (stride `row_bytes`). False on error.
bool read_scanlines(JpegDecoder& d, uint8_t* rows, size_t row_bytes) {
  if (setjmp(d.errors.jump) != 0) return false;
  jpeg_start_decompress(&d.cinfo);
  while (d.cinfo.output_scanline < d.cinfo.output_height) {
    JSAMPROW row = rows + static_cast<size_t>(d.cinfo.output_scanline) * row_bytes;
    if (jpeg_read_scanlines(&d.cinfo, &row, 1) != 1) {
      std::snprintf(d.errors.message, sizeof d.errors.message, "decoder stopped at scanline %u of %u",
                    d.cinfo.output_scanline, d.cinfo.output_height);
      return false;
    }
  }
  // No jpeg_finish_decompress: every pixel is in, and what follows the last scan (EOI, trailing bytes)
  // does not change the image. jpeg_destroy_decompress releases everything.
  return true;
}

uint8_t muldiv255(int a, int b) {
  const int t = a * b + 128;
  return static_cast<uint8_t>(((t >> 8) + t) >> 8);
}

// PIL reads JPEG CMYK as Adobe's inverted CMYK ("CMYK;I"), then convert('RGB') computes
// R = (255-K) - C(255-K)/255 without colour management. Stored bytes s are 255-C etc., so 255-K = s_K.
void cmyk_inverted_to_rgb(const uint8_t* in, uint8_t* out, size_t pixels) {
  for (size_t i = 0; i < pixels; ++i, in += 4, out += 3) {
    const int not_k = in[3];
    for (int c = 0; c < 3; ++c) out[c] = static_cast<uint8_t>(not_k - muldiv255(255 - in[c], not_k));
  }
}

std::string describe_color_space(J_COLOR_SPACE space, int components) {
  switch (space) {
    case JCS_GRAYSCALE: return "grayscale";
    case JCS_RGB: return "RGB";
    case JCS_YCbCr: return "YCbCr";
    case JCS_CMYK: return "CMYK";
    case JCS_YCCK: return "YCCK";
    default: return fmt::format("unknown colour space with {} components", components);
  }
}

}  // namespace

ImageRGB8 decode_jpeg(std::span<const uint8_t> bytes, std::string_view name, const ImageLimits& limits) {
  JpegDecoder d;
  if (!read_header(d, bytes.data(), static_cast<unsigned long>(bytes.size())))
    fail("{}: cannot read JPEG header: {}", name, d.errors.message);
  check_image_dimensions(d.cinfo.image_width, d.cinfo.image_height, name, "JPEG", limits);

  const J_COLOR_SPACE space = d.cinfo.jpeg_color_space;
  if (space != JCS_GRAYSCALE && space != JCS_RGB && space != JCS_YCbCr && space != JCS_CMYK && space != JCS_YCCK)
    fail("{}: JPEG in {} is not supported (expected grayscale, YCbCr, RGB, CMYK or YCCK)", name,
         describe_color_space(space, d.cinfo.num_components));
  bool cmyk = false;
  if (!choose_output(d, &cmyk)) fail("{}: cannot decode JPEG: {}", name, d.errors.message);

  ImageRGB8 image(static_cast<int>(d.cinfo.output_width), static_cast<int>(d.cinfo.output_height));
  const size_t pixels = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
  if (!cmyk) {
    if (!read_scanlines(d, image.pixels.data(), static_cast<size_t>(image.width) * 3))
      fail("{}: cannot decode JPEG: {}", name, d.errors.message);
    return image;
  }
  std::vector<uint8_t> cmyk_pixels(pixels * 4);
  if (!read_scanlines(d, cmyk_pixels.data(), static_cast<size_t>(image.width) * 4))
    fail("{}: cannot decode JPEG ({}): {}", name, describe_color_space(space, 4), d.errors.message);
  cmyk_inverted_to_rgb(cmyk_pixels.data(), image.pixels.data(), pixels);
  return image;
}

}  // namespace navee::image_detail
