// DeepSeek-VL2's vision side on the mmproj navee convert writes from the fixture folders, against
// ../shared/golden/deepseek_vl2 (a float64 numpy port of the reference) within golden/README's tolerances
// (0.02 of the scale, cosine >= 0.99999): the SigLIP tower's features on the golden tiles, and the laid-out
// image rows (tiling + tower + 2x2-unfold projector + image_newline / view_seperator) from the fixture
// images themselves, for both checkpoints. The golden image rows carry a generator defect in the
// projector's activation, pinned down below; the rows are checked against the reference projector on the
// golden tower features instead.

#include "support/compare.hpp"
#include "support/dsvl2_converted.hpp"
#include "support/shared_data.hpp"

#include <navee/core/quant.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/dsvl2_image.hpp>
#include <navee/model/image_preprocess.hpp>
#include <navee/model/llava_image.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace navee {
namespace {

using test::read_f32_file;
using test::shared_path;

class Dsvl2VisionGolden : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    NAVEE_REQUIRE_SHARED("golden/deepseek_vl2/images/" + GetParam() + "/vision_features.f32");
    NAVEE_REQUIRE_SHARED("fixtures/models/deepseek-vl2/tiny-dsvl2-mla/model.safetensors");
  }
};

TEST_P(Dsvl2VisionGolden, TowerFeaturesOnTheGoldenTiles) {
  const std::string dir = "golden/deepseek_vl2/images/" + GetParam();
  // The vision.* tensors of both fixture folders are identical (golden/README), as are their features.
  const auto clip = ClipVisionModel::load(test::dsvl2_converted("tiny-dsvl2-mha").mmproj);
  EXPECT_EQ(clip->n_image_tokens(), 196);
  const auto want = read_f32_file(shared_path(dir + "/vision_features.f32"));
  const int64_t per_tile = clip->hparams().n_patches() * clip->hparams().n_embd;
  ASSERT_EQ(clip->hparams().n_patches(), 729);
  const auto n_tiles = static_cast<int64_t>(want.size()) / per_tile;
  const ImageNormalization norm{clip->hparams().image_mean, clip->hparams().image_std};
  std::vector<float> pixels;
  for (int64_t k = 0; k < n_tiles; ++k) {
    const auto tile = decode_image_file(shared_path(dir + "/tile_" + std::to_string(k) + ".png"));
    const auto chw = normalize_to_chw(tile, norm);
    pixels.insert(pixels.end(), chw.begin(), chw.end());
  }
  ThreadPool pool(2);
  const auto got = clip->tower_features(pixels, n_tiles, pool);
  const auto c = test::expect_close_to_scale(got, want, n_tiles * 729, GetParam() + " vision features");
  std::printf("[ info ] %s vision features: %s\n", GetParam().c_str(), test::describe(c).c_str());
}

// The reference's MlpProjector ("downsample_mlp_gelu") written out plainly from the mmproj's tensors, with
// the activation as a parameter, then navee's 2D layout: per tile the 27 x 27 features zero-padded to
// 28 x 28, F.unfold 2 x 2 (feature c*4 + ki*2 + kj), Linear, activation, Linear.
std::vector<float> reference_rows(const gguf::Reader& mmproj, std::span<const float> features, const Dsvl2Canvas& canvas,
                                  double (*activation)(double)) {
  const auto tensor = [&](const std::string& name) {
    const gguf::TensorInfo& t = mmproj.require_tensor(name);
    std::vector<float> v(static_cast<size_t>(t.n_elements()));
    dequantize_row(t.type, mmproj.tensor_data(t).data(), v.data(), t.n_elements());
    return v;
  };
  const auto w0 = tensor("mm.0.weight"), b0 = tensor("mm.0.bias"), w2 = tensor("mm.2.weight"), b2 = tensor("mm.2.bias");
  const int64_t hidden = static_cast<int64_t>(b0.size()), out = static_cast<int64_t>(b2.size());
  const int64_t in = static_cast<int64_t>(w0.size()) / hidden, width = in / 4, grid = 27, side = 14;
  const int64_t n_tiles = static_cast<int64_t>(features.size()) / (grid * grid * width);
  std::vector<float> rows;
  std::vector<double> u(static_cast<size_t>(in)), h(static_cast<size_t>(hidden));
  for (int64_t t = 0; t < n_tiles; ++t)
    for (int64_t bi = 0; bi < side; ++bi)
      for (int64_t bj = 0; bj < side; ++bj) {
        std::fill(u.begin(), u.end(), 0.0);
        for (int64_t ki = 0; ki < 2; ++ki)
          for (int64_t kj = 0; kj < 2; ++kj) {
            const int64_t r = 2 * bi + ki, c = 2 * bj + kj;
            if (r >= grid || c >= grid) continue;  // the zero padding
            for (int64_t ch = 0; ch < width; ++ch)
              u[static_cast<size_t>(ch * 4 + ki * 2 + kj)] = features[static_cast<size_t>(((t * grid + r) * grid + c) * width + ch)];
          }
        for (int64_t o = 0; o < hidden; ++o) {
          double acc = b0[static_cast<size_t>(o)];
          for (int64_t i = 0; i < in; ++i) acc += static_cast<double>(w0[static_cast<size_t>(o * in + i)]) * u[static_cast<size_t>(i)];
          h[static_cast<size_t>(o)] = activation(acc);
        }
        for (int64_t o = 0; o < out; ++o) {
          double acc = b2[static_cast<size_t>(o)];
          for (int64_t i = 0; i < hidden; ++i) acc += static_cast<double>(w2[static_cast<size_t>(o * hidden + i)]) * h[static_cast<size_t>(i)];
          rows.push_back(static_cast<float>(acc));
        }
      }
  return dsvl2_layout(rows, canvas, static_cast<int>(side), tensor("v.image_newline"), tensor("v.view_seperator"), out);
}

