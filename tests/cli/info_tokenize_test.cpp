// `navee tokenize` and `navee info` run as a user runs them: the built binary, through a shell.

#include "support/fixture_paths.hpp"
#include "support/run_command.hpp"
#include "support/shared_data.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace {

using navee::test::kTextModel;
constexpr const char* kQ4KModel = "fixtures/models/tiny-llama-q4_k_m.gguf";
constexpr const char* kMmproj = "fixtures/models/tiny-llava16-mmproj-f16.gguf";
constexpr const char* kCases = "golden/tokenizer/llama2-spm-cases.json";

using navee::test::CommandResult;
using navee::test::navee_binary;

CommandResult navee(const std::vector<std::string>& args, bool with_stderr = true) {
  return navee::test::run_navee(args, with_stderr ? navee::test::Stderr::Merge : navee::test::Stderr::Drop);
}

std::string ids_line(const std::vector<int32_t>& ids) {
  std::string s;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (i > 0) s += ' ';
    s += std::to_string(ids[i]);
  }
  s += '\n';
  return s;
}

TEST(CliTokenize, EveryGoldenCaseGivesTheGoldenIds) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  NAVEE_REQUIRE_SHARED(kCases);
  NAVEE_REQUIRE_BINARY();
  std::ifstream in(navee::test::shared_path(kCases));
  const auto cases = nlohmann::json::parse(in);
  ASSERT_FALSE(cases.empty());
  const std::string model = navee::test::shared_path(kTextModel).string();
  for (const auto& c : cases) {
    const auto text = c.at("text").get<std::string>();
    const auto ids = c.at("ids").get<std::vector<int32_t>>();
    const CommandResult run = navee({"tokenize", "--model", model, "--text", text}, /*with_stderr=*/false);
    EXPECT_EQ(run.exit_code, 0) << text;
    EXPECT_EQ(run.out, ids_line(ids)) << "text: '" << text << "'";
  }
}

TEST(CliTokenize, NoBosAndShowPieces) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  NAVEE_REQUIRE_BINARY();
  const std::string model = navee::test::shared_path(kTextModel).string();
  EXPECT_EQ(navee({"tokenize", "--model", model, "--text", "Hello world", "--no-bos"}).out, "15043 3186\n");
  const CommandResult pieces = navee({"tokenize", "--model", model, "--text", "Hello\n", "--show-pieces"});
  EXPECT_EQ(pieces.exit_code, 0);
  EXPECT_EQ(pieces.out, "1\t<s>\n15043\t\xE2\x96\x81Hello\n13\t<0x0A>\n");
}

TEST(CliTokenize, MissingModelFailsNamingTheFile) {
  NAVEE_REQUIRE_BINARY();
  const std::string missing = (std::filesystem::temp_directory_path() / "navee-no-such-model.gguf").string();
  const CommandResult run = navee({"tokenize", "--model", missing, "--text", "hi"});
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.out.find(missing), std::string::npos) << run.out;
}

TEST(CliTokenize, FileWithoutTokenizerFailsNamingTheKey) {
  NAVEE_REQUIRE_SHARED(kMmproj);
  NAVEE_REQUIRE_BINARY();
  const CommandResult run = navee({"tokenize", "--model", navee::test::shared_path(kMmproj).string(), "--text", "hi"});
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.out.find("tokenizer.ggml.model"), std::string::npos) << run.out;
}

// The value printed on the line that starts with `key` (after indentation), or "" when there is none.
std::string value_on_line(const std::string& text, const std::string& key) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string first;
    std::string second;
    if (words >> first >> second && first == key) return second;
  }
  return "";
}

TEST(CliInfo, QuantizedModelShowsItsTypesAndHyperParameters) {
  NAVEE_REQUIRE_SHARED(kQ4KModel);
  NAVEE_REQUIRE_BINARY();
  const CommandResult run = navee({"info", navee::test::shared_path(kQ4KModel).string()});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("q4_K"), std::string::npos);
  EXPECT_NE(run.out.find("q6_K"), std::string::npos);
  EXPECT_EQ(value_on_line(run.out, "llama.block_count"), "4");
  EXPECT_EQ(value_on_line(run.out, "llama.attention.head_count_kv"), "2");
  EXPECT_EQ(value_on_line(run.out, "architecture:"), "llama");
  EXPECT_EQ(value_on_line(run.out, "tensors:"), "39");
  EXPECT_EQ(value_on_line(run.out, "output.weight"), "q6_K");
  EXPECT_EQ(value_on_line(run.out, "token_embd.weight"), "q4_K");
}

TEST(CliInfo, JsonOutputParsesAndAgreesWithTheFile) {
  NAVEE_REQUIRE_SHARED(kQ4KModel);
  NAVEE_REQUIRE_BINARY();
  const CommandResult run = navee({"info", "--json", navee::test::shared_path(kQ4KModel).string()}, /*with_stderr=*/false);
  ASSERT_EQ(run.exit_code, 0);
  const auto json = nlohmann::json::parse(run.out);
  EXPECT_EQ(json.at("version"), 3);
  EXPECT_EQ(json.at("architecture"), "llama");
  EXPECT_EQ(json.at("hyper_parameters").at("llama.block_count"), 4);
  EXPECT_EQ(json.at("vocab_size"), 1024);
  EXPECT_EQ(json.at("tensors").size(), 39u);
  EXPECT_TRUE(json.at("type_totals").contains("q4_K"));
  EXPECT_TRUE(json.at("type_totals").contains("q6_K"));
  size_t total_tensors = 0;
  for (const auto& [type, total] : json.at("type_totals").items()) total_tensors += total.at("tensors").get<size_t>();
  EXPECT_EQ(total_tensors, 39u);
  bool found_tokens = false;
  for (const auto& entry : json.at("metadata")) {
    if (entry.at("key") != "tokenizer.ggml.tokens") continue;
    found_tokens = true;
    EXPECT_EQ(entry.at("value").at("count"), 1024);  // summarised, not 1024 strings
    EXPECT_EQ(entry.at("value").at("head").size(), 8u);
  }
  EXPECT_TRUE(found_tokens);
}

TEST(CliInfo, MmprojFileIsDescribedToo) {
  NAVEE_REQUIRE_SHARED(kMmproj);
  NAVEE_REQUIRE_BINARY();
  const CommandResult run = navee({"info", navee::test::shared_path(kMmproj).string()});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_EQ(value_on_line(run.out, "architecture:"), "clip");
  EXPECT_EQ(value_on_line(run.out, "clip.vision.block_count"), "3");
  EXPECT_EQ(value_on_line(run.out, "model.image_newline"), "f32");
}

TEST(CliInfo, MissingFileFailsNamingIt) {
  NAVEE_REQUIRE_BINARY();
  const std::string missing = (std::filesystem::temp_directory_path() / "navee-no-such-file.gguf").string();
  const CommandResult run = navee({"info", missing});
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.out.find(missing), std::string::npos) << run.out;
}

TEST(CliInfo, NotAGgufFileFailsNamingIt) {
  NAVEE_REQUIRE_BINARY();
  const auto path = std::filesystem::temp_directory_path() / "navee-info-not-gguf.txt";
  std::ofstream(path) << "this is not a GGUF file\n";
  const CommandResult run = navee({"info", path.string()});
  std::filesystem::remove(path);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.out.find(path.string()), std::string::npos) << run.out;
}

}  // namespace
