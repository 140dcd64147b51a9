// LLaVA-1.6 anyres geometry: pinpoints as the fixture mmproj stores them, best resolution, resize for
// patching, padding, grid and unpadding, against golden/anyres/*/meta.json and hand-computed HF cases.

#include "support/shared_data.hpp"

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/anyres.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <string>
#include <vector>

namespace navee {
namespace {

// HF LlavaNextImageProcessor's default list, (height, width) pairs, in its order.
const std::vector<HeightWidth> kHfDefault{{336, 672}, {672, 336}, {672, 672}, {1008, 336}, {336, 1008}};

TEST(AnyresGeometry, FixturePinpointsAreHeightWidthPairs) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llava16-mmproj-f16.gguf");
  const auto file = gguf::Reader::open(test::shared_path("fixtures/models/tiny-llava16-mmproj-f16.gguf"));
  EXPECT_EQ(grid_pinpoints_from_gguf(*file, 336), kHfDefault);
}

TEST(AnyresGeometry, Llava15FileHasNoPinpoints) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llava15-mmproj-f16.gguf");
  const auto file = gguf::Reader::open(test::shared_path("fixtures/models/tiny-llava15-mmproj-f16.gguf"));
  EXPECT_TRUE(grid_pinpoints_from_gguf(*file, 336).empty());
}

TEST(AnyresGeometry, RejectsBadPinpoints) {
  const std::vector<int64_t> odd{336, 672, 672};
  EXPECT_THROW(grid_pinpoints_from_flat(odd, 336), Error);
  const std::vector<int64_t> not_multiple{336, 600};
  EXPECT_THROW(grid_pinpoints_from_flat(not_multiple, 336), Error);
  const std::vector<int64_t> zero{0, 336};
  EXPECT_THROW(grid_pinpoints_from_flat(zero, 336), Error);
  const std::vector<int64_t> huge{336, 336 * 25};
  EXPECT_THROW(grid_pinpoints_from_flat(huge, 336), Error);
  EXPECT_THROW(select_best_resolution(10, 10, {}), Error);
  EXPECT_THROW(compute_anyres_geometry(0, 10, kHfDefault, 336, 14), Error);
  EXPECT_THROW(compute_anyres_geometry(10, 10, kHfDefault, 336, 15), Error);
}

// The golden README's case: 1280 x 720 -> 672 x 672 canvas, resized to 672 x 378 (scale 0.525), pad
// (672 - 378) // 2 = 147 rows on top, 2 x 2 grid, 48 x 48 feature map unpadded to 28 rows (720 * 48 /
// 1280 = 27 -> padding (48 - 27) // 2 = 10), 576 + 28 * 49 = 1948 tokens (llama.cpp's 2880 skips this).
TEST(AnyresGeometry, Road1280x720Gives1948Tokens) {
  const AnyresGeometry g = compute_anyres_geometry(1280, 720, kHfDefault, 336, 14);
  EXPECT_EQ(g.best_resolution_hw, (HeightWidth{672, 672}));
  EXPECT_EQ(g.resized_hw, (HeightWidth{378, 672}));
  EXPECT_EQ(g.pad_top, 147);
  EXPECT_EQ(g.pad_left, 0);
  EXPECT_EQ(g.grid_hw, (HeightWidth{2, 2}));
  EXPECT_EQ(g.tokens_per_side, 24);
  EXPECT_EQ(g.unpadded_row_begin, 10);
  EXPECT_EQ(g.unpadded_col_begin, 0);
  EXPECT_EQ(g.unpadded_rows, 28);
  EXPECT_EQ(g.unpadded_cols, 48);
  EXPECT_EQ(g.n_tiles_with_base, 5);
  EXPECT_EQ(g.n_tokens, 1948);
}

// Tall image: 450 x 1000 -> canvas 1008 x 336 (height x width); width limits: 336 x ceil(1000 * 336 /
// 450) = 747 rows, pad (1008 - 747) // 2 = 130 on top and 131 below; 72 x 24 map, 1000 * 24 / 450 =
// 53.3 -> 53, padding 9, 54 rows.
TEST(AnyresGeometry, PortraitCeilsTheResizeAndPutsTheOddRowBelow) {
  const AnyresGeometry g = compute_anyres_geometry(450, 1000, kHfDefault, 336, 14);
  EXPECT_EQ(g.best_resolution_hw, (HeightWidth{1008, 336}));
  EXPECT_EQ(g.resized_hw, (HeightWidth{747, 336}));
  EXPECT_EQ(g.pad_top, 130);
  EXPECT_EQ(g.grid_hw, (HeightWidth{3, 1}));
  EXPECT_EQ(g.unpadded_row_begin, 9);
  EXPECT_EQ(g.unpadded_rows, 54);
  EXPECT_EQ(g.unpadded_cols, 24);
  EXPECT_EQ(g.n_tokens, 576 + 54 * 25);
}

