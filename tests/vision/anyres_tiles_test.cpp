// LLaVA-1.6 tiles against golden/anyres/*/tile_K.png (made by HF's processor with PIL): the source image
// from fixtures/images, our PIL-bicubic resizes, the black canvas and the cut must give the same pixels.
// The sources are decoded here with libpng / libjpeg directly (PIL's settings: RGB, ISLOW DCT, fancy
// upsampling), so that this test checks preprocessing and nothing else.

#include "support/shared_data.hpp"

#include <navee/gguf/reader.hpp>
#include <navee/model/anyres.hpp>
#include <navee/model/image_preprocess.hpp>

#include <gtest/gtest.h>
#include <jpeglib.h>
#include <png.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace navee {
namespace {

std::vector<unsigned char> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// libpng's simplified API: any PNG to 8-bit RGB (alpha dropped by the RGB format).
ImageRGB8 read_png_rgb(const std::filesystem::path& p) {
  const std::vector<unsigned char> bytes = read_bytes(p);
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, bytes.data(), bytes.size())) {
    ADD_FAILURE() << p << ": " << img.message;
    return {};
  }
  img.format = PNG_FORMAT_RGB;
  ImageRGB8 out(static_cast<int>(img.width), static_cast<int>(img.height));
  if (!png_image_finish_read(&img, nullptr, out.pixels.data(), 0, nullptr)) {
    ADD_FAILURE() << p << ": " << img.message;
    png_image_free(&img);
    return {};
  }
  return out;
}

// libjpeg with its defaults and RGB output, which is what PIL asks for. The default error handler
// exits on a corrupt file; the fixture is known good.
ImageRGB8 read_jpeg_rgb(const std::filesystem::path& p) {
  std::vector<unsigned char> bytes = read_bytes(p);
  jpeg_decompress_struct cinfo{};
  jpeg_error_mgr jerr{};
  cinfo.err = jpeg_std_error(&jerr);
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  cinfo.out_color_space = JCS_RGB;
  jpeg_start_decompress(&cinfo);
  ImageRGB8 out(static_cast<int>(cinfo.output_width), static_cast<int>(cinfo.output_height));
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = out.at(0, static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return out;
}

ImageRGB8 read_source(const std::string& name) {
  const auto p = test::shared_path("fixtures/images/" + name);
  return name.ends_with(".jpg") ? read_jpeg_rgb(p) : read_png_rgb(p);
}

struct Case {
  std::string dir;
  std::string image;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.dir; }

class AnyresGoldenTiles : public ::testing::TestWithParam<Case> {};

TEST_P(AnyresGoldenTiles, TilesMatchPil) {
  const Case& c = GetParam();
  const std::string golden = "golden/anyres/" + c.dir;
  NAVEE_REQUIRE_SHARED(golden + "/tile_0.png");
  NAVEE_REQUIRE_SHARED("fixtures/images/" + c.image);
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llava16-mmproj-f16.gguf");

  const auto file = gguf::Reader::open(test::shared_path("fixtures/models/tiny-llava16-mmproj-f16.gguf"));
  const int tile = static_cast<int>(file->require_int("clip.vision.image_size"));
  const int patch = static_cast<int>(file->require_int("clip.vision.patch_size"));
  const ImageRGB8 src = read_source(c.image);
  ASSERT_GT(src.width, 0);
  const AnyresTiles tiles = make_anyres_tiles(src, grid_pinpoints_from_gguf(*file, tile), tile, patch);
  ASSERT_EQ(static_cast<int>(tiles.tiles.size()), tiles.geometry.n_tiles_with_base);

  // Every golden tile exists and none beyond.
  EXPECT_FALSE(std::filesystem::exists(
      test::shared_path(golden + "/tile_" + std::to_string(tiles.tiles.size()) + ".png")));
  for (size_t k = 0; k < tiles.tiles.size(); ++k) {
    const ImageRGB8 want = read_png_rgb(test::shared_path(golden + "/tile_" + std::to_string(k) + ".png"));
    const ImageRGB8& got = tiles.tiles[k];
    ASSERT_EQ(got.width, want.width) << "tile " << k;
    ASSERT_EQ(got.height, want.height) << "tile " << k;
    int max_diff = 0;
    size_t n_diff = 0;
    for (size_t i = 0; i < got.pixels.size(); ++i) {
      const int d = std::abs(int{got.pixels[i]} - int{want.pixels[i]});
      max_diff = std::max(max_diff, d);
      n_diff += d != 0;
    }
    std::printf("[ tiles    ] %s tile_%zu: max diff %d, %zu of %zu samples differ\n", c.dir.c_str(), k, max_diff,
                n_diff, got.pixels.size());
    // PIL's resample is integer arithmetic that we reproduce step by step: PNG sources must match to
    // the byte. A JPEG source may differ by a level where this libjpeg build rounds its IDCT or
    // upsampling differently from the one bundled with PIL; the resize itself adds nothing.
    if (c.image.ends_with(".png"))
      EXPECT_EQ(n_diff, 0u) << c.dir << " tile " << k << ": max diff " << max_diff;
    else
      EXPECT_LE(max_diff, 1) << c.dir << " tile " << k << ": " << n_diff << " samples differ";
  }
}

INSTANTIATE_TEST_SUITE_P(Golden, AnyresGoldenTiles,
                         ::testing::Values(Case{"square672", "square672.png"}, Case{"road1280x720", "road1280x720.png"},
                                           Case{"portrait450x1000", "portrait450x1000.jpg"},
                                           Case{"tile336", "tile336.png"}),
                         [](const auto& info) { return info.param.dir; });

}  // namespace
}  // namespace navee
