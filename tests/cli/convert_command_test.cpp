// `navee convert` on the shared DeepSeek-VL2 folders as a user runs it, then `navee info` on both files and
// `navee tokenize` on the converted text file against the golden tokenizer cases.

#include "support/run_command.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace {

using navee::test::contains;
using navee::test::run_navee;

constexpr const char* kMha = "fixtures/models/deepseek-vl2/tiny-dsvl2-mha";
constexpr const char* kMla = "fixtures/models/deepseek-vl2/tiny-dsvl2-mla";

TEST(CliConvert, DeepseekVl2FoldersToTextAndMmprojThatInfoAndTokenizeRead) {
  NAVEE_REQUIRE_SHARED(std::string(kMha) + "/model.safetensors");
  NAVEE_REQUIRE_SHARED("golden/deepseek_vl2/tokenizer_cases.json");
  NAVEE_REQUIRE_BINARY();
  navee::test::TempDir dir;
  const std::string text = (dir / "mha.gguf").string(), mmproj = (dir / "mha-mmproj.gguf").string();
  const auto run = run_navee({"convert", navee::test::shared_path(kMha).string(), "--out", text, "--mmproj-out", mmproj});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_TRUE(contains(run.out, "deepseek language model")) << run.out;

  const auto info = run_navee({"info", text});
  ASSERT_EQ(info.exit_code, 0) << info.out;
  EXPECT_TRUE(contains(info.out, "architecture:  deepseek")) << info.out;
  EXPECT_TRUE(contains(info.out, "deepseek.expert_count")) << info.out;
  EXPECT_TRUE(contains(info.out, "tokenizer.ggml.pre")) << info.out;
  EXPECT_TRUE(contains(info.out, "deepseek-vl2")) << info.out;  // navee.prompt_template
  const auto minfo = run_navee({"info", mmproj});
  ASSERT_EQ(minfo.exit_code, 0) << minfo.out;
  EXPECT_TRUE(contains(minfo.out, "architecture:  clip")) << minfo.out;
  EXPECT_TRUE(contains(minfo.out, "clip.projector_type")) << minfo.out;
  EXPECT_TRUE(contains(minfo.out, "v.view_seperator")) << minfo.out;

  const auto cases = nlohmann::json::parse(
      navee::test::read_text_file(navee::test::shared_path("golden/deepseek_vl2/tokenizer_cases.json")));
  for (const auto& c : cases) {
    const std::string t = c["text"].get<std::string>();
    if (t.empty() || t.find('\'') != std::string::npos) continue;  // an empty --text is refused by CLI11
    const auto tok = run_navee({"tokenize", "--model", text, "--text", t, "--no-bos"}, navee::test::Stderr::Drop);
    EXPECT_EQ(tok.exit_code, 0) << t;
    std::string want;
    for (const auto id : c["ids"].get<std::vector<int32_t>>()) want += (want.empty() ? "" : " ") + std::to_string(id);
    EXPECT_EQ(tok.out, want + "\n") << "text: " << t;
  }
}

TEST(CliConvert, QuantizedTypeAndClearErrors) {
  NAVEE_REQUIRE_SHARED(std::string(kMla) + "/model.safetensors");
  NAVEE_REQUIRE_BINARY();
  navee::test::TempDir dir;
  const std::string out = (dir / "mla-q8.gguf").string();
  const auto run = run_navee({"convert", navee::test::shared_path(kMla).string(), "--out", out, "--type", "q8_0"});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_FALSE(std::filesystem::exists(out + ".bf16-tmp.gguf"));  // the intermediate file is gone
  const auto info = run_navee({"info", out, "--json"}, navee::test::Stderr::Drop);
  ASSERT_EQ(info.exit_code, 0);
  const auto j = nlohmann::json::parse(info.out);
  bool q8 = false;
  for (const auto& t : j["tensors"])
    if (t["name"] == "blk.1.ffn_up_exps.weight") q8 = t["type"] == "q8_0";
  EXPECT_TRUE(q8) << info.out.substr(0, 2000);

  const auto bad_type = run_navee({"convert", navee::test::shared_path(kMla).string(), "--out", out, "--type", "q9"});
  EXPECT_NE(bad_type.exit_code, 0);
  EXPECT_TRUE(contains(bad_type.out, "--type 'q9'")) << bad_type.out;
  const auto no_folder = run_navee({"convert", dir.path().string(), "--out", out});
  EXPECT_NE(no_folder.exit_code, 0);
  EXPECT_TRUE(contains(no_folder.out, "config.json")) << no_folder.out;
}

}  // namespace
