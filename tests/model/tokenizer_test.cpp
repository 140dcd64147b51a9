// Tokenizer: the LLaMA-2 golden cases on the real 32000-piece vocabulary, round trips, byte fallback,
// merge order on small hand-made vocabularies, and the errors for inconsistent GGUF metadata.

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>
#include <navee/model/tokenizer.hpp>

#include "support/fixture_paths.hpp"
#include "support/shared_data.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace {

using navee::Tokenizer;
using navee::TokenType;
using navee::gguf::Array;
using navee::gguf::Value;
using navee::gguf::ValueType;

using navee::test::kTextModel;
constexpr const char* kCases = "golden/tokenizer/llama2-spm-cases.json";

struct GoldenCase {
  std::string text;
  std::vector<int32_t> ids;
};

std::vector<GoldenCase> load_cases() {
  std::ifstream in(navee::test::shared_path(kCases));
  const auto json = nlohmann::json::parse(in);
  std::vector<GoldenCase> cases;
  for (const auto& c : json) cases.push_back({c.at("text").get<std::string>(), c.at("ids").get<std::vector<int32_t>>()});
  return cases;
}

Tokenizer llama2_tokenizer() {
  const auto file = navee::gguf::Reader::open(navee::test::shared_path(kTextModel));
  return Tokenizer::from_gguf(*file);
}

std::string describe(const std::vector<int32_t>& ids) {
  std::string s;
  for (const int32_t id : ids) s += std::to_string(id) + " ";
  return s;
}

// ---- golden data on the real vocabulary --------------------------------------------------------------

TEST(TokenizerGolden, EveryLlama2CaseMatchesWithBos) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  NAVEE_REQUIRE_SHARED(kCases);
  const Tokenizer tok = llama2_tokenizer();
  const auto cases = load_cases();
  ASSERT_EQ(cases.size(), 25u);
  for (const auto& c : cases) {
    EXPECT_EQ(tok.encode(c.text), c.ids) << "text: '" << c.text << "' got " << describe(tok.encode(c.text));
  }
}

TEST(TokenizerGolden, WithoutBosIsTheSameIdsMinusTheFirst) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  NAVEE_REQUIRE_SHARED(kCases);
  const Tokenizer tok = llama2_tokenizer();
  for (const auto& c : load_cases()) {
    const std::vector<int32_t> expected(c.ids.begin() + 1, c.ids.end());
    EXPECT_EQ(tok.encode(c.text, {.add_bos = false, .add_space_prefix = true}), expected) << c.text;
  }
}

TEST(TokenizerGolden, DecodeOfEncodeGivesTheTextBack) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  NAVEE_REQUIRE_SHARED(kCases);
  const Tokenizer tok = llama2_tokenizer();
  // SentencePiece without normalisation is lossless on these texts: every byte is a piece or a byte token.
  for (const auto& c : load_cases()) EXPECT_EQ(tok.decode(c.ids), c.text);
}

TEST(TokenizerGolden, ModelFlagsAndSpecialIds) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  EXPECT_EQ(tok.n_vocab(), 32000);
  EXPECT_EQ(tok.bos_id(), 1);
  EXPECT_EQ(tok.eos_id(), 2);
  EXPECT_EQ(tok.unk_id(), 0);
  EXPECT_EQ(tok.pad_id(), -1);
  EXPECT_TRUE(tok.add_bos_default());
  EXPECT_FALSE(tok.add_eos_default());
  EXPECT_TRUE(tok.add_space_prefix_default());
  EXPECT_EQ(tok.piece(1), "<s>");
  EXPECT_EQ(tok.token_type(1), TokenType::Control);
  EXPECT_EQ(tok.token_type(3), TokenType::Byte);
  EXPECT_EQ(tok.piece(15043), "\xE2\x96\x81Hello");
  EXPECT_THROW((void)tok.piece(32000), navee::Error);
  EXPECT_THROW((void)tok.piece(-1), navee::Error);
}

TEST(TokenizerGolden, EmptyTextIsJustBos) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  EXPECT_EQ(tok.encode(""), std::vector<int32_t>{1});
  EXPECT_TRUE(tok.encode("", {.add_bos = false, .add_space_prefix = true}).empty());
  EXPECT_EQ(tok.encode("", {.add_bos = true, .add_space_prefix = true, .add_eos = true}),
            (std::vector<int32_t>{1, 2}));
}

// LLaMA-2's byte tokens <0x00>..<0xFF> are ids 3..258.
int32_t byte_token(unsigned char b) { return 3 + b; }

