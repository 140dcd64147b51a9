// The CLIP encoder + LLaVA projector against golden/clip and golden/anyres (per-tile embeddings), with the
// tolerance of golden/README.md (max abs <= 0.02, cosine >= 0.99999 per row).
#include <navee/core/thread_pool.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>
#include <navee/model/clip_model.hpp>

#include "support/compare.hpp"
#include "support/shared_data.hpp"

#include <png.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

namespace navee {
namespace {

// Decodes an RGB PNG with libpng and normalises it as the reference processor does:
// planar [3][H][W] of (x / 255 - mean) / std with the mmproj's mean and std.
std::vector<float> normalised_tile(const std::filesystem::path& png, const ClipHparams& hp) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&image, png.c_str()) == 0) {
    ADD_FAILURE() << png << ": " << image.message;
    return {};
  }
  image.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> rgb(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr) == 0) {
    ADD_FAILURE() << png << ": " << image.message;
    return {};
  }
  EXPECT_EQ(image.width, static_cast<uint32_t>(hp.image_size)) << png;
  EXPECT_EQ(image.height, static_cast<uint32_t>(hp.image_size)) << png;
  const size_t plane = static_cast<size_t>(image.width) * image.height;
  std::vector<float> out(3 * plane);
  for (size_t i = 0; i < plane; ++i)
    for (size_t c = 0; c < 3; ++c)
      out[c * plane + i] = (static_cast<float>(rgb[i * 3 + c]) / 255.0f - hp.image_mean[c]) / hp.image_std[c];
  return out;
}

std::filesystem::path model_path(const std::string& name) { return test::shared_path("fixtures/models/" + name); }

test::Comparison check_tile(const std::string& mmproj, const std::string& golden, ThreadPool& pool,
                            GemmPrecision precision = GemmPrecision::Exact,
                            test::Tolerance tol = test::Tolerance{0.02, 0.99999, 0.0}) {
  const auto model = ClipVisionModel::load(model_path(mmproj), precision);
  const auto pixels = normalised_tile(test::shared_path("fixtures/images/tile336.png"), model->hparams());
  const auto got = model->encode(pixels, 1, pool);
  const auto want = test::read_f32_file(test::shared_path(golden));
  const auto c = test::expect_close(got, want, model->n_image_tokens(), tol, golden);
  std::printf("[ measured ] %s vs %s: %s (1 - cosine = %.3g)\n", mmproj.c_str(), golden.c_str(),
              test::describe(c).c_str(), 1.0 - c.min_cosine);
  return c;
}

TEST(ClipGolden, Llava15TileWithFeatureLayer) {
  NAVEE_REQUIRE_SHARED("golden/clip/llava15-tile336/image_embd.f32");
  ThreadPool pool(2);
  check_tile("tiny-llava15-mmproj-f16.gguf", "golden/clip/llava15-tile336/image_embd.f32", pool);
}

// GemmPrecision::Bf16 (bf16 products where the CPU has AVX-512 BF16) gives up golden/README's tolerance
// for speed: measured on this fixture max abs 0.0216, cosine 0.99997 (2026-12-24, Zen 5), ten times the
// exact path's error. The bound here is what the mode promises (docs/numerics.md); elsewhere it is Exact.
TEST(ClipGolden, Bf16PrecisionStaysWithinBf16RoundingOfTheGolden) {
  NAVEE_REQUIRE_SHARED("golden/clip/llava15-tile336/image_embd.f32");
  ThreadPool pool(2);
  const bool pairs = gemm_runs_bf16(DType::F16, GemmPrecision::Bf16);
  const auto tol = pairs ? test::Tolerance{0.05, 0.9999, 0.0} : test::Tolerance{0.02, 0.99999, 0.0};
  const auto c = check_tile("tiny-llava15-mmproj-f16.gguf", "golden/clip/llava15-tile336/image_embd.f32", pool,
                            GemmPrecision::Bf16, tol);
  const auto exact = check_tile("tiny-llava15-mmproj-f16.gguf", "golden/clip/llava15-tile336/image_embd.f32", pool);
  if (pairs)
    EXPECT_GT(c.max_abs, exact.max_abs) << "bf16 products ran as exactly as f16 ones: not in bf16";
  else
    EXPECT_EQ(c.max_abs, exact.max_abs) << "no AVX-512 BF16 here: Bf16 must run the exact path";
}

TEST(ClipGolden, Llava15TileWithoutFeatureLayerRunsEveryStoredBlock) {
  NAVEE_REQUIRE_SHARED("golden/clip/llava15-nofl-tile336/image_embd.f32");
  ThreadPool pool(2);
  check_tile("tiny-llava15-mmproj-nofl-f16.gguf", "golden/clip/llava15-nofl-tile336/image_embd.f32", pool);
}

TEST(ClipGolden, FeatureLayerAndNoflFilesAgree) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llava15-mmproj-nofl-f16.gguf");
  ThreadPool pool(2);
  const auto fl = ClipVisionModel::load(model_path("tiny-llava15-mmproj-f16.gguf"));
  const auto nofl = ClipVisionModel::load(model_path("tiny-llava15-mmproj-nofl-f16.gguf"));
  EXPECT_EQ(fl->hparams().feature_layers, std::vector<int>{3});
  EXPECT_EQ(nofl->hparams().feature_layers, std::vector<int>{3});
  const auto pixels = normalised_tile(test::shared_path("fixtures/images/tile336.png"), fl->hparams());
  const auto a = fl->encode(pixels, 1, pool);
  const auto b = nofl->encode(pixels, 1, pool);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a, b);
}