// A 336 x 336 image keeps all its pixels on 336 x 672, 672 x 336 and 672 x 672; the first two waste
// the same, so the first in list order wins: 336 x 672 (height x width), columns unpadded 12..36.
TEST(AnyresGeometry, TiesGoToTheFirstPinpoint) {
  EXPECT_EQ(select_best_resolution(336, 336, kHfDefault), (HeightWidth{336, 672}));
  const std::vector<HeightWidth> swapped{{672, 336}, {336, 672}};
  EXPECT_EQ(select_best_resolution(336, 336, swapped), (HeightWidth{672, 336}));
  const AnyresGeometry g = compute_anyres_geometry(336, 336, kHfDefault, 336, 14);
  EXPECT_EQ(g.pad_left, 168);
  EXPECT_EQ(g.unpadded_col_begin, 12);
  EXPECT_EQ(g.unpadded_cols, 24);
  EXPECT_EQ(g.unpadded_rows, 24);
  EXPECT_EQ(g.n_tokens, 1176);
}

// A wide strip keeps the most pixels on 336 x 1008 (height x width).
TEST(AnyresGeometry, WideImagePicksTheWideGrid) {
  const AnyresGeometry g = compute_anyres_geometry(1500, 400, kHfDefault, 336, 14);
  EXPECT_EQ(g.best_resolution_hw, (HeightWidth{336, 1008}));
  EXPECT_EQ(g.resized_hw.width, 1008);
  EXPECT_EQ(g.resized_hw.height, 269);  // ceil(400 * 1008 / 1500) = ceil(268.8)
  EXPECT_EQ(g.grid_hw, (HeightWidth{1, 3}));
}

TEST(AnyresGeometry, MetaJsonEscapesTheImageName) {
  const AnyresGeometry g = compute_anyres_geometry(336, 336, kHfDefault, 336, 14);
  const auto j = nlohmann::json::parse(anyres_meta_json(g, "a \"b\"\\c\n.png", 128));
  EXPECT_EQ(j.at("image").get<std::string>(), "a \"b\"\\c\n.png");
  EXPECT_EQ(j.at("n_tokens").get<int>(), 1176);
}

class AnyresGoldenMeta : public ::testing::TestWithParam<std::string> {};

TEST_P(AnyresGoldenMeta, MatchesMetaJson) {
  const std::string dir = "golden/anyres/" + GetParam();
  NAVEE_REQUIRE_SHARED(dir + "/meta.json");
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llava16-mmproj-f16.gguf");
  std::ifstream in(test::shared_path(dir + "/meta.json"));
  const nlohmann::json meta = nlohmann::json::parse(in);

  const auto file = gguf::Reader::open(test::shared_path("fixtures/models/tiny-llava16-mmproj-f16.gguf"));
  const int tile = static_cast<int>(file->require_int("clip.vision.image_size"));
  const int patch = static_cast<int>(file->require_int("clip.vision.patch_size"));
  const auto pinpoints = grid_pinpoints_from_gguf(*file, tile);
  const AnyresGeometry g =
      compute_anyres_geometry(meta.at("width").get<int>(), meta.at("height").get<int>(), pinpoints, tile, patch);

  EXPECT_EQ(g.best_resolution_hw.height, meta.at("best_resolution_hw")[0].get<int>());
  EXPECT_EQ(g.best_resolution_hw.width, meta.at("best_resolution_hw")[1].get<int>());
  EXPECT_EQ(g.resized_hw.height, meta.at("resized_hw")[0].get<int>());
  EXPECT_EQ(g.resized_hw.width, meta.at("resized_hw")[1].get<int>());
  EXPECT_EQ(g.grid_hw.height, meta.at("grid_hw")[0].get<int>());
  EXPECT_EQ(g.grid_hw.width, meta.at("grid_hw")[1].get<int>());
  EXPECT_EQ(g.unpadded_rows, meta.at("unpadded_rows").get<int>());
  EXPECT_EQ(g.unpadded_cols, meta.at("unpadded_cols").get<int>());
  EXPECT_EQ(g.n_tiles_with_base, meta.at("n_tiles_with_base").get<int>());
  EXPECT_EQ(g.n_tokens, meta.at("n_tokens").get<int64_t>());

  // What embed-image --meta-out writes is the golden file, key for key.
  const std::string written = anyres_meta_json(g, meta.at("image").get<std::string>(), meta.at("n_embd").get<int>());
  EXPECT_EQ(nlohmann::json::parse(written), meta) << written;
}

INSTANTIATE_TEST_SUITE_P(Golden, AnyresGoldenMeta,
                         ::testing::Values("square672", "road1280x720", "portrait450x1000", "tile336"));

}  // namespace
}  // namespace navee