TEST(TokenizerGolden, ByteFallbackForEmojiCjkAndControlCharacters) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  // U+1F98C DEER is not a piece: its four UTF-8 bytes become byte tokens after the lone space piece.
  EXPECT_EQ(tok.encode("\xF0\x9F\xA6\x8C"),
            (std::vector<int32_t>{1, 29871, byte_token(0xF0), byte_token(0x9F), byte_token(0xA6), byte_token(0x8C)}));
  // U+706F (lamp) is not a piece in LLaMA-2 either; U+7EA2 (red) is.
  const auto cjk = tok.encode("\xE7\x81\xAF\xE7\xBA\xA2", {.add_bos = false, .add_space_prefix = false});
  EXPECT_EQ(cjk, (std::vector<int32_t>{byte_token(0xE7), byte_token(0x81), byte_token(0xAF), 31869}));
  // Control characters other than space are never escaped: they fall back to their byte.
  EXPECT_EQ(tok.encode("\x01\x7F", {.add_bos = false, .add_space_prefix = false}),
            (std::vector<int32_t>{byte_token(0x01), byte_token(0x7F)}));
  EXPECT_EQ(tok.decode(tok.encode("a\x01\x7F\xF0\x9F\xA6\x8C")), "a\x01\x7F\xF0\x9F\xA6\x8C");
}

TEST(TokenizerGolden, InvalidUtf8NeitherCrashesNorLosesBytes) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  const std::vector<std::string> texts = {
      "\xFF\xFE" "abc def", "truncated \xE4", "\xE4" "ab", "lone \x80\x80 continuation",
      std::string("nul\0byte", 8), "\xF0\x9F", "\xC3",
  };
  for (const auto& text : texts) {
    const auto ids = tok.encode(text);
    for (const int32_t id : ids) {
      ASSERT_GE(id, 0);
      ASSERT_LT(id, tok.n_vocab());
    }
    EXPECT_EQ(tok.decode(ids), text);
  }
}

TEST(TokenizerGolden, InvalidLeadByteSwallowsAFollowingSpaceMarkAsLlamaCppDoes) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  // 0xFF claims a 4-byte character, so it takes 0xFE and the first two bytes of the escaped space (U+2581),
  // and all of them fall back to byte tokens; the lone third byte follows. Same ids as llama.cpp.
  EXPECT_EQ(tok.encode("\xFF\xFE x", {.add_bos = false, .add_space_prefix = false}),
            (std::vector<int32_t>{byte_token(0xFF), byte_token(0xFE), byte_token(0xE2), byte_token(0x96),
                                  byte_token(0x81), tok.encode("x", {.add_bos = false, .add_space_prefix = false})[0]}));
}

TEST(TokenizerGolden, DecodeDropsControlTokensAndStripsOnlyThePrefixSpace) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  const std::vector<int32_t> ids = {1, 15043, 3186, 2};  // <s> ▁Hello ▁world </s>
  EXPECT_EQ(tok.decode(ids), "Hello world");
  EXPECT_EQ(tok.decode(ids, /*strip_leading_space=*/false), " Hello world");
  EXPECT_EQ(tok.decode(std::vector<int32_t>{3186}), "world");
  EXPECT_EQ(tok.decode(std::vector<int32_t>{259, 8236}), "  leading");  // ▁▁ ▁leading: one space is the prefix's
  EXPECT_EQ(tok.decode(std::vector<int32_t>{}), "");
  EXPECT_THROW((void)tok.decode(std::vector<int32_t>{32000}), navee::Error);
}

TEST(TokenizerGolden, NoSpacePrefixOption) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const Tokenizer tok = llama2_tokenizer();
  // "Hello" without the leading space is a different piece than "▁Hello".
  const auto ids = tok.encode("Hello", {.add_bos = false, .add_space_prefix = false});
  ASSERT_FALSE(ids.empty());
  EXPECT_NE(ids.front(), 15043);
  EXPECT_EQ(tok.decode(ids, false), "Hello");
}

// ---- hand-made vocabularies (merge order, defaults, errors) ----------------------------------------

struct VocabSpec {
  std::vector<std::string> pieces;
  std::optional<std::vector<float>> scores;
  std::optional<std::vector<int32_t>> types;
  std::string model = "llama";
};

Value string_array(const std::vector<std::string>& items) {
  Array a{ValueType::STRING, {}};
  for (const auto& s : items) a.items.push_back(Value{s});
  return Value{std::move(a)};
}

Value float_array(const std::vector<float>& items) {
  Array a{ValueType::FLOAT32, {}};
  for (const float f : items) a.items.push_back(Value{f});
  return Value{std::move(a)};
}

Value int_array(const std::vector<int32_t>& items) {
  Array a{ValueType::INT32, {}};
  for (const int32_t i : items) a.items.push_back(Value{i});
  return Value{std::move(a)};
}

