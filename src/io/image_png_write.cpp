// Writing RGB8 PNGs (debugging tiles): into a temporary file beside the target, then renamed over it, so
// that a reader never sees half a file and a failed write leaves the old file alone.
//
// libpng's errors longjmp (see image_png.cpp): the setjmp sits in write_rows, whose frame holds only plain
// pointers; the FILE and the libpng struct are owned by RAII objects in the caller's frame.

#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace navee {
namespace {

struct PngWriter {
  png_structp png = nullptr;
  png_infop info = nullptr;
  char message[256] = {};

  PngWriter() = default;
  PngWriter(const PngWriter&) = delete;
  PngWriter& operator=(const PngWriter&) = delete;
  ~PngWriter() {
    if (png != nullptr) png_destroy_write_struct(&png, info != nullptr ? &info : nullptr);
  }
};

struct FileCloser {
  std::FILE* file = nullptr;
  ~FileCloser() {
    if (file != nullptr) std::fclose(file);
  }
};

void on_error(png_structp png, png_const_charp text) {
  auto* w = static_cast<PngWriter*>(png_get_error_ptr(png));
  std::snprintf(w->message, sizeof w->message, "%s", text != nullptr ? text : "unknown libpng error");
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

bool write_rows(PngWriter& w, std::FILE* file, png_uint_32 width, png_uint_32 height, png_bytepp rows) {
  if (setjmp(png_jmpbuf(w.png)) != 0) return false;
  png_init_io(w.png, file);
  png_set_IHDR(w.png, w.info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(w.png, w.info);
  png_write_image(w.png, rows);
  png_write_end(w.png, w.info);
  return true;
}

void write_png_file(const std::string& tmp, const std::filesystem::path& path, const ImageRGB8& image) {
  PngWriter w;
  w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &w, on_error, on_warning);
  if (w.png != nullptr) w.info = png_create_info_struct(w.png);
  if (w.png == nullptr || w.info == nullptr) fail("{}: cannot create the libpng writer", path.string());

  // libpng's row API is not const-correct; it only reads the rows.
  std::vector<png_bytep> rows(static_cast<size_t>(image.height));
  for (size_t y = 0; y < rows.size(); ++y)
    rows[y] = const_cast<png_bytep>(image.pixels.data() + y * static_cast<size_t>(image.width) * 3);

  FileCloser out{std::fopen(tmp.c_str(), "wb")};
  if (out.file == nullptr) fail("{}: cannot create {}: {}", path.string(), tmp, std::strerror(errno));
  if (!write_rows(w, out.file, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height),
                  rows.data()))
    fail("{}: cannot write PNG: {}", path.string(), w.message);
  // Disk-full and I/O errors often surface only when the buffers are flushed or the file is closed.
  if (std::fflush(out.file) != 0) fail("{}: cannot write {}: {}", path.string(), tmp, std::strerror(errno));
  std::FILE* file = out.file;
  out.file = nullptr;
  if (std::fclose(file) != 0) fail("{}: cannot close {}: {}", path.string(), tmp, std::strerror(errno));
}

}  // namespace

void write_png(const std::filesystem::path& path, const ImageRGB8& image) {
  const std::string name = path.string();
  if (image.width <= 0 || image.height <= 0)
    fail("{}: cannot write an empty image ({}x{}) as PNG", name, image.width, image.height);
  const size_t expected = static_cast<size_t>(image.width) * static_cast<size_t>(image.height) * 3;
  if (image.pixels.size() != expected)
    fail("{}: image claims {}x{} RGB pixels ({} bytes) but holds {} bytes", name, image.width, image.height,
         expected, image.pixels.size());

  // The pid keeps two processes writing the same path from sharing a temporary file.
  const std::string tmp = name + ".tmp." + std::to_string(::getpid());
  try {
    write_png_file(tmp, path, image);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    fail("{}: cannot rename {} over it: {}", name, tmp, ec.message());
  }
}

}  // namespace navee
