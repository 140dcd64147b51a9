// The demo vocabulary through a generated tiny-llava GGUF: the tokenizer built from the file encodes the
// LLaVA prompts with whole-word pieces, round-trips any text, falls back to bytes for characters it has
// no piece for, and gives every shipped answer its own first token.

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/demo_vocabulary.hpp>
#include <navee/model/prompt_template.hpp>
#include <navee/model/random_llama.hpp>
#include <navee/model/tokenizer.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace {

using navee::Tokenizer;
using navee::TokenType;

constexpr const char* kMark = "\xE2\x96\x81";  // U+2581

// One generated tiny-llava file and its tokenizer for the whole suite (generating it is cheap, but there
// is no reason to do it per test).
class DemoVocabulary : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new navee::test::TempDir();
    const auto path = *dir_ / "tiny-llava.gguf";
    navee::write_random_llama(path, navee::random_llama_preset("tiny-llava"));
    file_ = new std::shared_ptr<const navee::gguf::Reader>(navee::gguf::Reader::open(path));
    tokenizer_ = new Tokenizer(Tokenizer::from_gguf(**file_));
  }
  static void TearDownTestSuite() {
    delete tokenizer_;
    delete file_;
    delete dir_;
  }

  static const Tokenizer& tok() { return *tokenizer_; }
  static const navee::gguf::Reader& file() { return **file_; }

  static std::vector<std::string> pieces(const std::vector<int32_t>& ids) {
    std::vector<std::string> out;
    for (const int32_t id : ids) out.push_back(tok().piece(id));
    return out;
  }
  // How an answer continues the prompt: leading space, no BOS (as task scoring encodes it).
  static std::vector<int32_t> answer_tokens(const std::string& answer) {
    Tokenizer::EncodeOptions o;
    o.add_bos = false;
    o.add_space_prefix = true;
    return tok().encode(answer, o);
  }

 private:
  static inline navee::test::TempDir* dir_ = nullptr;
  static inline std::shared_ptr<const navee::gguf::Reader>* file_ = nullptr;
  static inline Tokenizer* tokenizer_ = nullptr;
};

std::string w(const char* word) { return std::string(kMark) + word; }

TEST_F(DemoVocabulary, FileHasLlamaLayoutAndEmbeddingsFollowTheVocabulary) {
  const auto v = navee::demo_vocabulary();
  EXPECT_EQ(tok().n_vocab(), v.size());
  EXPECT_EQ(navee::random_llama_preset("tiny-llava").n_vocab, v.size());
  EXPECT_EQ(tok().piece(0), "<unk>");
  EXPECT_EQ(tok().piece(1), "<s>");
  EXPECT_EQ(tok().piece(2), "</s>");
  EXPECT_EQ(tok().bos_id(), 1);
  EXPECT_EQ(tok().eos_id(), 2);
  EXPECT_EQ(tok().unk_id(), 0);
  EXPECT_EQ(tok().token_type(1), TokenType::Control);
  EXPECT_EQ(tok().piece(3), "<0x00>");
  EXPECT_EQ(tok().piece(258), "<0xFF>");
  for (int32_t id = 3; id <= 258; ++id) ASSERT_EQ(tok().token_type(id), TokenType::Byte) << id;

  for (const char* name : {"token_embd.weight", "output.weight"}) {
    const auto& t = file().require_tensor(name);
    ASSERT_EQ(t.ne.size(), 2u) << name;
    EXPECT_EQ(t.ne[0], 128) << name;
    EXPECT_EQ(t.ne[1], v.size()) << name;
  }
  EXPECT_EQ(file().get_int("llama.block_count").value_or(-1), 8);
}

TEST_F(DemoVocabulary, IsDeterministicAndHasNoDuplicatePieces) {
  const auto a = navee::demo_vocabulary(), b = navee::demo_vocabulary();
  EXPECT_EQ(a.pieces, b.pieces);
  EXPECT_EQ(a.scores, b.scores);
  const std::set<std::string> unique(a.pieces.begin(), a.pieces.end());
  EXPECT_EQ(unique.size(), a.pieces.size());
}

TEST_F(DemoVocabulary, VicunaPromptIsOneWholePiecePerWord) {
  const std::string prompt =
      navee::apply_prompt_template(navee::PromptTemplate::Vicuna, "Is there a pedestrian in this image? Answer yes or no.",
                                   /*with_image=*/false);
  const std::vector<std::string> expected = {
      "<s>", w("A"), w("chat"), w("between"), w("a"), w("curious"), w("human"), w("and"), w("an"),
      w("artificial"), w("intelligence"), w("assistant"), ".", w("The"), w("assistant"), w("gives"),
      w("helpful"), ",", w("detailed"), ",", w("and"), w("polite"), w("answers"), w("to"), w("the"),
      w("human"), "'", "s", w("questions"), ".", w("USER"), ":", w("Is"), w("there"), w("a"), w("pedestrian"),
      w("in"), w("this"), w("image"), "?", w("Answer"), w("yes"), w("or"), w("no"), ".", w("ASSISTANT"), ":"};
  EXPECT_EQ(pieces(tok().encode(prompt)), expected);
}