// Holds the GGUF image alive for the reader.
struct SmallModel {
  std::vector<std::byte> bytes;
  std::shared_ptr<const navee::gguf::Reader> reader;
};

SmallModel small_model(const VocabSpec& spec, const std::function<void(navee::gguf::Writer&)>& extra = {}) {
  navee::gguf::Writer w;
  w.set_string("general.architecture", "llama");
  w.set_string("tokenizer.ggml.model", spec.model);
  w.set("tokenizer.ggml.tokens", string_array(spec.pieces));
  if (spec.scores) w.set("tokenizer.ggml.scores", float_array(*spec.scores));
  if (spec.types) w.set("tokenizer.ggml.token_type", int_array(*spec.types));
  if (extra) extra(w);
  SmallModel m;
  m.bytes = w.to_bytes();
  m.reader = navee::gguf::Reader::from_bytes(m.bytes, "small.gguf");
  return m;
}

// <unk> <s> </s> then pieces; ▁ is the space mark.
const std::vector<std::string> kAbPieces = {"<unk>", "<s>", "</s>", "\xE2\x96\x81", "a", "b", "ab", "ba"};
const std::vector<int32_t> kAbTypes = {2, 3, 3, 1, 1, 1, 1, 1};

TEST(TokenizerMerges, HigherScoreMergesFirst) {
  const auto m = small_model({kAbPieces, std::vector<float>{0, 0, 0, -1, -1, -1, -2, -1.5f}, kAbTypes});
  const Tokenizer tok = Tokenizer::from_gguf(*m.reader);
  // "▁aba": ba (-1.5) beats ab (-2).
  EXPECT_EQ(tok.encode("aba"), (std::vector<int32_t>{1, 3, 4, 7}));
}

TEST(TokenizerMerges, EqualScoresMergeLeftmostFirst) {
  const auto m = small_model({kAbPieces, std::vector<float>{0, 0, 0, -1, -1, -1, -2, -2}, kAbTypes});
  const Tokenizer tok = Tokenizer::from_gguf(*m.reader);
  EXPECT_EQ(tok.encode("aba"), (std::vector<int32_t>{1, 3, 6, 4}));
  EXPECT_EQ(tok.encode("bab"), (std::vector<int32_t>{1, 3, 7, 5}));
}

TEST(TokenizerMerges, MergesChainIntoLongerPieces) {
  auto pieces = kAbPieces;
  pieces.push_back("aba");
  pieces.push_back("\xE2\x96\x81" "aba");
  const auto m = small_model({pieces, std::vector<float>{0, 0, 0, -1, -1, -1, -2, -3, -4, -5},
                              std::vector<int32_t>{2, 3, 3, 1, 1, 1, 1, 1, 1, 1}});
  const Tokenizer tok = Tokenizer::from_gguf(*m.reader);
  EXPECT_EQ(tok.encode("aba"), (std::vector<int32_t>{1, 9}));
  EXPECT_EQ(tok.decode(tok.encode("aba")), "aba");
}

TEST(TokenizerMerges, CharacterWithoutPieceOrByteTokenBecomesUnknown) {
  const auto m = small_model({kAbPieces, std::nullopt, kAbTypes});
  const Tokenizer tok = Tokenizer::from_gguf(*m.reader);
  // No <0xNN> tokens here: 'c' can only be <unk>, which decodes to nothing.
  EXPECT_EQ(tok.encode("c", {.add_bos = false, .add_space_prefix = false}), std::vector<int32_t>{0});
  EXPECT_EQ(tok.decode(tok.encode("acb")), "ab");
}

TEST(TokenizerMerges, UserDefinedPiecesAreMatchedInTheRawTextControlPiecesAreNot) {
  auto pieces = kAbPieces;
  pieces.push_back("<x>");
  auto types = kAbTypes;
  types.push_back(4);  // user-defined
  const auto m = small_model({pieces, std::nullopt, types});
  const Tokenizer tok = Tokenizer::from_gguf(*m.reader);
  // As llama.cpp: the text after a user-defined token gets its own space prefix.
  EXPECT_EQ(tok.encode("a<x>b"), (std::vector<int32_t>{1, 3, 4, 8, 3, 5}));
  EXPECT_EQ(tok.encode("<x><x>"), (std::vector<int32_t>{1, 8, 8}));
  EXPECT_EQ(tok.decode(tok.encode("a<x>b")), "a<x> b");
  // "<s>" is a control piece: its text stays literal ('<', 's', '>' have no pieces here, so <unk>).
  EXPECT_EQ(tok.encode("<s>", {.add_bos = false, .add_space_prefix = false}), (std::vector<int32_t>{0, 0, 0}));
}

