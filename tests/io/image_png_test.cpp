// PNG layouts to RGB8 as PIL's convert('RGB') gives them, and write_png round trips.

#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>

#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "image_encoders.hpp"

namespace {

using navee::ImageRGB8;
using navee::decode_image_bytes;
using navee::test::encode_png;
using navee::test::PngSpec;

constexpr int kPngW = 13;  // odd sizes: partial bytes at 1/2/4 bits, uneven interlace passes
constexpr int kPngH = 11;

std::vector<uint8_t> pattern(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = static_cast<uint8_t>(rng() & 0xFF);
  return v;
}

void expect_pixel(const ImageRGB8& img, int x, int y, int r, int g, int b) {
  const uint8_t* p = img.at(x, y);
  EXPECT_EQ(p[0], r) << "R at " << x << "," << y;
  EXPECT_EQ(p[1], g) << "G at " << x << "," << y;
  EXPECT_EQ(p[2], b) << "B at " << x << "," << y;
}

ImageRGB8 decode(const PngSpec& spec) {
  const auto bytes = encode_png(spec);
  ImageRGB8 img = decode_image_bytes(bytes, "test.png");
  EXPECT_EQ(img.width, spec.width);
  EXPECT_EQ(img.height, spec.height);
  EXPECT_EQ(img.pixels.size(), static_cast<size_t>(spec.width * spec.height * 3));
  return img;
}

class PngBothInterlaces : public testing::TestWithParam<bool> {};

TEST_P(PngBothInterlaces, Rgb8IsExact) {
  PngSpec s{kPngW, kPngH, PNG_COLOR_TYPE_RGB, 8, GetParam(), pattern(kPngW * kPngH * 3, 1), {}, {}};
  const ImageRGB8 img = decode(s);
  EXPECT_EQ(img.pixels, s.rows);
}

TEST_P(PngBothInterlaces, Rgba8DropsAlphaWithoutCompositing) {
  PngSpec s{kPngW, kPngH, PNG_COLOR_TYPE_RGBA, 8, GetParam(), pattern(kPngW * kPngH * 4, 2), {}, {}};
  s.rows[3] = 0;  // a fully transparent pixel keeps its colour
  const ImageRGB8 img = decode(s);
  for (int y = 0; y < kPngH; ++y)
    for (int x = 0; x < kPngW; ++x) {
      const uint8_t* in = s.rows.data() + (y * kPngW + x) * 4;
      expect_pixel(img, x, y, in[0], in[1], in[2]);
    }
}

TEST_P(PngBothInterlaces, Rgb16AndRgba16KeepTheHighByte) {
  for (const int type : {PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGBA}) {
    const int channels = type == PNG_COLOR_TYPE_RGB ? 3 : 4;
    PngSpec s{kPngW, kPngH, type, 16, GetParam(), pattern(kPngW * kPngH * channels * 2, 3), {}, {}};
    const ImageRGB8 img = decode(s);
    for (int y = 0; y < kPngH; ++y)
      for (int x = 0; x < kPngW; ++x) {
        const uint8_t* in = s.rows.data() + (y * kPngW + x) * channels * 2;  // big-endian: high byte first
        expect_pixel(img, x, y, in[0], in[2], in[4]);
      }
  }
}

TEST_P(PngBothInterlaces, Gray8AndGray16AndGrayAlphaBecomeEqualChannels) {
  const PngSpec gray8{kPngW, kPngH, PNG_COLOR_TYPE_GRAY, 8, GetParam(), pattern(kPngW * kPngH, 4), {}, {}};
  const PngSpec gray16{kPngW, kPngH, PNG_COLOR_TYPE_GRAY, 16, GetParam(), pattern(kPngW * kPngH * 2, 5), {}, {}};
  const PngSpec gray_alpha8{kPngW, kPngH, PNG_COLOR_TYPE_GRAY_ALPHA, 8, GetParam(), pattern(kPngW * kPngH * 2, 6),
                            {},    {}};
  const PngSpec gray_alpha16{kPngW, kPngH, PNG_COLOR_TYPE_GRAY_ALPHA, 16, GetParam(), pattern(kPngW * kPngH * 4, 7),
                             {},    {}};
  const struct {
    const PngSpec* spec;
    int bytes_per_pixel;
  } cases[] = {{&gray8, 1}, {&gray16, 2}, {&gray_alpha8, 2}, {&gray_alpha16, 4}};
  for (const auto& c : cases) {
    const ImageRGB8 img = decode(*c.spec);
    for (int y = 0; y < kPngH; ++y)
      for (int x = 0; x < kPngW; ++x) {
        const int v = c.spec->rows[static_cast<size_t>((y * kPngW + x) * c.bytes_per_pixel)];
        expect_pixel(img, x, y, v, v, v);
      }
  }
}

TEST_P(PngBothInterlaces, LowBitGrayIsScaledToFullRange) {
  for (const int bits : {1, 2, 4}) {
    const int max = (1 << bits) - 1;
    const size_t row_bytes = (kPngW * bits + 7) / 8;
    PngSpec s{kPngW, kPngH, PNG_COLOR_TYPE_GRAY, bits, GetParam(), pattern(row_bytes * kPngH, 8 + bits), {}, {}};
    const ImageRGB8 img = decode(s);
    for (int y = 0; y < kPngH; ++y)
      for (int x = 0; x < kPngW; ++x) {
        const int bit = x * bits;
        const int byte = s.rows[y * row_bytes + bit / 8];
        const int sample = (byte >> (8 - bits - bit % 8)) & max;
        const int v = sample * 255 / max;
        expect_pixel(img, x, y, v, v, v);
      }
  }
}

TEST_P(PngBothInterlaces, PaletteWithAndWithoutTransparencyLooksUpColours) {
  for (const int bits : {1, 2, 4, 8}) {
    for (const bool with_trns : {false, true}) {
      const int entries = 1 << bits;
      const size_t row_bytes = (kPngW * bits + 7) / 8;
      PngSpec s{kPngW, kPngH, PNG_COLOR_TYPE_PALETTE, bits, GetParam(), pattern(row_bytes * kPngH, 20 + bits), {}, {}};
      s.palette = pattern(static_cast<size_t>(entries) * 3, 30 + bits);
      if (with_trns) s.trns = std::vector<uint8_t>(static_cast<size_t>(entries), 0);  // all fully transparent
      const ImageRGB8 img = decode(s);
      for (int y = 0; y < kPngH; ++y)
        for (int x = 0; x < kPngW; ++x) {
          const int bit = x * bits;
          const int byte = s.rows[y * row_bytes + bit / 8];
          const int index = (byte >> (8 - bits - bit % 8)) & (entries - 1);
          expect_pixel(img, x, y, s.palette[index * 3], s.palette[index * 3 + 1], s.palette[index * 3 + 2]);
        }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Interlace, PngBothInterlaces, testing::Bool(),
                         [](const testing::TestParamInfo<bool>& i) { return i.param ? "Adam7" : "NotInterlaced"; });

std::filesystem::path temp_path(const std::string& name) {
  const auto dir = std::filesystem::path(testing::TempDir()) / "navee_image_png_test";
  std::filesystem::create_directories(dir);
  return dir / name;
}

TEST(WritePng, RoundTripIsExactAndLeavesNoTemporaryFile) {
  ImageRGB8 img(37, 23);
  img.pixels = pattern(img.pixels.size(), 40);
  const auto path = temp_path("roundtrip.png");
  std::filesystem::remove(path);
  navee::write_png(path, img);
  const ImageRGB8 back = navee::decode_image_file(path);
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 23);
  EXPECT_EQ(back.pixels, img.pixels);

  // Overwriting replaces the file whole.
  ImageRGB8 other(5, 4);
  other.pixels = pattern(other.pixels.size(), 41);
  navee::write_png(path, other);
  EXPECT_EQ(navee::decode_image_file(path).pixels, other.pixels);
  for (const auto& entry : std::filesystem::directory_iterator(path.parent_path()))
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
}

TEST(WritePng, RefusesInconsistentImagesAndUnwritablePaths) {
  ImageRGB8 bad(4, 4);
  bad.pixels.resize(10);
  EXPECT_THROW(navee::write_png(temp_path("bad.png"), bad), navee::Error);
  EXPECT_THROW(navee::write_png(temp_path("empty.png"), ImageRGB8{}), navee::Error);
  const auto missing_dir = temp_path("no_such_dir") / "x.png";
  try {
    navee::write_png(missing_dir, ImageRGB8(2, 2));
    FAIL() << "expected navee::Error";
  } catch (const navee::Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing_dir.string()), std::string::npos) << e.what();
  }
}

}  // namespace
