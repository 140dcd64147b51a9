#pragma once
// A small built-in SentencePiece vocabulary for random-weight models, so that the demo and the tests can
// run the real tokenizer, prompt templates and task scoring end to end on data made at build time.
// The weights of such a model are random, so its answers are meaningless; its tokens are not: the LLaVA
// prompt templates and the shipped task questions and answers tokenise into whole-word pieces, as they
// would with LLaMA's vocabulary, and every other text still encodes (byte fallback) and decodes exactly.
//
// Layout, as LLaMA's: <unk> <s> </s> (ids 0, 1, 2), the 256 byte tokens <0x00>..<0xFF>, "▁" (U+2581),
// single characters, then multi-character pieces ordered by length.

#include <navee/model/tokenizer.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::gguf {
class Writer;
}

namespace navee {

// What the tokenizer.ggml.* metadata of a SentencePiece ("llama") GGUF holds.
struct SentencePieceVocabulary {
  std::vector<std::string> pieces;
  std::vector<float> scores;
  std::vector<TokenType> types;
  int32_t unk_id = 0;
  int32_t bos_id = 1;
  int32_t eos_id = 2;

  int64_t size() const { return static_cast<int64_t>(pieces.size()); }
};

// The words that get whole-word pieces (see demo_vocabulary_words.cpp for where they come from).
std::span<const std::string_view> demo_vocabulary_words();

// The demo vocabulary: deterministic (the same pieces and ids on every machine and run).
SentencePieceVocabulary demo_vocabulary();

// Sets tokenizer.ggml.model ("llama"), tokens, scores, token_type and the bos/eos/unk ids.
void set_tokenizer_metadata(gguf::Writer& writer, const SentencePieceVocabulary& vocabulary);

}  // namespace navee
