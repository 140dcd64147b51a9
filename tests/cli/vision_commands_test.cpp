// `navee embed-image`, `navee mm-logits` and `navee run` as the project's checks call them.

#include "support/compare.hpp"
#include "support/run_command.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <string>

namespace navee {
namespace {

using test::run_navee;
using test::shared_path;

std::string fixture(const std::string& name) { return shared_path("fixtures/models/" + name).string(); }

TEST(EmbedImageCommand, WritesPackedRowsAndTheGeometry) {
  NAVEE_REQUIRE_SHARED("golden/anyres/road1280x720");
  test::TempDir dir;
  const auto golden = shared_path("golden/anyres/road1280x720");
  const auto r = run_navee({"embed-image", "--mmproj", fixture("tiny-llava16-mmproj-f16.gguf"), "--image",
                            shared_path("fixtures/images/road1280x720.png").string(), "--out",
                            (dir / "e.f32").string(), "--meta-out", (dir / "m.json").string(), "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto got = test::read_f32_file(dir / "e.f32");
  const auto want = test::read_f32_file(golden / "packed.f32");
  ASSERT_EQ(got.size(), want.size());
  test::expect_close(got, want, 1948, {0.02, 0.99999, 0.0}, "embed-image rows");
  std::ifstream a(dir / "m.json"), b(golden / "meta.json");
  EXPECT_EQ(nlohmann::json::parse(a), nlohmann::json::parse(b));
}

// --vision-precision bf16: the same rows within bf16 rounding (the bound of ClipGolden's bf16 test) where
// the CPU has AVX-512 BF16, the exact rows elsewhere.
TEST(EmbedImageCommand, Bf16VisionPrecisionStaysNearTheGolden) {
  NAVEE_REQUIRE_SHARED("golden/anyres/road1280x720");
  test::TempDir dir;
  const auto r = run_navee({"embed-image", "--mmproj", fixture("tiny-llava16-mmproj-f16.gguf"), "--image",
                            shared_path("fixtures/images/road1280x720.png").string(), "--out", (dir / "e.f32").string(),
                            "--vision-precision", "bf16", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto got = test::read_f32_file(dir / "e.f32");
  const auto want = test::read_f32_file(shared_path("golden/anyres/road1280x720/packed.f32"));
  ASSERT_EQ(got.size(), want.size());
  const auto c = test::expect_close(got, want, 1948, {0.05, 0.9999, 0.0}, "embed-image rows at bf16");
  std::printf("[ measured ] bf16 vision rows vs golden: %s\n", test::describe(c).c_str());
  const auto bad = run_navee({"embed-image", "--mmproj", fixture("tiny-llava16-mmproj-f16.gguf"), "--image",
                              shared_path("fixtures/images/road1280x720.png").string(), "--out",
                              (dir / "f.f32").string(), "--vision-precision", "fp8"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.out.find("'fp8'"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("bf16"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "f.f32"));
}

TEST(MmLogitsCommand, WritesSuffixLogitsAndLayersAndHonoursTheExit) {
  NAVEE_REQUIRE_SHARED("golden/anyres/tile336");
  test::TempDir dir;
  const auto golden = shared_path("golden/anyres/tile336");
  const std::vector<std::string> common{"mm-logits", "-m", fixture("tiny-llava-text-f16.gguf"), "--mmproj",
                                        fixture("tiny-llava16-mmproj-f16.gguf"), "--image",
                                        shared_path("fixtures/images/tile336.png").string(), "--prefix-tokens",
                                        shared_path("golden/anyres/prefix_tokens.txt").string(), "--suffix-tokens",
                                        shared_path("golden/anyres/suffix_tokens.txt").string()};
  auto full = common;
  full.insert(full.end(), {"--out", (dir / "full.f32").string(), "--dump-layers", (dir / "layers").string()});
  auto r = run_navee(full);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto n = static_cast<int64_t>(test::read_ids_file(shared_path("golden/anyres/suffix_tokens.txt")).size());
  // The long-context gap of tests/vision/llava_pipeline_test.cpp (measured 0.10 max abs for this image).
  test::expect_close(test::read_f32_file(dir / "full.f32"), test::read_f32_file(golden / "suffix_logits.f32"), n,
                     {0.6, 0.998, 0.8}, "mm-logits");
  EXPECT_TRUE(std::filesystem::exists(dir / "layers" / "suffix_l_out_7.f32"));

  auto cut = common;
  cut.insert(cut.end(), {"--out", (dir / "k3.f32").string(), "--exit-layer", "3", "--dump-layers",
                         (dir / "layers3").string()});
  r = run_navee(cut);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "layers3" / "suffix_l_out_3.f32")) << "block 3 must not run at exit 3";
  // The dumps of the blocks that ran are the full run's (the prefix of the model is the same), and the
  // exit changes the answer (tests/vision checks exit-K logits against the lens exactly).
  for (int l = 0; l < 3; ++l) {
    const std::string f = "suffix_l_out_" + std::to_string(l) + ".f32";
    test::expect_close(test::read_f32_file(dir / "layers3" / f), test::read_f32_file(dir / "layers" / f), n,
                       {1e-4, 0.9999999, 1.0}, f);
  }
  const auto k3 = test::read_f32_file(dir / "k3.f32");
  ASSERT_EQ(k3.size(), test::read_f32_file(dir / "full.f32").size());
  EXPECT_GT(test::compare_rows(k3, test::read_f32_file(dir / "full.f32"), n).max_abs, 0.1);
}

TEST(MmLogitsCommand, LlamaCppNumericsMeetTheF16Tolerance) {
  NAVEE_REQUIRE_SHARED("golden/anyres/tile336");
  test::TempDir dir;
  const auto golden = shared_path("golden/anyres/tile336");
  const auto r = run_navee({"mm-logits", "-m", fixture("tiny-llava-text-f16.gguf"), "--mmproj",
                            fixture("tiny-llava16-mmproj-f16.gguf"), "--image",
                            shared_path("fixtures/images/tile336.png").string(), "--prefix-tokens",
                            shared_path("golden/anyres/prefix_tokens.txt").string(), "--suffix-tokens",
                            shared_path("golden/anyres/suffix_tokens.txt").string(), "--out", (dir / "o.f32").string(),
                            "--numerics", "llama.cpp", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto n = static_cast<int64_t>(test::read_ids_file(shared_path("golden/anyres/suffix_tokens.txt")).size());
  // golden/README's F16 tolerance (measured 0.012 max abs; tests/vision/llava_pipeline_test.cpp).
  test::expect_close(test::read_f32_file(dir / "o.f32"), test::read_f32_file(golden / "suffix_logits.f32"), n,
                     {0.02, 0.99999, 1.0}, "mm-logits --numerics llama.cpp");
}

TEST(RunCommand, AnswersAndReportsTheTimeSplit) {
  NAVEE_REQUIRE_SHARED("fixtures/images/portrait450x1000.jpg");
  const auto r = run_navee({"run", "-m", fixture("tiny-llava-text-f16.gguf"), "--mmproj",
                            fixture("tiny-llava16-mmproj-f16.gguf"), "--image",
                            shared_path("fixtures/images/portrait450x1000.jpg").string(), "--prompt",
                            "What color is the traffic light?", "-n", "4", "--exit-layer", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* part : {"preprocessing", "vision", "prefill", "decode", "5 of 8 blocks", "LLaVA-1.6 anyres"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << " missing in:\n" << r.out;
}

TEST(VisionCommands, BadInputsGetClearErrors) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llama-f32.gguf");
  test::TempDir dir;
  std::ofstream(dir / "broken.png") << "\x89PNG\r\n\x1a\n garbage";
  auto r = run_navee({"embed-image", "--mmproj", fixture("tiny-llava16-mmproj-f16.gguf"), "--image",
                      (dir / "broken.png").string(), "--out", (dir / "e.f32").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("broken.png"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "e.f32"));
  r = run_navee({"run", "-m", fixture("tiny-llama-f32.gguf"), "--mmproj", fixture("tiny-llava16-mmproj-f16.gguf"),
                 "--image", shared_path("fixtures/images/tile336.png").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("256"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("128"), std::string::npos) << r.out;
  r = run_navee({"run", "-m", fixture("tiny-llava-text-f16.gguf"), "--mmproj", fixture("tiny-llava16-mmproj-f16.gguf"),
                 "--image", shared_path("fixtures/images/tile336.png").string(), "--numerics", "fast"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("'fast'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("llama.cpp"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace navee
