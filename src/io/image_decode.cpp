// Format dispatch by magic bytes, whole-file reading with a size limit, and the shared dimension guard.

#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>

#include "io/image_codecs.hpp"

#include <array>
#include <cerrno>
#include <climits>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

namespace navee {
namespace {

constexpr std::array<uint8_t, 3> kJpegMagic = {0xFF, 0xD8, 0xFF};
constexpr std::array<uint8_t, 8> kPngMagic = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};

template <size_t N>
bool starts_with(std::span<const uint8_t> bytes, const std::array<uint8_t, N>& magic) {
  return bytes.size() >= N && std::memcmp(bytes.data(), magic.data(), N) == 0;
}

bool starts_with_text(std::span<const uint8_t> bytes, std::string_view text, size_t offset = 0) {
  return bytes.size() >= offset + text.size() && std::memcmp(bytes.data() + offset, text.data(), text.size()) == 0;
}

// Names formats people commonly feed by mistake, so the refusal says what the file is.
std::string_view recognise_unsupported(std::span<const uint8_t> bytes) {
  if (starts_with_text(bytes, "GIF87a") || starts_with_text(bytes, "GIF89a")) return "GIF";
  if (starts_with_text(bytes, "BM")) return "BMP";
  if (starts_with_text(bytes, "RIFF") && starts_with_text(bytes, "WEBP", 8)) return "WebP";
  if (starts_with_text(bytes, std::string_view("II*\0", 4)) || starts_with_text(bytes, std::string_view("MM\0*", 4)))
    return "TIFF";
  if (starts_with_text(bytes, "ftyp", 4)) return "HEIF/AVIF (ISO media)";
  if (starts_with_text(bytes, "P3") || starts_with_text(bytes, "P6")) return "PPM";
  return {};
}

std::string hex_prefix(std::span<const uint8_t> bytes) {
  std::string out;
  for (size_t i = 0; i < bytes.size() && i < 8; ++i) out += fmt::format("{}{:02x}", i == 0 ? "" : " ", bytes[i]);
  return out;
}

}  // namespace

namespace image_detail {

void check_image_dimensions(uint64_t width, uint64_t height, std::string_view name, std::string_view format,
                            const ImageLimits& limits) {
  if (width == 0 || height == 0) fail("{}: {} header gives an empty image ({}x{})", name, format, width, height);
  if (width > INT_MAX || height > INT_MAX)
    fail("{}: {} image is {}x{}, too large to represent (each side must be at most {})", name, format, width,
         height, INT_MAX);
  const uint64_t pixels = width * height;  // both < 2^31: cannot overflow
  if (pixels > limits.max_pixels)
    fail("{}: {} image is {}x{} = {} pixels, above the limit of {} pixels (ImageLimits::max_pixels, a guard "
         "against decompression bombs); refusing to decode it",
         name, format, width, height, pixels, limits.max_pixels);
}

}  // namespace image_detail

ImageRGB8 decode_image_bytes(std::span<const std::byte> bytes, std::string_view name, const ImageLimits& limits) {
  const std::span<const uint8_t> data(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  if (data.empty()) fail("{}: image is empty (0 bytes)", name);
  if (data.size() > limits.max_file_bytes)
    fail("{}: image is {} bytes, above the limit of {} bytes (ImageLimits::max_file_bytes)", name, data.size(),
         limits.max_file_bytes);
  if (starts_with(data, kJpegMagic)) return image_detail::decode_jpeg(data, name, limits);
  if (starts_with(data, kPngMagic)) return image_detail::decode_png(data, name, limits);
  if (const std::string_view other = recognise_unsupported(data); !other.empty())
    fail("{}: looks like a {} file; only JPEG and PNG images are supported", name, other);
  fail("{}: unknown image format (first bytes: {}); expected JPEG (ff d8 ff) or PNG (89 50 4e 47 0d 0a 1a 0a)",
       name, hex_prefix(data));
}

ImageRGB8 decode_image_file(const std::filesystem::path& path, const ImageLimits& limits) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) fail("{}: cannot open image file: no such file", name);
  if (!std::filesystem::is_regular_file(status)) fail("{}: cannot open image file: not a regular file", name);
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) fail("{}: cannot read image file size: {}", name, ec.message());
  if (size > limits.max_file_bytes)
    fail("{}: image file is {} bytes, above the limit of {} bytes (ImageLimits::max_file_bytes)", name, size,
         limits.max_file_bytes);

  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open image file: {}", name, std::strerror(errno));
  std::vector<std::byte> bytes(static_cast<size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (static_cast<uintmax_t>(in.gcount()) != size)
    fail("{}: read {} of {} bytes of the image file", name, in.gcount(), size);
  return decode_image_bytes(bytes, name, limits);
}

}  // namespace navee
