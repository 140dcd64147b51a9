// DeepSeek-VL2 preprocessing against ../shared/golden/deepseek_vl2 (the reference processor through a
// numpy port, PIL for the resizes): canvases and token counts for the real 23 candidates, the padded
// global view and local tiles of the three fixture images, the three-image rule, and the 2D layout order.

#include "support/shared_data.hpp"

#include <navee/io/image_decode.hpp>
#include <navee/model/dsvl2_image.hpp>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <string>

namespace navee {
namespace {

using test::shared_path;

Dsvl2Tiling dsvl2_fixture_tiling() {
  std::ifstream in(shared_path("fixtures/models/deepseek-vl2/tiny-dsvl2-mha/config.json"));
  const auto cfg = nlohmann::json::parse(in);
  Dsvl2Tiling t;
  for (const auto& c : cfg.at("candidate_resolutions")) t.candidates.push_back({c[0].get<int>(), c[1].get<int>()});
  return t;
}

TEST(Dsvl2Tiling, CanvasAndTokenCountsOfTheReference) {
  NAVEE_REQUIRE_SHARED("golden/deepseek_vl2/checks.json");
  NAVEE_REQUIRE_SHARED("fixtures/models/deepseek-vl2/tiny-dsvl2-mha/config.json");
  const auto tiling = dsvl2_fixture_tiling();
  ASSERT_EQ(tiling.candidates.size(), 23u);
  std::ifstream in(shared_path("golden/deepseek_vl2/checks.json"));
  const auto checks = nlohmann::json::parse(in);
  int n = 0;
  for (const auto& [size, want] : checks.at("token_counts").items()) {
    const auto x = size.find('x');
    const int w = std::stoi(size.substr(0, x)), h = std::stoi(size.substr(x + 1));
    const auto c = dsvl2_select_canvas(w, h, tiling);
    EXPECT_EQ(c.width, want[0].get<int>()) << size;
    EXPECT_EQ(c.height, want[1].get<int>()) << size;
    EXPECT_EQ(dsvl2_image_tokens(c, 14), want[2].get<int64_t>()) << size;
    ++n;
  }
  EXPECT_GE(n, 9);
  // More than two images in the conversation: the 1x1 canvas, global + one tile, 421 tokens.
  const auto& three = checks.at("road1280x720_with_3_images");
  const Dsvl2Tiles t = dsvl2_tiles(ImageRGB8(1280, 720), tiling, false);
  EXPECT_EQ(static_cast<int>(t.tiles.size()), three.at("n_tiles").get<int>());
  EXPECT_EQ(dsvl2_image_tokens(t.canvas, 14), three.at("n_image_tokens").get<int64_t>());
  EXPECT_EQ(t.tiles[0].pixels, t.tiles[1].pixels);
}

class Dsvl2TileImages : public ::testing::TestWithParam<std::string> {};

TEST_P(Dsvl2TileImages, GlobalViewAndLocalTilesEqualThePilOnes) {
  const std::string name = GetParam();
  const std::string golden = "golden/deepseek_vl2/images/" + name;
  NAVEE_REQUIRE_SHARED(golden + "/meta.json");
  std::ifstream in(shared_path(golden + "/meta.json"));
  const auto meta = nlohmann::json::parse(in);
  const std::string file = meta.at("image").get<std::string>();
  NAVEE_REQUIRE_SHARED("fixtures/images/" + file);
  const auto image = decode_image_file(shared_path("fixtures/images/" + file));
  const auto t = dsvl2_tiles(image, dsvl2_fixture_tiling(), true);
  EXPECT_EQ(t.canvas.width, meta.at("best_resolution_wh")[0].get<int>());
  EXPECT_EQ(t.canvas.height, meta.at("best_resolution_wh")[1].get<int>());
  EXPECT_EQ(t.canvas.tiles_w, meta.at("tiles_wh")[0].get<int>());
  EXPECT_EQ(t.canvas.tiles_h, meta.at("tiles_wh")[1].get<int>());
  ASSERT_EQ(static_cast<int>(t.tiles.size()), meta.at("n_tiles").get<int>());
  EXPECT_EQ(dsvl2_image_tokens(t.canvas, 14), meta.at("n_image_tokens").get<int64_t>());
  // golden/README: byte-exact, or within one level where the JPEG decoder differs from PIL's.
  const int max_level = file.ends_with(".jpg") ? 1 : 0;
  for (size_t k = 0; k < t.tiles.size(); ++k) {
    const auto want = decode_image_file(shared_path(golden + "/tile_" + std::to_string(k) + ".png"));
    ASSERT_EQ(want.width, 384);
    ASSERT_EQ(t.tiles[k].width, 384);
    ASSERT_EQ(t.tiles[k].height, 384);
    int worst = 0;
    size_t differing = 0;
    for (size_t i = 0; i < want.pixels.size(); ++i) {
      const int d = std::abs(int{want.pixels[i]} - int{t.tiles[k].pixels[i]});
      worst = std::max(worst, d);
      differing += d != 0 ? 1 : 0;
    }
    EXPECT_LE(worst, max_level) << name << " tile " << k << ": " << differing << " bytes differ";
  }
}

INSTANTIATE_TEST_SUITE_P(Images, Dsvl2TileImages, ::testing::Values("tile336", "road1280x720", "portrait450x1000"));

TEST(Dsvl2Layout, GlobalRowsSeparatorThenStitchedLocalRows) {
  // Two tiles across, one down, side 2, n_embd 1: each value names (tile, row, col).
  const Dsvl2Canvas c{768, 384, 2, 1};
  std::vector<float> rows;
  for (int t = 0; t < 3; ++t)
    for (int r = 0; r < 2; ++r)
      for (int col = 0; col < 2; ++col) rows.push_back(static_cast<float>(100 * t + 10 * r + col));
  const std::vector<float> nl{-1}, sep{-2};
  const auto out = dsvl2_layout(rows, c, 2, nl, sep, 1);
  const std::vector<float> want{0, 1, -1, 10, 11, -1, -2, 100, 101, 200, 201, -1, 110, 111, 210, 211, -1};
  EXPECT_EQ(out, want);
  EXPECT_EQ(static_cast<int64_t>(out.size()), dsvl2_image_tokens(c, 2));
}

}  // namespace
}  // namespace navee
