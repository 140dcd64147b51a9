// tokenizer.json -> GGUF keys -> navee's byte-level BPE tokenizer: exact on the golden DeepSeek-VL2 cases
// (Hugging Face encode, no BOS), decode round trips, the llama.cpp-name fallback, malformed files.

#include "support/error_text.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>
#include <navee/hf/tokenizer_json.hpp>
#include <navee/model/tokenizer.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace navee::hf {
namespace {

constexpr const char* kDsvl2Mha = "fixtures/models/deepseek-vl2/tiny-dsvl2-mha";

// The GGUF image of a tokenizer (the bytes stay alive beside the reader).
struct TokenizerGguf {
  std::vector<std::byte> bytes;
  std::shared_ptr<const gguf::Reader> reader;
};

TokenizerGguf to_gguf(const BpeTokenizerData& data, bool drop_pre_steps = false) {
  gguf::Writer w;
  w.set_string("general.architecture", "deepseek");
  write_bpe_tokenizer(w, data);
  TokenizerGguf g;
  g.bytes = w.to_bytes();
  if (drop_pre_steps) {
    // Re-write without navee's key: what a llama.cpp-made file holds.
    const auto r = gguf::Reader::from_bytes(g.bytes, "t.gguf");
    gguf::Writer w2;
    for (const auto& [k, v] : r->metadata())
      if (k != "navee.tokenizer.pre_steps") w2.set(k, v);
    g.bytes = w2.to_bytes();
  }
  g.reader = gguf::Reader::from_bytes(g.bytes, "t.gguf");
  return g;
}

nlohmann::json golden_cases() {
  return nlohmann::json::parse(test::read_text_file(test::shared_path("golden/deepseek_vl2/tokenizer_cases.json")));
}

TEST(HfTokenizer, ReadsTheFixtureVocabularyAsLlamaCppStoresIt) {
  NAVEE_REQUIRE_SHARED(kDsvl2Mha);
  const auto t = read_hf_bpe_tokenizer(test::shared_path(kDsvl2Mha), 768);
  ASSERT_EQ(t.tokens.size(), 768u);  // config vocab_size 768 > 750 tokens: padded like llama.cpp
  EXPECT_EQ(t.tokens[750], "[PAD750]");
  EXPECT_EQ(t.types[750], 5);
  EXPECT_EQ(t.tokens[0], "<\xEF\xBD\x9C" "begin\xE2\x96\x81of\xE2\x96\x81sentence\xEF\xBD\x9C>");
  EXPECT_EQ(t.types[0], 3);    // special added token -> control
  EXPECT_EQ(t.tokens[742], "<image>");
  EXPECT_EQ(t.types[742], 3);
  EXPECT_EQ(t.types[100], 1);
  EXPECT_EQ(t.merges.size(), 483u);
  EXPECT_EQ(t.merges[0], "\xC4\xA0 t");  // "Ġ t"
  EXPECT_EQ(t.pre, "deepseek-llm");
  ASSERT_EQ(t.pre_steps.size(), 7u);
  EXPECT_EQ(t.pre_steps[0], "split isolated 0 [\r\n]");
  EXPECT_EQ(t.pre_steps[5], "digits 1");
  EXPECT_EQ(t.pre_steps[6], "byte_level 0 0");
  EXPECT_EQ(t.bos, 0);
  EXPECT_EQ(t.eos, 1);
  EXPECT_EQ(t.pad, 2);
  EXPECT_TRUE(t.add_bos);
  EXPECT_FALSE(t.add_eos);
}

TEST(HfTokenizer, EncodesEveryGoldenCaseExactly) {
  NAVEE_REQUIRE_SHARED(kDsvl2Mha);
  NAVEE_REQUIRE_SHARED("golden/deepseek_vl2/tokenizer_cases.json");
  const auto g = to_gguf(read_hf_bpe_tokenizer(test::shared_path(kDsvl2Mha), 768));
  const Tokenizer tok = Tokenizer::from_gguf(*g.reader);
  EXPECT_EQ(tok.bos_id(), 0);
  EXPECT_TRUE(tok.add_bos_default());
  const auto cases = golden_cases();
  ASSERT_GE(cases.size(), 20u);
  Tokenizer::EncodeOptions no_bos;
  no_bos.add_bos = false;
  for (const auto& c : cases) {
    const std::string text = c["text"].get<std::string>();
    const auto ids = tok.encode(text, no_bos);
    EXPECT_EQ(ids, c["ids"].get<std::vector<int32_t>>()) << "text: " << text;
    // Control tokens are not text, so only texts without them come back verbatim.
    if (text.find("begin\xE2\x96\x81of") == std::string::npos && text.find("<|") == std::string::npos &&
        text.find("<image>") == std::string::npos) {
      EXPECT_EQ(tok.decode(ids), text);
    }
  }
  // With the model's defaults, BOS comes first.
  EXPECT_EQ(tok.encode("Hello world").front(), 0);
}

TEST(HfTokenizer, LlamaCppNameFallbackDiffersOnlyInMultiDigitRuns) {
  NAVEE_REQUIRE_SHARED(kDsvl2Mha);
  // Without navee's exact steps the file's "deepseek-llm" name gives llama.cpp's regexes, whose last split
  // is \p{N}+ rather than individual digits; this vocabulary has no merges of digits, so ids agree.
  const auto g = to_gguf(read_hf_bpe_tokenizer(test::shared_path(kDsvl2Mha), 768), true);
  ASSERT_EQ(g.reader->find("navee.tokenizer.pre_steps"), nullptr);
  const Tokenizer tok = Tokenizer::from_gguf(*g.reader);
  Tokenizer::EncodeOptions no_bos;
  no_bos.add_bos = false;
  for (const auto& c : golden_cases())
    EXPECT_EQ(tok.encode(c["text"].get<std::string>(), no_bos), c["ids"].get<std::vector<int32_t>>()) << c["text"];
}

class BadTokenizerJson : public ::testing::Test {
 protected:
  void SetUp() override {
    NAVEE_REQUIRE_SHARED(kDsvl2Mha);
    good = nlohmann::json::parse(test::read_text_file(test::shared_path(std::string(kDsvl2Mha) + "/tokenizer.json")));
  }
  std::string error_with(const nlohmann::json& j) {
    test::write_text(dir / "tokenizer.json", j.dump());
    return test::error_of([&] { read_hf_bpe_tokenizer(dir.path(), 0); });
  }
  test::TempDir dir;
  nlohmann::json good;
};

TEST_F(BadTokenizerJson, NamesTheFieldAtFault) {
  EXPECT_EQ(error_with(good), "");
  auto j = good;
  j["model"]["type"] = "WordPiece";
  EXPECT_NE(error_with(j).find("model.type is 'WordPiece', expected 'BPE'"), std::string::npos) << error_with(j);
  j = good;
  j["model"]["byte_fallback"] = true;
  EXPECT_NE(error_with(j).find("byte_fallback is true"), std::string::npos);
  j = good;
  j["normalizer"] = {{"type", "NFC"}};
  EXPECT_NE(error_with(j).find("normalizer is"), std::string::npos);
  j = good;
  j["pre_tokenizer"]["pretokenizers"][1] = {{"type", "Whitespace"}};
  EXPECT_NE(error_with(j).find("pre_tokenizer.pretokenizers[1].type is 'Whitespace'"), std::string::npos) << error_with(j);
  j = good;
  j["pre_tokenizer"]["pretokenizers"][0]["behavior"] = "Sideways";
  EXPECT_NE(error_with(j).find("behavior is 'Sideways'"), std::string::npos);
  j = good;
  j["pre_tokenizer"]["pretokenizers"].erase(6);  // the ByteLevel step
  EXPECT_NE(error_with(j).find("no ByteLevel step"), std::string::npos);
  j = good;
  j["model"]["merges"][3] = "nospace";
  EXPECT_NE(error_with(j).find("model.merges[3] is 'nospace', expected 'left right'"), std::string::npos);
  j = good;
  j["model"]["merges"][3] = "zz qq";
  EXPECT_NE(error_with(j).find("'zz' is not in the vocabulary"), std::string::npos);
  j = good;
  j["model"]["vocab"]["extra"] = 5;
  EXPECT_NE(error_with(j).find("id 5 is given to both"), std::string::npos) << error_with(j);
  j = good;
  j["added_tokens"][3]["id"] = 100;
  EXPECT_NE(error_with(j).find("id 100 is '<image>' here but"), std::string::npos) << error_with(j);
  j = good;
  j["added_tokens"][3]["lstrip"] = true;
  EXPECT_NE(error_with(j).find("lstrip is true for '<image>'"), std::string::npos);
  j = good;
  j["model"]["vocab"]["x"] = -3;
  EXPECT_NE(error_with(j).find("expected a token id"), std::string::npos);
  j = good;
  j.erase("model");
  EXPECT_NE(error_with(j).find("tokenizer.json: model is missing"), std::string::npos) << error_with(j);
  test::write_text(dir / "tokenizer.json", "{\"model\": ");
  EXPECT_NE(test::error_of([&] { read_hf_bpe_tokenizer(dir.path(), 0); }).find("not valid JSON"), std::string::npos);
  test::write_text(dir / "tokenizer.json", good.dump());
  test::write_text(dir / "tokenizer_config.json", R"({"bos_token": "<nope>"})");
  EXPECT_NE(test::error_of([&] { read_hf_bpe_tokenizer(dir.path(), 0); }).find("the bos token '<nope>' is not in"),
            std::string::npos);
}

TEST_F(BadTokenizerJson, RegexIcuCannotCompileIsNamedWhenLoading) {
  auto j = good;
  j["pre_tokenizer"]["pretokenizers"][0]["pattern"]["Regex"] = "[unclosed";
  test::write_text(dir / "tokenizer.json", j.dump());
  const auto g = to_gguf(read_hf_bpe_tokenizer(dir.path(), 0));
  const std::string e = test::error_of([&] { Tokenizer::from_gguf(*g.reader); });
  EXPECT_NE(e.find("navee.tokenizer.pre_steps"), std::string::npos) << e;
  EXPECT_NE(e.find("'[unclosed' does not compile"), std::string::npos) << e;
}

TEST(BpeTokenizer, SplitBehaviorsAndGpt2Regex) {
  // A hand-made vocabulary: the byte alphabet's letters and space only, no merges, so ids show the pieces.
  BpeTokenizerData d;
  for (char c = 'a'; c <= 'z'; ++c) d.tokens.emplace_back(1, c);
  d.tokens.emplace_back("\xC4\xA0");  // Ġ, the byte-level space (id 26)
  d.tokens.emplace_back("ab");        // id 27
  d.types.assign(d.tokens.size(), 1);
  d.merges = {"a b"};
  d.pre = "default";
  d.add_bos = false;
  const auto ids_of = [&](std::vector<std::string> steps, const std::string& text) {
    d.pre_steps = std::move(steps);
    const auto g = to_gguf(d);
    return Tokenizer::from_gguf(*g.reader).encode(text);
  };
  using V = std::vector<int32_t>;
  EXPECT_EQ(ids_of({"byte_level 0 1"}, "ab ab"), (V{27, 26, 27}));          // GPT-2 regex: "ab", " ab"
  EXPECT_EQ(ids_of({"split removed 0 b", "byte_level 0 0"}, "abab"), (V{0, 0}));
  EXPECT_EQ(ids_of({"split merged_with_previous 0 b", "byte_level 0 0"}, "abab"), (V{27, 27}));
  EXPECT_EQ(ids_of({"split merged_with_next 0 a", "byte_level 0 0"}, "abab"), (V{27, 27}));
  EXPECT_EQ(ids_of({"split isolated 1 a", "byte_level 0 0"}, "abab"), (V{0, 1, 0, 1}));  // invert
  EXPECT_EQ(ids_of({"byte_level 1 0"}, "ab"), (V{26, 27}));                 // add_prefix_space
  const std::string bad = test::error_of([&] { ids_of({"split isolated 0"}, "x"); });
  EXPECT_NE(bad.find("has no regex"), std::string::npos) << bad;
  EXPECT_NE(test::error_of([&] { ids_of({"words 1"}, "x"); }).find("expected split, digits or byte_level"),
            std::string::npos);
}

}  // namespace
}  // namespace navee::hf