// llama.cpp's issue 25817: running one block short (feature layer 2 of the 3 stored blocks) is far outside
// the tolerance, so the golden checks above do tell the right depth from the wrong one.
TEST(ClipGolden, OneBlockShortIsDetected) {
  NAVEE_REQUIRE_SHARED("golden/clip/llava15-nofl-tile336/image_embd.f32");
  const auto src = gguf::Reader::open(model_path("tiny-llava15-mmproj-nofl-f16.gguf"));
  gguf::Writer w;
  for (const auto& [key, value] : src->metadata()) w.set(key, value);
  w.set("clip.vision.feature_layer", gguf::Value{gguf::Array{gguf::ValueType::INT32, {gguf::Value{int32_t{2}}}}});
  for (const auto& t : src->tensors()) w.add_tensor(t.name, t.ne, t.type, src->tensor_data(t));
  const std::vector<std::byte> bytes = w.to_bytes();
  const auto model = ClipVisionModel::from_reader(gguf::Reader::from_bytes(bytes, "short.gguf"));
  ThreadPool pool(2);
  const auto pixels = normalised_tile(test::shared_path("fixtures/images/tile336.png"), model->hparams());
  const auto got = model->encode(pixels, 1, pool);
  const auto want = test::read_f32_file(test::shared_path("golden/clip/llava15-nofl-tile336/image_embd.f32"));
  const auto c = test::compare_rows(got, want, model->n_image_tokens());
  EXPECT_GT(c.max_abs, 0.02) << test::describe(c);
}

// Every tile of every anyres image through the LLaVA-1.6 mmproj, all tiles of an image in one batched call.
TEST(ClipGolden, AnyresTilesBatched) {
  NAVEE_REQUIRE_SHARED("golden/anyres/square672/tile_0.png");
  ThreadPool pool(2);
  const auto model = ClipVisionModel::load(model_path("tiny-llava16-mmproj-f16.gguf"));
  ASSERT_TRUE(model->image_newline().has_value());
  EXPECT_EQ(model->image_newline()->size(), 128u);
  const int64_t per_tile = model->n_image_tokens() * model->n_output_embd();
  for (const char* image : {"square672", "road1280x720", "portrait450x1000", "tile336"}) {
    const auto dir = test::shared_path(std::string("golden/anyres/") + image);
    std::vector<float> pixels;
    int64_t n_tiles = 0;
    while (std::filesystem::exists(dir / ("tile_" + std::to_string(n_tiles) + ".png"))) {
      const auto tile = normalised_tile(dir / ("tile_" + std::to_string(n_tiles) + ".png"), model->hparams());
      pixels.insert(pixels.end(), tile.begin(), tile.end());
      ++n_tiles;
    }
    ASSERT_GT(n_tiles, 0) << dir;
    const auto got = model->encode(pixels, n_tiles, pool);
    for (int64_t t = 0; t < n_tiles; ++t) {
      const std::string name = std::string(image) + "/tile_" + std::to_string(t) + "_embd.f32";
      const auto want = test::read_f32_file(dir / ("tile_" + std::to_string(t) + "_embd.f32"));
      const std::span<const float> ours(got.data() + t * per_tile, static_cast<size_t>(per_tile));
      const auto c = test::expect_close(ours, want, model->n_image_tokens(), test::Tolerance{0.02, 0.99999, 0.0}, name);
      std::printf("[ measured ] anyres %s: %s (1 - cosine = %.3g)\n", name.c_str(), test::describe(c).c_str(),
                  1.0 - c.min_cosine);
    }
  }
}

// A batch of tiles gives each tile what it gets alone, whatever the thread count. Not bit for bit: the
// matrix products block tokens differently at other row offsets (summation order, ~1e-7), and rounding
// activations to f16 for the F16 weights turns a few of those into one f16 step (~1e-3).
TEST(ClipGolden, BatchEqualsSingleTiles) {
  NAVEE_REQUIRE_SHARED("golden/anyres/square672/tile_1.png");
  const auto model = ClipVisionModel::load(model_path("tiny-llava16-mmproj-nofl-f16.gguf"));
  const auto dir = test::shared_path("golden/anyres/square672");
  auto a = normalised_tile(dir / "tile_1.png", model->hparams());
  const auto b = normalised_tile(dir / "tile_2.png", model->hparams());
  ThreadPool one(1), two(2);
  const auto single_a = model->encode(a, 1, one);
  const auto single_b = model->encode(b, 1, one);
  a.insert(a.end(), b.begin(), b.end());
  const auto both = model->encode(a, 2, two);
  ASSERT_EQ(both.size(), single_a.size() * 2);
  const auto n = static_cast<std::ptrdiff_t>(single_a.size());
  const auto rows = model->n_image_tokens();
  const auto ca = test::compare_rows(std::span<const float>(both.data(), single_a.size()), single_a, rows);
  const auto cb = test::compare_rows(std::span<const float>(both.data() + n, single_b.size()), single_b, rows);
  EXPECT_LE(ca.max_abs, 5e-3) << test::describe(ca);
  EXPECT_LE(cb.max_abs, 5e-3) << test::describe(cb);
  EXPECT_GE(cb.min_cosine, 0.999999) << test::describe(cb);
  // And the two tiles really differ (the check above could not pass on a batch that repeats one tile).
  EXPECT_GT(test::compare_rows(single_a, single_b, rows).max_abs, 1e-3);
}

}  // namespace
}  // namespace navee
