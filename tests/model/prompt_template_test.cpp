// Multimodal prompt assembly against golden/clip/*/chunks.txt (llama.cpp's and the reference's chunking).

#include "support/shared_data.hpp"

#include <navee/gguf/reader.hpp>
#include <navee/model/prompt_template.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace navee {
namespace {

TEST(PromptTemplate, VicunaWrapsTheUserTextAndPutsTheImageFirst) {
  const auto p = apply_prompt_template(PromptTemplate::Vicuna, "What color is the traffic light?", true);
  EXPECT_EQ(p,
            "A chat between a curious human and an artificial intelligence assistant. The assistant gives helpful, "
            "detailed, and polite answers to the human's questions. USER: <image>\nWhat color is the traffic light? "
            "ASSISTANT:");
  EXPECT_EQ(apply_prompt_template(PromptTemplate::Mistral, "Hi <image> there", true), "[INST] Hi <image> there [/INST]");
  EXPECT_EQ(apply_prompt_template(PromptTemplate::Raw, "x", false), "x");
  EXPECT_EQ(prompt_template_from_name("mistral"), PromptTemplate::Mistral);
  EXPECT_FALSE(prompt_template_from_name("chatml").has_value());
}

TEST(PromptTemplate, ChunksMatchTheGoldenTokenization) {
  NAVEE_REQUIRE_SHARED("golden/clip/llava15-tile336/chunks.txt");
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llava-text-f16.gguf");
  const auto file = gguf::Reader::open(test::shared_path("fixtures/models/tiny-llava-text-f16.gguf"));
  const auto tok = Tokenizer::from_gguf(*file);
  // The golden prompt is the LLaVA-1.5 one: the vicuna system line without its second sentence.
  const std::string prompt =
      "A chat between a curious human and an artificial intelligence assistant. USER: <image>\nWhat color is the "
      "traffic light? ASSISTANT:";
  const auto chunks = tokenize_prompt(tok, prompt);

  std::ifstream in(test::shared_path("golden/clip/llava15-tile336/chunks.txt"));
  std::string line;
  size_t i = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream ls(line);
    std::string kind;
    ls >> kind;
    ASSERT_LT(i, chunks.size());
    if (kind == "image") {
      EXPECT_EQ(chunks[i].kind, PromptChunk::Kind::Image) << "chunk " << i;
    } else {
      std::vector<int32_t> want;
      int32_t v = 0;
      while (ls >> v) want.push_back(v);
      EXPECT_EQ(chunks[i].kind, PromptChunk::Kind::Text) << "chunk " << i;
      EXPECT_EQ(chunks[i].tokens, want) << "chunk " << i;
    }
    ++i;
  }
  EXPECT_EQ(i, chunks.size());
}

}  // namespace
}  // namespace navee