TEST(TokenizerGguf, MissingScoresAndTypesAndIdsTakeLlamaCppDefaults) {
  const auto m = small_model({kAbPieces, std::nullopt, std::nullopt});
  const Tokenizer tok = Tokenizer::from_gguf(*m.reader);
  EXPECT_EQ(tok.token_type(1), TokenType::Normal);  // no types: every piece is normal
  EXPECT_EQ(tok.bos_id(), 1);
  EXPECT_EQ(tok.eos_id(), 2);
  EXPECT_EQ(tok.unk_id(), 0);
  EXPECT_TRUE(tok.add_bos_default());
  EXPECT_FALSE(tok.add_eos_default());
  EXPECT_TRUE(tok.add_space_prefix_default());
}

TEST(TokenizerGguf, FlagsAndIdsComeFromTheFile) {
  const auto m = small_model({kAbPieces, std::nullopt, kAbTypes}, [](navee::gguf::Writer& w) {
    w.set_u32("tokenizer.ggml.bos_token_id", 2);
    w.set_u32("tokenizer.ggml.eos_token_id", 1);
    w.set_u32("tokenizer.ggml.padding_token_id", 0);
    w.set_bool("tokenizer.ggml.add_bos_token", false);
    w.set_bool("tokenizer.ggml.add_eos_token", true);
    w.set_bool("tokenizer.ggml.add_space_prefix", false);
  });
  const Tokenizer tok = Tokenizer::from_gguf(*m.reader);
  EXPECT_EQ(tok.bos_id(), 2);
  EXPECT_EQ(tok.pad_id(), 0);
  EXPECT_FALSE(tok.add_space_prefix_default());
  EXPECT_EQ(tok.encode("ab"), (std::vector<int32_t>{6, 1}));  // no BOS, no ▁, EOS (=1) appended
}

void expect_error(const SmallModel& m, const std::vector<std::string>& fragments) {
  try {
    (void)Tokenizer::from_gguf(*m.reader);
    ADD_FAILURE() << "expected navee::Error";
  } catch (const navee::Error& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

TEST(TokenizerGguf, ScoresOfTheWrongLengthNameTheKey) {
  expect_error(small_model({kAbPieces, std::vector<float>{0, 0}, kAbTypes}),
               {"small.gguf", "tokenizer.ggml.scores", "2", "8"});
}

TEST(TokenizerGguf, TypesOfTheWrongLengthNameTheKey) {
  expect_error(small_model({kAbPieces, std::nullopt, std::vector<int32_t>{1, 1, 1}}),
               {"small.gguf", "tokenizer.ggml.token_type"});
}

TEST(TokenizerGguf, OtherTokenizerModelsAreRefusedByName) {
  auto spec = VocabSpec{kAbPieces, std::nullopt, kAbTypes};
  spec.model = "t5";
  expect_error(small_model(spec), {"small.gguf", "'t5'", "'llama'", "'gpt2'"});
}

TEST(TokenizerGguf, ByteLevelBpeWithoutMergesNamesTheKey) {
  // "gpt2" (byte-level BPE) is read too (tests/hf has its cases); without merges it cannot work.
  auto spec = VocabSpec{kAbPieces, std::nullopt, kAbTypes};
  spec.model = "gpt2";
  expect_error(small_model(spec), {"small.gguf", "tokenizer.ggml.merges", "missing"});
}

TEST(TokenizerGguf, SpecialIdOutsideTheVocabularyIsRefused) {
  expect_error(small_model({kAbPieces, std::nullopt, kAbTypes},
                           [](navee::gguf::Writer& w) { w.set_u32("tokenizer.ggml.bos_token_id", 8); }),
               {"tokenizer.ggml.bos_token_id", "8"});
}

TEST(TokenizerGguf, UnknownTokenTypeAndMalformedByteTokenAreRefused) {
  expect_error(small_model({kAbPieces, std::nullopt, std::vector<int32_t>{2, 3, 3, 1, 1, 9, 1, 1}}),
               {"tokenizer.ggml.token_type", "entry 5"});
  expect_error(small_model({kAbPieces, std::nullopt, std::vector<int32_t>{2, 3, 3, 1, 6, 1, 1, 1}}),
               {"token 4", "<0xNN>"});
}

TEST(TokenizerGguf, MissingVocabularyIsRefused) {
  navee::gguf::Writer w;
  w.set_string("tokenizer.ggml.model", "llama");
  const auto bytes = w.to_bytes();
  const auto reader = navee::gguf::Reader::from_bytes(bytes, "novocab.gguf");
  try {
    (void)Tokenizer::from_gguf(*reader);
    ADD_FAILURE() << "expected navee::Error";
  } catch (const navee::Error& e) {
    EXPECT_NE(std::string(e.what()).find("tokenizer.ggml.tokens"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("novocab.gguf"), std::string::npos) << e.what();
  }
}

}  // namespace
