// `navee logits` and `navee generate` as the project's checks call them, against ../shared/golden.

#include "support/compare.hpp"
#include "support/run_command.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace navee {
namespace {

using test::run_navee;
using test::shared_path;

std::string model_path(const std::string& name) { return shared_path("fixtures/models/" + name + ".gguf").string(); }

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

using test::read_text_file;

TEST(LogitsCommand, WritesLogitsAndLayerDumpsLikeTheGoldenFiles) {
  NAVEE_REQUIRE_SHARED("golden/text/tiny-llama-f16");
  const auto golden = shared_path("golden/text/tiny-llama-f16");
  test::TempDir dir;
  const auto r = run_navee({"logits", "--model", model_path("tiny-llama-f16"), "--tokens-file",
                            (golden / "tokens.txt").string(), "--out", (dir / "out.f32").string(), "--dump-layers",
                            (dir / "layers").string(), "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto n = static_cast<int64_t>(test::read_ids_file(golden / "tokens.txt").size());
  test::expect_close(test::read_f32_file(dir / "out.f32"), test::read_f32_file(golden / "logits.f32"), n,
                     test::golden_tolerance("f16"), "logits command");
  for (int l = 0; l < 4; ++l) {
    const std::string f = "l_out_" + std::to_string(l) + ".f32";
    const auto got = test::read_f32_file(dir / "layers" / f);
    const auto want = test::read_f32_file(golden / f);
    ASSERT_EQ(got.size(), want.size()) << f;
    EXPECT_GE(test::compare_rows(got, want, n).min_cosine, 0.99999) << f;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "layers" / "l_out_4.f32"));
}

TEST(LogitsCommand, LlamaCppNumericsComeCloserToTheReference) {
  NAVEE_REQUIRE_SHARED("golden/text/tiny-llava-text-f16");
  const auto golden = shared_path("golden/text/tiny-llava-text-f16");
  test::TempDir dir;
  const auto n = static_cast<int64_t>(test::read_ids_file(golden / "tokens.txt").size());
  const auto want = test::read_f32_file(golden / "logits.f32");
  double max_abs[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    const auto out = dir / ("out" + std::to_string(i) + ".f32");
    const auto r = run_navee({"logits", "--model", model_path("tiny-llava-text-f16"), "--tokens-file",
                              (golden / "tokens.txt").string(), "--out", out.string(), "--threads", "2", "--numerics",
                              i == 0 ? "exact" : "llama.cpp"});
    ASSERT_EQ(r.exit_code, 0) << r.out;
    max_abs[i] = test::expect_close(test::read_f32_file(out), want, n, test::golden_tolerance("f16"), "logits").max_abs;
  }
  // Measured 0.0122 exact, 0.0075 llama.cpp numerics.
  EXPECT_LT(max_abs[1], max_abs[0]);
}

TEST(GenerateCommand, LlamaCppNumericsContinueLikeTheReference) {
  NAVEE_REQUIRE_SHARED("golden/exit/tiny-llama-f32-k2");
  const auto golden = shared_path("golden/exit/tiny-llama-f32-k2");
  const auto r = run_navee({"generate", "-m", model_path("tiny-llama-f32"), "--tokens-file",
                            (golden / "tokens.txt").string(), "-n", "16", "--exit-layer", "2", "--numerics", "llama.cpp"},
                           test::Stderr::Drop);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(trim(r.out), trim(read_text_file(golden / "greedy.txt")));
}

TEST(LogitsCommand, ExitLayerMatchesTheTruncatedModel) {
  NAVEE_REQUIRE_SHARED("golden/exit/tiny-llama-q4_k_m-k3");
  const auto golden = shared_path("golden/exit/tiny-llama-q4_k_m-k3");
  test::TempDir dir;
  const auto r = run_navee({"logits", "-m", model_path("tiny-llama-q4_k_m"), "--tokens-file",
                            (golden / "tokens.txt").string(), "--out", (dir / "out.f32").string(), "--exit-layer", "3",
                            "--dump-layers", (dir / "layers").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto n = static_cast<int64_t>(test::read_ids_file(golden / "tokens.txt").size());
  test::expect_close(test::read_f32_file(dir / "out.f32"), test::read_f32_file(golden / "logits.f32"), n,
                     test::golden_tolerance("q4_k_m"), "exit-3 logits");
  EXPECT_TRUE(std::filesystem::exists(dir / "layers" / "l_out_2.f32"));
  EXPECT_FALSE(std::filesystem::exists(dir / "layers" / "l_out_3.f32")) << "block 3 must not run at exit 3";
}

TEST(GenerateCommand, GreedyTokensEqualTheGoldenExitContinuation) {
  NAVEE_REQUIRE_SHARED("golden/exit/tiny-llama-f32-k2");
  const auto golden = shared_path("golden/exit/tiny-llama-f32-k2");
  const auto r = run_navee({"generate", "-m", model_path("tiny-llama-f32"), "--tokens-file",
                            (golden / "tokens.txt").string(), "-n", "16", "--exit-layer", "2"},
                           test::Stderr::Drop);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(trim(r.out), trim(read_text_file(golden / "greedy.txt")));
}

TEST(GenerateCommand, FullDepthGreedyStartsLikeTheReference) {
  NAVEE_REQUIRE_SHARED("golden/text/tiny-llava-text-f16");
  const auto golden = shared_path("golden/text/tiny-llava-text-f16");
  const auto r = run_navee({"generate", "-m", model_path("tiny-llava-text-f16"), "--tokens-file",
                            (golden / "tokens.txt").string(), "-n", "16"},
                           test::Stderr::Drop);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto want = test::read_ids_file(golden / "greedy.txt");
  std::istringstream got_stream(r.out);
  std::vector<int32_t> got;
  int32_t v = 0;
  while (got_stream >> v) got.push_back(v);
  ASSERT_GE(got.size(), 4u) << r.out;
  EXPECT_EQ(std::vector<int32_t>(got.begin(), got.begin() + 4), std::vector<int32_t>(want.begin(), want.begin() + 4));
}

TEST(DecoderCommands, BadInputsGetClearErrors) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llama-f32.gguf");
  test::TempDir dir;
  {
    std::ofstream(dir / "bad.txt") << "1 2 x3\n";
    const auto r = run_navee({"logits", "-m", model_path("tiny-llama-f32"), "--tokens-file", (dir / "bad.txt").string(),
                              "--out", (dir / "o.f32").string()});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.out.find("bad.txt"), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(dir / "o.f32")) << "no partial output";
  }
  {
    std::ofstream(dir / "big.txt") << "1 2 5000\n";
    const auto r = run_navee({"logits", "-m", model_path("tiny-llama-f32"), "--tokens-file", (dir / "big.txt").string(),
                              "--out", (dir / "o.f32").string()});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.out.find("5000"), std::string::npos) << r.out;
  }
  {
    std::ofstream(dir / "ok.txt") << "1 2 3\n";
    const auto r = run_navee({"generate", "-m", model_path("tiny-llama-f32"), "--tokens-file", (dir / "ok.txt").string(),
                              "--exit-layer", "5"});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.out.find("--exit-layer 5"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("4 blocks"), std::string::npos) << r.out;
  }
  {
    const auto r = run_navee({"logits", "-m", model_path("tiny-llama-f32"), "--tokens-file", (dir / "ok.txt").string(),
                              "--out", (dir / "o.f32").string(), "--numerics", "f16"});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.out.find("--numerics 'f16'"), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(dir / "o.f32"));
  }
  {
    const auto r = run_navee({"logits", "-m", (dir / "missing.gguf").string(), "--tokens-file",
                              (dir / "ok.txt").string(), "--out", (dir / "o.f32").string()});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.out.find("missing.gguf"), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace navee
