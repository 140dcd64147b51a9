// The shared fixture images decode to their known sizes, and their pixels agree with the golden tiles,
// which were made from PIL's decode of the same files.

#include <navee/io/image_decode.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/shared_data.hpp"

namespace {

using navee::ImageRGB8;
using navee::decode_image_file;
using navee::test::shared_path;

struct Fixture {
  const char* file;
  int width;
  int height;
};

TEST(ImageFixtures, DecodeToTheirKnownSizes) {
  NAVEE_REQUIRE_SHARED("fixtures/images");
  for (const Fixture& f : {Fixture{"tile336.png", 336, 336}, Fixture{"square672.png", 672, 672},
                           Fixture{"road1280x720.png", 1280, 720}, Fixture{"portrait450x1000.jpg", 450, 1000}}) {
    const ImageRGB8 img = decode_image_file(shared_path(std::string("fixtures/images/") + f.file));
    EXPECT_EQ(img.width, f.width) << f.file;
    EXPECT_EQ(img.height, f.height) << f.file;
    EXPECT_EQ(img.pixels.size(), static_cast<size_t>(f.width) * static_cast<size_t>(f.height) * 3) << f.file;
  }
}

// Area-average resample to out_w x out_h (exact fractional coverage of each source pixel). Not PIL's
// bicubic, but a correct decode lands within a level or two of PIL's bicubic tile on average, while a
// wrong one (swapped channels, wrong colour transform, wrong upsampling offsets) lands far away.
std::vector<double> area_resample(const ImageRGB8& img, int out_w, int out_h) {
  std::vector<double> out(static_cast<size_t>(out_w) * static_cast<size_t>(out_h) * 3, 0.0);
  const double sx = static_cast<double>(img.width) / out_w;
  const double sy = static_cast<double>(img.height) / out_h;
  for (int oy = 0; oy < out_h; ++oy) {
    const double y0 = oy * sy;
    const double y1 = y0 + sy;
    for (int ox = 0; ox < out_w; ++ox) {
      const double x0 = ox * sx;
      const double x1 = x0 + sx;
      double acc[3] = {0, 0, 0};
      for (int y = static_cast<int>(y0); y < img.height && y < y1; ++y) {
        const double wy = std::min<double>(y + 1, y1) - std::max<double>(y, y0);
        for (int x = static_cast<int>(x0); x < img.width && x < x1; ++x) {
          const double w = wy * (std::min<double>(x + 1, x1) - std::max<double>(x, x0));
          for (int c = 0; c < 3; ++c) acc[c] += w * img.at(x, y)[c];
        }
      }
      for (int c = 0; c < 3; ++c) out[(static_cast<size_t>(oy) * out_w + ox) * 3 + c] = acc[c] / (sx * sy);
    }
  }
  return out;
}

double mean_abs_diff_to_base_tile(const std::string& image, const std::string& golden) {
  const ImageRGB8 decoded = decode_image_file(shared_path(image));
  const ImageRGB8 tile = decode_image_file(shared_path(golden));
  EXPECT_EQ(tile.width, 336);
  EXPECT_EQ(tile.height, 336);
  const std::vector<double> ours = area_resample(decoded, 336, 336);
  double sum = 0;
  for (size_t i = 0; i < ours.size(); ++i) sum += std::abs(ours[i] - tile.pixels[i]);
  return sum / static_cast<double>(ours.size());
}

TEST(ImageFixtures, DecodedPixelsAgreeWithTheGoldenBaseTiles) {
  NAVEE_REQUIRE_SHARED("golden/anyres/portrait450x1000/tile_0.png");
  NAVEE_REQUIRE_SHARED("fixtures/images/portrait450x1000.jpg");
  // A PNG decode is lossless, so its distance is what the resampling difference alone costs; the JPEG's
  // decode must do as well.
  const double png =
      mean_abs_diff_to_base_tile("fixtures/images/road1280x720.png", "golden/anyres/road1280x720/tile_0.png");
  const double jpeg =
      mean_abs_diff_to_base_tile("fixtures/images/portrait450x1000.jpg", "golden/anyres/portrait450x1000/tile_0.png");
  std::printf("mean |area - PIL bicubic|: road png %.3f, portrait jpeg %.3f\n", png, jpeg);
  // Measured: 0.16 (PNG) and 0.19 (JPEG). Swapped channels or a BGR/YCbCr mix-up give tens of levels.
  EXPECT_LT(png, 0.5);
  EXPECT_LT(jpeg, 0.5);
}

}  // namespace
