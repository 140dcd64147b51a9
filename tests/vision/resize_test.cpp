// PIL-bicubic resize, LLaVA-1.5 preprocessing and CLIP normalisation on small synthetic images whose
// results follow by hand from PIL's formulas (Resample.c) and HF's processors. The golden tiles
// (anyres_tiles_test) check the same resize on real images.

#include "support/shared_data.hpp"

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/image_preprocess.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace navee {
namespace {

ImageRGB8 gray_row(const std::vector<uint8_t>& values) {
  ImageRGB8 img(static_cast<int>(values.size()), 1);
  for (size_t i = 0; i < values.size(); ++i)
    for (int c = 0; c < 3; ++c) img.pixels[i * 3 + static_cast<size_t>(c)] = values[i];
  return img;
}

ImageRGB8 gradient(int w, int h) {
  ImageRGB8 img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = img.at(x, y);
      p[0] = static_cast<uint8_t>((x * 7 + y * 3) % 256);
      p[1] = static_cast<uint8_t>((x * x + y) % 256);
      p[2] = static_cast<uint8_t>((255 - x * 5 + y * y) % 256);
    }
  return img;
}

TEST(PilBicubicResize, SameSizeReturnsTheSamePixels) {
  const ImageRGB8 src = gradient(37, 23);
  const ImageRGB8 out = resize_bicubic_pil(src, 37, 23);
  EXPECT_EQ(out.width, 37);
  EXPECT_EQ(out.height, 23);
  EXPECT_EQ(out.pixels, src.pixels);
}

// Shrinking 4 -> 2 (scale 2): the kernel is widened to support 4; output 0 is centred at 1.0 and reads
// inputs 0..3 with cubic weights at distances 0.25, 0.25, 0.75, 1.25 (after /2): 0.8671875, 0.8671875,
// 0.2265625, -0.0703125, normalised by their sum 1.890625 and fixed to 22 bits: 1923834, 1923834, 502623,
// -155987. (10*1923834 + 100*1923834 + 200*502623 - 255*155987 + 2^21) >> 22 = 65; output 1 mirrors it:
// (10*-155987 + 100*502623 + 200*1923834 + 255*1923834 + 2^21) >> 22 = 220.
TEST(PilBicubicResize, DownscaleMatchesPilFixedPointByHand) {
  const ImageRGB8 out = resize_bicubic_pil(gray_row({10, 100, 200, 255}), 2, 1);
  ASSERT_EQ(out.width, 2);
  ASSERT_EQ(out.height, 1);
  const std::vector<uint8_t> expected{65, 65, 65, 220, 220, 220};
  EXPECT_EQ(out.pixels, expected);
}

// Enlarging 2 -> 4 (scale 0.5, support 2): output 0 is centred at 0.25 and reads inputs 0 and 1 at
// distances 0.25 and 1.25: weights 0.8671875 and -0.0703125, normalised and fixed: 4564390, -370086.
// (100*4564390 - 200*370086 + 2^21) >> 22 = 91; output 1 (centre 0.75): 3325484, 868820 -> 121; the
// other two mirror: 179, 209.
TEST(PilBicubicResize, UpscaleMatchesPilFixedPointByHand) {
  const ImageRGB8 out = resize_bicubic_pil(gray_row({100, 200}), 4, 1);
  const std::vector<uint8_t> expected{91, 91, 91, 121, 121, 121, 179, 179, 179, 209, 209, 209};
  EXPECT_EQ(out.pixels, expected);
}

// Overshoot below 0 is clipped, not wrapped: a dark pixel next to a bright one rings negative.
TEST(PilBicubicResize, ClipsOvershoot) {
  const ImageRGB8 out = resize_bicubic_pil(gray_row({0, 255}), 4, 1);
  // Output 0: (0*4564390 - 255*370086 + 2^21) >> 22 is negative -> 0; output 3 rings above 255 -> 255.
  EXPECT_EQ(out.pixels[0], 0);
  EXPECT_EQ(out.pixels[9], 255);
}

// The vertical pass uses the same coefficients as the horizontal one: a column gives the row's answer.
TEST(PilBicubicResize, VerticalPassMatchesHorizontal) {
  ImageRGB8 column(1, 4);
  const uint8_t v[4] = {10, 100, 200, 255};
  for (int y = 0; y < 4; ++y)
    for (int c = 0; c < 3; ++c) column.at(0, y)[c] = v[y];
  const ImageRGB8 out = resize_bicubic_pil(column, 1, 2);
  ASSERT_EQ(out.height, 2);
  EXPECT_EQ(out.at(0, 0)[0], 65);
  EXPECT_EQ(out.at(0, 1)[2], 220);
}

// Coefficients sum to 1 (within a few units of 2^-22), so a flat image stays flat at every scale.
TEST(PilBicubicResize, FlatImageStaysFlat) {
  ImageRGB8 src(50, 30);
  for (size_t i = 0; i < src.pixels.size(); i += 3) {
    src.pixels[i] = 17;
    src.pixels[i + 1] = 128;
    src.pixels[i + 2] = 250;
  }
  for (const auto& [w, h] : {std::pair{7, 3}, std::pair{336, 336}, std::pair{50, 13}, std::pair{111, 30}}) {
    const ImageRGB8 out = resize_bicubic_pil(src, w, h);
    ASSERT_EQ(out.width, w);
    ASSERT_EQ(out.height, h);
    for (size_t i = 0; i < out.pixels.size(); i += 3) {
      ASSERT_EQ(out.pixels[i], 17) << w << "x" << h;
      ASSERT_EQ(out.pixels[i + 1], 128) << w << "x" << h;
      ASSERT_EQ(out.pixels[i + 2], 250) << w << "x" << h;
    }
  }
}

TEST(PilBicubicResize, RejectsBadSizes) {
  const ImageRGB8 src = gradient(8, 8);
  EXPECT_THROW(resize_bicubic_pil(src, 0, 8), Error);
  EXPECT_THROW(resize_bicubic_pil(src, 8, -1), Error);
  EXPECT_THROW(resize_bicubic_pil(src, 70000, 8), Error);
  EXPECT_THROW(resize_bicubic_pil(src, 60000, 60000), Error);  // 3.6 G pixels: refused, not allocated
  ImageRGB8 broken = src;
  broken.pixels.resize(10);
  EXPECT_THROW(resize_bicubic_pil(broken, 4, 4), Error);
  EXPECT_THROW(resize_bicubic_pil(ImageRGB8{}, 4, 4), Error);
}

TEST(ClipPreprocess, ShortestEdgeSizeTruncatesLikePython) {
  // int(336 * 1280 / 720) = int(597.33) and int(336 * 1000 / 450) = int(746.67).
  EXPECT_EQ(shortest_edge_size(1280, 720, 336).width, 597);
  EXPECT_EQ(shortest_edge_size(1280, 720, 336).height, 336);
  EXPECT_EQ(shortest_edge_size(450, 1000, 336).width, 336);
  EXPECT_EQ(shortest_edge_size(450, 1000, 336).height, 746);
  EXPECT_EQ(shortest_edge_size(500, 500, 336).width, 336);
  EXPECT_EQ(shortest_edge_size(500, 500, 336).height, 336);
}

// 336 x 500 already has the short side 336: no resize, and the crop starts at row (500 - 336) // 2 = 82.
TEST(ClipPreprocess, CenterCropOffsetsFloorHalfTheExcess) {
  const ImageRGB8 src = gradient(336, 500);
  const ImageRGB8 out = preprocess_llava15(src, 336, Llava15Mode::kCenterCrop, ImageNormalization{});
  ASSERT_EQ(out.width, 336);
  ASSERT_EQ(out.height, 336);
  EXPECT_EQ(out.pixels, crop(src, 0, 82, 336, 336).pixels);
  // Odd excess: 337 wide -> left (337 - 336) // 2 = 0.
  const ImageRGB8 wide = gradient(337, 336);
  EXPECT_EQ(clip_resize_and_center_crop(wide, 336, 336).pixels, crop(wide, 0, 0, 336, 336).pixels);
}

TEST(ClipPreprocess, LargeImageIsResizedThenCropped) {
  const ImageRGB8 src = gradient(1280, 720);
  const ImageRGB8 resized = resize_bicubic_pil(src, 597, 336);
  const ImageRGB8 out = clip_resize_and_center_crop(src, 336, 336);
  EXPECT_EQ(out.pixels, crop(resized, (597 - 336) / 2, 0, 336, 336).pixels);
}

TEST(LlavaPadMode, MeanColorTruncatesLikePython) {
  const auto c = mean_fill_color(ImageNormalization{});  // int(0.48145466 * 255) ...
  EXPECT_EQ(c[0], 122);
  EXPECT_EQ(c[1], 116);
  EXPECT_EQ(c[2], 104);
}

TEST(LlavaPadMode, ExpandToSquareCentresWithFloorOffset) {
  const ImageRGB8 src = gradient(5, 2);
  const ImageRGB8 sq = expand_to_square(src, {1, 2, 3});
  ASSERT_EQ(sq.width, 5);
  ASSERT_EQ(sq.height, 5);
  // (5 - 2) // 2 = 1: rows 1 and 2 hold the image, rows 0, 3, 4 the fill.
  for (int x = 0; x < 5; ++x) {
    EXPECT_EQ(sq.at(x, 0)[0], 1);
    EXPECT_EQ(sq.at(x, 0)[2], 3);
    EXPECT_EQ(sq.at(x, 3)[1], 2);
    EXPECT_EQ(sq.at(x, 1)[1], src.at(x, 0)[1]);
    EXPECT_EQ(sq.at(x, 2)[2], src.at(x, 1)[2]);
  }
  const ImageRGB8 tall = expand_to_square(gradient(2, 6), {9, 9, 9});
  ASSERT_EQ(tall.width, 6);
  EXPECT_EQ(tall.at(1, 0)[0], 9);
  EXPECT_EQ(tall.at(2, 0)[0], gradient(2, 6).at(0, 0)[0]);  // (6 - 2) // 2 = 2
  EXPECT_EQ(expand_to_square(gradient(4, 4), {0, 0, 0}).pixels, gradient(4, 4).pixels);
}

// A 336 x 200 image padded to 336 x 336 needs no resize: the image sits at row (336 - 200) // 2 = 68.
TEST(LlavaPadMode, PadsWithTheMeanThenProcesses) {
  const ImageRGB8 src = gradient(336, 200);
  const ImageRGB8 out = preprocess_llava15(src, 336, Llava15Mode::kPadToSquare, ImageNormalization{});
  ASSERT_EQ(out.width, 336);
  ASSERT_EQ(out.height, 336);
  EXPECT_EQ(out.at(10, 0)[0], 122);
  EXPECT_EQ(out.at(10, 67)[1], 116);
  EXPECT_EQ(out.at(10, 335)[2], 104);
  EXPECT_EQ(crop(out, 0, 68, 336, 200).pixels, src.pixels);
  // The two modes differ on non-square images.
  EXPECT_NE(out.pixels, preprocess_llava15(src, 336, Llava15Mode::kCenterCrop, ImageNormalization{}).pixels);
}

TEST(ClipNormalize, ChannelsFirstWithMeanAndStd) {
  ImageRGB8 img(2, 1);
  const uint8_t px[6] = {255, 0, 128, 10, 20, 30};
  std::copy(px, px + 6, img.pixels.begin());
  ImageNormalization norm;
  norm.mean = {0.5f, 0.25f, 0.0f};
  norm.std = {0.5f, 0.25f, 2.0f};
  const std::vector<float> out = normalize_to_chw(img, norm);
  ASSERT_EQ(out.size(), 6u);
  // Layout [c][y][x]: R plane, then G, then B.
  EXPECT_FLOAT_EQ(out[0], (1.0f - 0.5f) / 0.5f);
  EXPECT_FLOAT_EQ(out[1], (10.0f / 255.0f - 0.5f) / 0.5f);
  EXPECT_FLOAT_EQ(out[2], (0.0f - 0.25f) / 0.25f);
  EXPECT_FLOAT_EQ(out[3], (20.0f / 255.0f - 0.25f) / 0.25f);
  EXPECT_FLOAT_EQ(out[4], (128.0f / 255.0f) / 2.0f);
  EXPECT_FLOAT_EQ(out[5], (30.0f / 255.0f) / 2.0f);

  norm.std[1] = 0.0f;
  EXPECT_THROW(normalize_to_chw(img, norm), Error);
  std::vector<float> small(5);
  EXPECT_THROW(normalize_to_chw(img, ImageNormalization{}, small), Error);
}

// The fixture mmproj stores OpenAI CLIP's constants as float32; the pad colour follows from them.
TEST(ClipNormalize, ReadsMeanAndStdFromTheMmproj) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llava16-mmproj-f16.gguf");
  const auto file = gguf::Reader::open(test::shared_path("fixtures/models/tiny-llava16-mmproj-f16.gguf"));
  const ImageNormalization norm = image_normalization_from_gguf(*file);
  const ImageNormalization openai;
  for (size_t c = 0; c < 3; ++c) {
    EXPECT_FLOAT_EQ(norm.mean[c], openai.mean[c]);
    EXPECT_FLOAT_EQ(norm.std[c], openai.std[c]);
  }
  const auto fill = mean_fill_color(norm);
  EXPECT_EQ(fill[0], 122);
  EXPECT_EQ(fill[1], 116);
  EXPECT_EQ(fill[2], 104);
}

TEST(ImageOps, CropAndPasteCheckBounds) {
  const ImageRGB8 src = gradient(10, 10);
  EXPECT_THROW(crop(src, 5, 5, 6, 1), Error);
  EXPECT_THROW(crop(src, -1, 0, 2, 2), Error);
  EXPECT_EQ(crop(src, 3, 4, 1, 1).pixels[0], src.at(3, 4)[0]);
  // Pasting partly outside keeps the overlapping part only.
  const ImageRGB8 canvas = paste_on_canvas(src, 4, 4, -8, 2, {7, 7, 7});
  EXPECT_EQ(canvas.at(0, 0)[0], 7);
  EXPECT_EQ(canvas.at(1, 2)[0], src.at(9, 0)[0]);
  EXPECT_EQ(canvas.at(2, 2)[0], 7);
}

}  // namespace
}  // namespace navee
