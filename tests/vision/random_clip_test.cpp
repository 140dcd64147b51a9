// Generated mmproj files load through the same validating loader as downloaded ones and encode tiles.

#include "support/temp_dir.hpp"

#include <navee/core/error.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/llava_image.hpp>
#include <navee/model/random_clip.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace navee {
namespace {

TEST(RandomClip, TinyPresetLoadsAndEncodesAFrame) {
  test::TempDir dir;
  write_random_clip(dir / "mmproj.gguf", random_clip_preset("tiny"));
  const auto clip = ClipVisionModel::load(dir / "mmproj.gguf");
  EXPECT_EQ(clip->n_output_embd(), 128);
  EXPECT_EQ(clip->hparams().n_layer, 3);
  EXPECT_TRUE(is_anyres(*clip));
  ASSERT_TRUE(clip->image_newline().has_value());

  // A 1280x720 frame: the reference model's 1948 rows (base tile + unpadded 2x2 grid with newlines).
  ImageRGB8 image(1280, 720);
  for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = static_cast<uint8_t>(i * 7 % 251);
  ThreadPool pool(2);
  const ImageEmbedding e = embed_image(*clip, image, {}, pool);
  EXPECT_EQ(e.n_rows, 1948);
  EXPECT_EQ(e.n_tiles, 5);
  for (float v : e.rows) ASSERT_TRUE(std::isfinite(v));
}

TEST(RandomClip, UnknownPresetIsRefused) { EXPECT_THROW(random_clip_preset("vit-h"), Error); }

}  // namespace
}  // namespace navee
