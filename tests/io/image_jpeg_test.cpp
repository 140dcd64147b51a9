// JPEG layouts (baseline, progressive, grayscale, CMYK, YCCK) made with libjpeg-turbo and decoded to RGB8.

#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "image_encoders.hpp"

namespace {

using navee::ImageRGB8;
using navee::decode_image_bytes;
using navee::test::encode_jpeg;
using navee::test::JpegSpec;

constexpr int kJpegW = 48;
constexpr int kJpegH = 32;

// Smooth gradients (what JPEG keeps well) with a different direction per channel.
std::vector<uint8_t> gradient(int components) {
  std::vector<uint8_t> v(static_cast<size_t>(kJpegW * kJpegH * components));
  for (int y = 0; y < kJpegH; ++y)
    for (int x = 0; x < kJpegW; ++x)
      for (int c = 0; c < components; ++c)
        v[static_cast<size_t>((y * kJpegW + x) * components + c)] =
            static_cast<uint8_t>(c == 0 ? 40 + x * 3 : c == 1 ? 30 + y * 5 : c == 2 ? 200 - x * 2 - y : 20 + x + y);
  return v;
}

int max_abs_diff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  int worst = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

TEST(JpegDecode, BaselineRgbComesBackInRgbOrder) {
  JpegSpec s{kJpegW, kJpegH, 3, false, false, true, 100, gradient(3), {}};
  const ImageRGB8 img = decode_image_bytes(encode_jpeg(s), "gradient.jpg");
  ASSERT_EQ(img.width, kJpegW);
  ASSERT_EQ(img.height, kJpegH);
  // Quality 100 at 4:4:4 loses only rounding in the colour transform and DCT.
  EXPECT_LE(max_abs_diff(img.pixels, s.pixels), 3);
}

TEST(JpegDecode, ChromaSubsampledFileDecodesCloseToTheSource) {
  JpegSpec s{kJpegW, kJpegH, 3, false, false, false, 95, gradient(3), {}};
  const ImageRGB8 img = decode_image_bytes(encode_jpeg(s), "gradient420.jpg");
  ASSERT_EQ(img.pixels.size(), s.pixels.size());
  EXPECT_LE(max_abs_diff(img.pixels, s.pixels), 12);
}

TEST(JpegDecode, ProgressiveGivesExactlyTheBaselinePixels) {
  // Progressive scans carry the same quantized coefficients as the baseline scan, so with the same
  // DCT and upsampling the decoded pixels must be identical, not merely close.
  JpegSpec s{kJpegW, kJpegH, 3, false, false, false, 85, gradient(3), {}};
  const ImageRGB8 baseline = decode_image_bytes(encode_jpeg(s), "baseline.jpg");
  s.progressive = true;
  const auto progressive_bytes = encode_jpeg(s);
  const ImageRGB8 progressive = decode_image_bytes(progressive_bytes, "progressive.jpg");
  EXPECT_EQ(progressive.pixels, baseline.pixels);
}

TEST(JpegDecode, GrayscaleBecomesEqualChannels) {
  JpegSpec s{kJpegW, kJpegH, 1, false, false, false, 100, gradient(1), {}};
  const ImageRGB8 img = decode_image_bytes(encode_jpeg(s), "gray.jpg");
  ASSERT_EQ(img.pixels.size(), s.pixels.size() * 3);
  int worst = 0;
  for (size_t i = 0; i < s.pixels.size(); ++i) {
    EXPECT_EQ(img.pixels[3 * i], img.pixels[3 * i + 1]);
    EXPECT_EQ(img.pixels[3 * i], img.pixels[3 * i + 2]);
    worst = std::max(worst, std::abs(img.pixels[3 * i] - s.pixels[i]));
  }
  EXPECT_LE(worst, 2);
}

// PIL's CMYK -> RGB on Adobe-inverted samples s: R = s_K - s_K * (255 - s_C) / 255 (rounded).
std::vector<uint8_t> expected_rgb_from_inverted_cmyk(const std::vector<uint8_t>& cmyk) {
  std::vector<uint8_t> rgb;
  for (size_t i = 0; i < cmyk.size(); i += 4)
    for (int c = 0; c < 3; ++c)
      rgb.push_back(static_cast<uint8_t>(cmyk[i + 3] - (cmyk[i + 3] * (255 - cmyk[i + c]) + 127) / 255));
  return rgb;
}

TEST(JpegDecode, CmykAndYcckAreConvertedAsPilDoes) {
  for (const bool ycck : {false, true}) {
    JpegSpec s{kJpegW, kJpegH, 4, ycck, false, true, 100, gradient(4), {}};
    const ImageRGB8 img = decode_image_bytes(encode_jpeg(s), ycck ? "ycck.jpg" : "cmyk.jpg");
    ASSERT_EQ(img.width, kJpegW);
    EXPECT_LE(max_abs_diff(img.pixels, expected_rgb_from_inverted_cmyk(s.pixels)), 3) << (ycck ? "YCCK" : "CMYK");
  }
}

TEST(JpegDecode, OddSizesAreDecodedWhole) {
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{17, 3}, std::pair{3, 29}}) {
    JpegSpec s{w, h, 3, false, false, false, 90, std::vector<uint8_t>(static_cast<size_t>(w * h * 3), 77), {}};
    const ImageRGB8 img = decode_image_bytes(encode_jpeg(s), "odd.jpg");
    EXPECT_EQ(img.width, w);
    EXPECT_EQ(img.height, h);
    EXPECT_LE(max_abs_diff(img.pixels, s.pixels), 2);
  }
}

TEST(JpegDecode, ExifOrientationIsNotApplied) {
  // PIL keeps the stored pixel order unless ImageOps.exif_transpose is called; so do we. An Exif block with
  // Orientation = 6 ("rotate 90 CW to display") must leave a 48x32 image 48x32 with the same pixels.
  const std::vector<uint8_t> exif = {'E', 'x', 'i', 'f', 0, 0,                       // Exif header
                                     'M', 'M', 0, 42, 0, 0, 0, 8,                    // TIFF, big-endian, IFD at 8
                                     0, 1,                                           // one entry
                                     0x01, 0x12, 0, 3, 0, 0, 0, 1, 0, 6, 0, 0,       // Orientation SHORT 1 = 6
                                     0, 0, 0, 0};                                    // no next IFD
  JpegSpec plain{kJpegW, kJpegH, 3, false, false, true, 95, gradient(3), {}};
  JpegSpec rotated = plain;
  rotated.app1 = exif;
  const ImageRGB8 a = decode_image_bytes(encode_jpeg(plain), "plain.jpg");
  const ImageRGB8 b = decode_image_bytes(encode_jpeg(rotated), "exif6.jpg");
  EXPECT_EQ(b.width, kJpegW);
  EXPECT_EQ(b.height, kJpegH);
  EXPECT_EQ(b.pixels, a.pixels);
}

}  // namespace