// nn.GELU(): the exact GELU, x * Phi(x).
double gelu_exact(double x) { return 0.5 * x * (1.0 + std::erf(x / std::sqrt(2.0))); }
// What the golden generator evaluated instead (x * Phi(sqrt(2) x)): see GoldenRowsUseErfOfXInTheProjector.
double gelu_golden_generator(double x) { return 0.5 * x * (1.0 + std::erf(x)); }

struct ImageCase {
  nlohmann::json meta;
  Dsvl2Canvas canvas;
};

ImageCase image_case(const std::string& name) {
  std::ifstream in(shared_path("golden/deepseek_vl2/images/" + name + "/meta.json"));
  ImageCase c{nlohmann::json::parse(in), {}};
  c.canvas = {c.meta.at("best_resolution_wh")[0].get<int>(), c.meta.at("best_resolution_wh")[1].get<int>(),
              c.meta.at("tiles_wh")[0].get<int>(), c.meta.at("tiles_wh")[1].get<int>()};
  return c;
}

// ../shared/golden/deepseek_vl2's image_rows.f32 (and so the image prompts' logits and hidden states) were
// generated with 0.5 x (1 + erf(x)) in the projector where the reference's nn.GELU() is
// 0.5 x (1 + erf(x / sqrt 2)): the projector with that activation reproduces them to float32 precision,
// the real GELU misses them by ~7% of their scale. navee follows the reference code (the real checkpoints
// are trained with it). This test fails once the golden data is regenerated with the real GELU; then
// DISABLED_ImagePromptsWithNaveesOwnImageRows (dsvl2_roundtrip_test.cpp) can be enabled and these
// reference-projector checks compared with the golden rows directly.
TEST_P(Dsvl2VisionGolden, GoldenRowsUseErfOfXInTheProjector) {
  const auto c = image_case(GetParam());
  const auto features = read_f32_file(shared_path("golden/deepseek_vl2/images/" + GetParam() + "/vision_features.f32"));
  for (const std::string ckpt : {"tiny-dsvl2-mha", "tiny-dsvl2-mla"}) {
    const auto mmproj = gguf::Reader::open(test::dsvl2_converted(ckpt, DType::F32, DType::F32).mmproj);
    const auto want = read_f32_file(shared_path("golden/deepseek_vl2/" + ckpt + "/" + GetParam() + "/image_rows.f32"));
    const auto n = static_cast<int64_t>(c.meta.at("n_image_tokens").get<int64_t>());
    const auto as_generated = reference_rows(*mmproj, features, c.canvas, gelu_golden_generator);
    const auto g = test::expect_close_to_scale(as_generated, want, n, ckpt + " rows with erf(x)", 1e-5);
    const auto exact = test::compare_rows(reference_rows(*mmproj, features, c.canvas, gelu_exact), want, n);
    EXPECT_GT(exact.max_abs, 0.05) << ckpt << ": the golden rows now follow the real GELU (" << test::describe(exact)
                                   << "): enable the image-row checks against them";
    std::printf("[ info ] %s %s golden rows: with erf(x) %s; with the real GELU %s\n", ckpt.c_str(),
                GetParam().c_str(), test::describe(g).c_str(), test::describe(exact).c_str());
  }
}

// navee's rows from the fixture image (tiling, tower, projector, layout) against the reference projector
// with the real GELU on the golden tower features, within golden/README's tolerances.
TEST_P(Dsvl2VisionGolden, ImageRowsFromTheImageForBothCheckpoints) {
  const auto c = image_case(GetParam());
  const std::string file = "fixtures/images/" + c.meta.at("image").get<std::string>();
  NAVEE_REQUIRE_SHARED(file);
  const auto image = decode_image_file(shared_path(file));
  const auto features = read_f32_file(shared_path("golden/deepseek_vl2/images/" + GetParam() + "/vision_features.f32"));
  for (const std::string ckpt : {"tiny-dsvl2-mha", "tiny-dsvl2-mla"}) {
    const auto& files = test::dsvl2_converted(ckpt, DType::F32, DType::F32);
    const auto clip = ClipVisionModel::load(files.mmproj);
    ThreadPool pool(2);
    const ImageEmbedding e = embed_image(*clip, image, {}, pool);
    EXPECT_EQ(e.n_rows, c.meta.at("n_image_tokens").get<int64_t>());
    EXPECT_EQ(e.n_tiles, c.meta.at("n_tiles").get<int>());
    const auto want = reference_rows(*gguf::Reader::open(files.mmproj), features, c.canvas, gelu_exact);
    const auto cmp = test::expect_close_to_scale(e.rows, want, e.n_rows, ckpt + " " + GetParam() + " image rows");
    std::printf("[ info ] %s %s image rows: %s\n", ckpt.c_str(), GetParam().c_str(), test::describe(cmp).c_str());
  }
}

INSTANTIATE_TEST_SUITE_P(Images, Dsvl2VisionGolden, ::testing::Values("tile336", "portrait450x1000", "road1280x720"));

}  // namespace
}  // namespace navee
