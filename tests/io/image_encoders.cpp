// libpng/libjpeg encoders for the tests. Errors longjmp back to a setjmp in a frame that holds only plain
// pointers; the C structs are released by RAII owners in the caller's frame (the same discipline as the
// decoders, so that the ASan build checks these too).

#include "image_encoders.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <fstream>
#include <stdexcept>

#include <jpeglib.h>

namespace navee::test {
namespace {

struct PngOut {
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::vector<std::byte> bytes;
  ~PngOut() {
    if (png != nullptr) png_destroy_write_struct(&png, info != nullptr ? &info : nullptr);
  }
};

void png_fail(png_structp png, png_const_charp) { png_longjmp(png, 1); }
void png_quiet(png_structp, png_const_charp) {}
void png_append(png_structp png, png_bytep data, size_t size) {
  auto* out = static_cast<std::vector<std::byte>*>(png_get_io_ptr(png));
  const auto* bytes = reinterpret_cast<const std::byte*>(data);
  out->insert(out->end(), bytes, bytes + size);
}
void png_no_flush(png_structp) {}

bool png_write_all(PngOut& o, const PngSpec& s, png_bytepp rows, png_colorp palette, int palette_size,
                   bool header_only) {
  if (setjmp(png_jmpbuf(o.png)) != 0) return false;
  png_set_write_fn(o.png, &o.bytes, png_append, png_no_flush);
  png_set_IHDR(o.png, o.info, static_cast<png_uint_32>(s.width), static_cast<png_uint_32>(s.height), s.bit_depth,
               s.color_type, s.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (palette_size > 0) png_set_PLTE(o.png, o.info, palette, palette_size);
  if (!s.trns.empty())
    png_set_tRNS(o.png, o.info, s.trns.data(), static_cast<int>(s.trns.size()), nullptr);
  png_write_info(o.png, o.info);
  if (header_only) return true;
  if (s.interlaced) png_set_interlace_handling(o.png);
  png_write_image(o.png, rows);
  png_write_end(o.png, o.info);
  return true;
}

std::vector<std::byte> encode_png_impl(const PngSpec& s, bool header_only) {
  PngOut o;
  o.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, png_fail, png_quiet);
  if (o.png == nullptr) throw std::runtime_error("png_create_write_struct");
  o.info = png_create_info_struct(o.png);
  const int channels = s.color_type == PNG_COLOR_TYPE_GRAY         ? 1
                       : s.color_type == PNG_COLOR_TYPE_GRAY_ALPHA ? 2
                       : s.color_type == PNG_COLOR_TYPE_RGB        ? 3
                       : s.color_type == PNG_COLOR_TYPE_RGBA       ? 4
                                                                   : 1;
  const size_t row_bytes = (static_cast<size_t>(s.width) * static_cast<size_t>(channels * s.bit_depth) + 7) / 8;
  std::vector<png_bytep> rows;
  if (!header_only) {
    if (s.rows.size() != row_bytes * static_cast<size_t>(s.height)) throw std::runtime_error("PngSpec rows size");
    for (int y = 0; y < s.height; ++y)
      rows.push_back(const_cast<png_bytep>(s.rows.data() + static_cast<size_t>(y) * row_bytes));
  }
  std::vector<png_color> colours(s.palette.size() / 3);
  for (size_t i = 0; i < colours.size(); ++i)
    colours[i] = png_color{s.palette[3 * i], s.palette[3 * i + 1], s.palette[3 * i + 2]};
  if (!png_write_all(o, s, rows.data(), colours.data(), static_cast<int>(colours.size()), header_only))
    throw std::runtime_error("libpng write error");
  return std::move(o.bytes);
}

struct JpegErr {
  jpeg_error_mgr mgr{};  // first: libjpeg's jpeg_error_mgr* is cast back to JpegErr*
  std::jmp_buf jump{};
};

struct JpegOut {
  jpeg_compress_struct cinfo{};
  JpegErr err;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  bool created = false;
  ~JpegOut() {
    if (created) jpeg_destroy_compress(&cinfo);
    std::free(buffer);
  }
};

void jpeg_fail(j_common_ptr cinfo) {
  std::longjmp(reinterpret_cast<JpegErr*>(cinfo->err)->jump, 1);
}

bool jpeg_write_all(JpegOut& o, const JpegSpec& s) {
  o.cinfo.err = jpeg_std_error(&o.err.mgr);
  o.err.mgr.error_exit = jpeg_fail;
  if (setjmp(o.err.jump) != 0) return false;
  jpeg_create_compress(&o.cinfo);
  o.created = true;
  jpeg_mem_dest(&o.cinfo, &o.buffer, &o.size);
  o.cinfo.image_width = static_cast<JDIMENSION>(s.width);
  o.cinfo.image_height = static_cast<JDIMENSION>(s.height);
  o.cinfo.input_components = s.components;
  o.cinfo.in_color_space = s.components == 1 ? JCS_GRAYSCALE : s.components == 3 ? JCS_RGB : JCS_CMYK;
  jpeg_set_defaults(&o.cinfo);
  if (s.components == 4) jpeg_set_colorspace(&o.cinfo, s.store_ycck ? JCS_YCCK : JCS_CMYK);
  jpeg_set_quality(&o.cinfo, s.quality, TRUE);
  if (s.full_chroma)
    for (int c = 0; c < o.cinfo.num_components; ++c)
      o.cinfo.comp_info[c].h_samp_factor = o.cinfo.comp_info[c].v_samp_factor = 1;
  if (s.progressive) jpeg_simple_progression(&o.cinfo);
  jpeg_start_compress(&o.cinfo, TRUE);
  if (!s.app1.empty())
    jpeg_write_marker(&o.cinfo, JPEG_APP0 + 1, s.app1.data(), static_cast<unsigned int>(s.app1.size()));
  const size_t stride = static_cast<size_t>(s.width) * static_cast<size_t>(s.components);
  while (o.cinfo.next_scanline < o.cinfo.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(s.pixels.data() + o.cinfo.next_scanline * stride);
    jpeg_write_scanlines(&o.cinfo, &row, 1);
  }
  jpeg_finish_compress(&o.cinfo);
  return true;
}

}  // namespace

std::vector<std::byte> encode_png(const PngSpec& spec) { return encode_png_impl(spec, false); }

std::vector<std::byte> png_header_only(uint32_t width, uint32_t height) {
  PngSpec spec;
  spec.width = static_cast<int>(width);
  spec.height = static_cast<int>(height);
  spec.color_type = PNG_COLOR_TYPE_RGB;
  return encode_png_impl(spec, true);
}

std::vector<std::byte> encode_jpeg(const JpegSpec& spec) {
  if (spec.pixels.size() != static_cast<size_t>(spec.width) * static_cast<size_t>(spec.height) *
                                static_cast<size_t>(spec.components))
    throw std::runtime_error("JpegSpec pixels size");
  JpegOut o;
  if (!jpeg_write_all(o, spec)) throw std::runtime_error("libjpeg write error");
  const auto* bytes = reinterpret_cast<const std::byte*>(o.buffer);
  return {bytes, bytes + o.size};
}

std::vector<std::byte> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto* bytes = reinterpret_cast<const std::byte*>(chars.data());
  return {bytes, bytes + chars.size()};
}

void write_bytes(const std::string& path, std::span<const std::byte> bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace navee::test