TEST_F(DemoVocabulary, ImagePromptChunksAndMistralKeepWholeWords) {
  const std::string prompt = navee::apply_prompt_template(
      navee::PromptTemplate::Vicuna, "What colour is the traffic light showing?", /*with_image=*/true);
  const auto chunks = navee::tokenize_prompt(tok(), prompt);
  ASSERT_EQ(chunks.size(), 3u);
  EXPECT_EQ(chunks[1].kind, navee::PromptChunk::Kind::Image);
  // After the image marker comes "\n": a byte token, then the question's first word without a word mark.
  const auto after = pieces(chunks[2].tokens);
  const std::vector<std::string> head = {kMark, "<0x0A>", "What", w("colour"), w("is"), w("the"), w("traffic"),
                                         w("light"), w("showing"), "?", w("ASSISTANT"), ":"};
  EXPECT_EQ(after, head);

  const std::string mistral = navee::apply_prompt_template(navee::PromptTemplate::Mistral, "Is it red?", false);
  const std::vector<std::string> expected = {"<s>", kMark, "[", "INST", "]", w("Is"), w("it"), w("red"), "?",
                                             kMark, "[", "/", "INST", "]"};
  EXPECT_EQ(pieces(tok().encode(mistral)), expected);
}

TEST_F(DemoVocabulary, AnyTextRoundTripsThroughDecode) {
  for (const std::string text :
       {"A chat between a curious human and an artificial intelligence assistant.", "Is the light red, or off?",
        "unknownword qzxv 12345 tabs\tand\nnewlines", "Grüße aus München", "stop at the \xF0\x9F\x9A\xA6 now",
        "  two leading spaces", "{\"json\": [1, 2]}"}) {
    const auto ids = tok().encode(text);
    EXPECT_EQ(tok().decode(ids), text) << text;
  }
}

TEST_F(DemoVocabulary, UnknownCharactersFallBackToBytes) {
  EXPECT_EQ(pieces(answer_tokens("ü")), (std::vector<std::string>{kMark, "<0xC3>", "<0xBC>"}));
  // U+1F6A6 (vertical traffic light) is four UTF-8 bytes, none of them a piece.
  EXPECT_EQ(pieces(answer_tokens("\xF0\x9F\x9A\xA6")),
            (std::vector<std::string>{kMark, "<0xF0>", "<0x9F>", "<0x9A>", "<0xA6>"}));
  for (const int32_t id : answer_tokens("\xF0\x9F\x9A\xA6")) {
    if (tok().piece(id) != kMark) {
      EXPECT_EQ(tok().token_type(id), TokenType::Byte);
    }
  }
  // A word outside the list still encodes, as characters, and never as <unk>.
  for (const int32_t id : tok().encode("zebra")) EXPECT_NE(id, tok().unk_id());
  EXPECT_GT(answer_tokens("zebra").size(), 1u);
}

TEST_F(DemoVocabulary, AnswersAreDistinctSinglePieces) {
  const std::vector<std::vector<std::vector<std::string>>> tasks = {
      {{"Yes", "yes"}, {"No", "no"}},
      {{"Red", "red"}, {"Yellow", "yellow", "Amber"}, {"Green", "green"}, {"Off", "off", "Dark", "dark"}},
  };
  for (const auto& labels : tasks) {
    std::map<int32_t, size_t> label_of_first;
    for (size_t label = 0; label < labels.size(); ++label) {
      for (const std::string& answer : labels[label]) {
        const auto ids = answer_tokens(answer);
        ASSERT_EQ(ids.size(), 1u) << answer;
        EXPECT_EQ(tok().piece(ids[0]), std::string(kMark) + answer);
        const auto [it, inserted] = label_of_first.emplace(ids[0], label);
        EXPECT_TRUE(inserted) << answer << " shares its first token with label " << it->second;
      }
    }
  }
}

// The list must follow the shipped tasks: a word missing here would fall back to characters and make the
// demo's prompts longer than a real vocabulary's (and could merge first answer tokens).
TEST_F(DemoVocabulary, EveryShippedQuestionAndAnswerWordIsOnePiece) {
  const auto tasks_dir = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "config" / "tasks";
  ASSERT_TRUE(std::filesystem::is_directory(tasks_dir)) << tasks_dir;
  int words = 0;
  for (const auto& entry : std::filesystem::directory_iterator(tasks_dir)) {
    if (entry.path().extension() != ".yaml") continue;
    std::ifstream in(entry.path());
    std::string line;
    while (std::getline(in, line)) {
      // `question: "..."` lines and the `answers: [...]` lists; comments are prose and are skipped.
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.erase(hash);
      if (line.find("question:") == std::string::npos && line.find("answers:") == std::string::npos) continue;
      const std::string text = line.substr(line.find(':') + 1);
      std::string word;
      const auto flush = [&] {
        if (word.empty() || word == "answers" || word == "name") return (void)word.clear();
        const auto ids = answer_tokens(word);
        EXPECT_EQ(ids.size(), 1u) << entry.path().filename() << ": '" << word << "' is not one piece";
        ++words;
        word.clear();
      };
      for (const char c : text) {
        if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z')) {
          word += c;
        } else {
          flush();
        }
      }
      flush();
    }
  }
  EXPECT_GT(words, 50);
}

TEST(DemoVocabularySpec, NamesAreChecked) {
  navee::RandomLlamaSpec s;
  EXPECT_THROW(navee::set_random_llama_vocabulary(s, "llama3"), navee::Error);
  navee::set_random_llama_vocabulary(s, "demo");
  EXPECT_EQ(s.vocabulary, navee::RandomVocabulary::Demo);
  EXPECT_EQ(s.n_vocab, navee::demo_vocabulary().size());
  navee::set_random_llama_vocabulary(s, "none");
  EXPECT_EQ(s.vocabulary, navee::RandomVocabulary::None);
  EXPECT_THROW(navee::random_llama_preset("tiny-llava-13b"), navee::Error);
}

}  // namespace
