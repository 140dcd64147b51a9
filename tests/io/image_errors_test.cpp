// Bad inputs: truncated and corrupt files, decompression bombs, empty, unknown and missing files. Every
// one must end in navee::Error naming the file (never a crash, a hang or a huge allocation).

#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>

#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <string>
#include <vector>

#include "image_encoders.hpp"
#include "support/error_text.hpp"
#include "support/shared_data.hpp"

namespace {

using navee::ImageRGB8;
using navee::decode_image_bytes;
using navee::decode_image_file;
using navee::ImageLimits;

// The message of the navee::Error that decoding throws ("" when it does not throw).
std::string error_of(std::span<const std::byte> bytes, const std::string& name, const ImageLimits& limits = {}) {
  return navee::test::error_of([&] { (void)decode_image_bytes(bytes, name, limits); });
}

std::vector<std::byte> sample_png(bool interlaced) {
  navee::test::PngSpec s{40, 30, PNG_COLOR_TYPE_RGB, 8, interlaced, std::vector<uint8_t>(40 * 30 * 3), {}, {}};
  for (size_t i = 0; i < s.rows.size(); ++i) s.rows[i] = static_cast<uint8_t>(i * 7 + i / 5);
  return navee::test::encode_png(s);
}

std::vector<std::byte> sample_jpeg(bool progressive) {
  navee::test::JpegSpec s{40, 30, 3, false, progressive, false, 90, std::vector<uint8_t>(40 * 30 * 3), {}};
  for (size_t i = 0; i < s.pixels.size(); ++i) s.pixels[i] = static_cast<uint8_t>(i * 13 + i / 7);
  return navee::test::encode_jpeg(s);
}

// Every prefix of the file: short ones must be refused with the file's name; none may crash. A prefix
// that still holds every pixel (only trailing chunks/markers missing) may decode, at the right size.
void check_all_truncations(const std::vector<std::byte>& file, const std::string& name, size_t step) {
  const ImageRGB8 whole = decode_image_bytes(file, name);
  for (size_t len = 0; len < file.size(); len += step) {
    const std::span<const std::byte> prefix(file.data(), len);
    const std::string message = error_of(prefix, name);
    if (len < file.size() * 9 / 10) {
      EXPECT_NE(message.find(name), std::string::npos)
          << name << " truncated to " << len << " bytes: '" << message << "'";
    }
    if (message.empty()) {
      const ImageRGB8 img = decode_image_bytes(prefix, name);
      EXPECT_EQ(img.width, whole.width);
      EXPECT_EQ(img.height, whole.height);
    }
  }
}

TEST(ImageErrors, TruncatedSyntheticFilesAreRefusedAtEveryLength) {
  check_all_truncations(sample_png(false), "cut.png", 1);
  check_all_truncations(sample_png(true), "cut_interlaced.png", 1);
  check_all_truncations(sample_jpeg(false), "cut.jpg", 1);
  check_all_truncations(sample_jpeg(true), "cut_progressive.jpg", 1);
}

TEST(ImageErrors, TruncatedFixturesAreRefused) {
  NAVEE_REQUIRE_SHARED("fixtures/images/portrait450x1000.jpg");
  const auto dir = navee::test::shared_path("fixtures/images");
  check_all_truncations(navee::test::read_bytes((dir / "portrait450x1000.jpg").string()), "portrait.jpg", 97);
  check_all_truncations(navee::test::read_bytes((dir / "tile336.png").string()), "tile336.png", 997);
}

TEST(ImageErrors, TruncatedJpegSaysItIsTruncated) {
  const auto file = sample_jpeg(false);
  const std::string message = error_of(std::span(file).first(file.size() / 2), "half.jpg");
  EXPECT_NE(message.find("half.jpg"), std::string::npos) << message;
  EXPECT_NE(message.find("Premature end of JPEG file"), std::string::npos) << message;
}

TEST(ImageErrors, CorruptPngDataIsRefusedByItsChecksum) {
  auto file = sample_png(false);
  // Flip one byte anywhere after the signature and before the final 12-byte IEND chunk: a CRC or zlib
  // check must catch each. (What follows the image data is not read, as PIL does not insist on it.)
  for (size_t i = 8; i + 12 < file.size(); ++i) {
    auto bad = file;
    bad[i] ^= std::byte{0x5A};
    const std::string message = error_of(bad, "flipped.png");
    EXPECT_NE(message.find("flipped.png"), std::string::npos) << "byte " << i << ": '" << message << "'";
  }
}

TEST(ImageErrors, CorruptJpegBytesNeverCrash) {
  // JPEG has no checksums: corrupt entropy data decodes to garbage (as in PIL); headers must be refused.
  for (const bool progressive : {false, true}) {
    const auto file = sample_jpeg(progressive);
    for (size_t i = 2; i < file.size(); ++i) {
      for (const std::byte mask : {std::byte{0x01}, std::byte{0x80}, std::byte{0xFF}}) {
        auto bad = file;
        bad[i] ^= mask;
        const std::string message = error_of(bad, "flipped.jpg");
        if (!message.empty()) {
          EXPECT_NE(message.find("flipped.jpg"), std::string::npos) << message;
        }
      }
    }
  }
}

TEST(ImageErrors, PngBombIsRefusedFromItsHeader) {
  const auto header = navee::test::png_header_only(100000, 100000);
  const std::string message = error_of(header, "bomb.png");
  EXPECT_NE(message.find("bomb.png"), std::string::npos) << message;
  EXPECT_NE(message.find("100000x100000"), std::string::npos) << message;
  EXPECT_NE(message.find("100000000"), std::string::npos) << message;  // the limit
}

TEST(ImageErrors, JpegBombIsRefusedFromItsHeader) {
  auto file = sample_jpeg(false);
  // Rewrite the SOF0 frame size (FF C0, length, precision, height, width) to 60000 x 60000.
  size_t sof = 2;
  while (sof + 9 < file.size() && !(file[sof] == std::byte{0xFF} && file[sof + 1] == std::byte{0xC0})) ++sof;
  ASSERT_LT(sof + 9, file.size());
  for (const size_t at : {sof + 5, sof + 7}) {
    file[at] = std::byte{60000 >> 8};
    file[at + 1] = std::byte{60000 & 0xFF};
  }
  const std::string message = error_of(file, "bomb.jpg");
  EXPECT_NE(message.find("60000x60000"), std::string::npos) << message;
  EXPECT_NE(message.find("bomb.jpg"), std::string::npos) << message;
}

TEST(ImageErrors, PixelLimitIsConfigurable) {
  const auto file = sample_png(false);  // 40 x 30 = 1200 pixels
  EXPECT_NE(error_of(file, "small.png", ImageLimits{1199, 1 << 20}).find("1200 pixels"), std::string::npos);
  EXPECT_EQ(error_of(file, "small.png", ImageLimits{1200, 1 << 20}), "");
  const auto jpeg = sample_jpeg(false);
  EXPECT_NE(error_of(jpeg, "small.jpg", ImageLimits{1199, 1 << 20}).find("above the limit"), std::string::npos);
}

TEST(ImageErrors, FileSizeLimitIsChecked) {
  const auto file = sample_png(false);
  EXPECT_NE(error_of(file, "big.png", ImageLimits{100'000'000, 10}).find("max_file_bytes"), std::string::npos);
}

TEST(ImageErrors, EmptyUnknownAndUnsupportedFormatsAreNamed) {
  EXPECT_NE(error_of({}, "empty.png").find("empty.png: image is empty"), std::string::npos);
  const std::string text = "hello, this is not an image";
  const std::string unknown = error_of(std::as_bytes(std::span(text)), "notes.jpg");
  EXPECT_NE(unknown.find("notes.jpg: unknown image format"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("68 65 6c 6c"), std::string::npos) << unknown;  // the bytes it saw
  const std::string gif = "GIF89a\x01\x00\x01\x00";
  EXPECT_NE(error_of(std::as_bytes(std::span(gif)), "anim.png").find("GIF"), std::string::npos);
  // The extension does not matter: a PNG named .jpg decodes as PNG.
  EXPECT_EQ(error_of(sample_png(false), "misnamed.jpg"), "");
}

TEST(ImageErrors, MissingEmptyAndDirectoryPathsAreNamed) {
  const auto dir = std::filesystem::path(testing::TempDir()) / "navee_image_errors_test";
  std::filesystem::create_directories(dir);
  const auto missing = dir / "missing.png";
  std::filesystem::remove(missing);
  const auto empty = dir / "empty.jpg";
  navee::test::write_bytes(empty.string(), {});
  for (const auto& path : {missing, empty, dir}) {
    try {
      (void)decode_image_file(path);
      ADD_FAILURE() << "expected navee::Error for " << path;
    } catch (const navee::Error& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
  }
}

}  // namespace
