// The demo vocabulary: LLaMA's special and byte tokens, single characters and whole-word pieces for the
// words of demo_vocabulary_words.cpp, with scores that make the SentencePiece segmentation end in one
// piece per known word.
//
// Why every prefix of a word is a piece too: SentencePiece's BPE-style segmentation (tokenizer_spm.cpp)
// only ever merges two adjacent symbols whose concatenation is itself a piece, so "▁yes" is reached only
// through "▁y" and "▁ye". With all prefixes present, the symbol that starts at a word's "▁" can always
// take in its right neighbour (their concatenation is a longer prefix), so a known word always ends as
// one piece whatever other merges happen inside it. The word-mark-free forms ("Is" after the "\n" that
// follows LLaVA's <image>, "INST" inside "[INST]") get the same prefix chains.

#include <navee/model/demo_vocabulary.hpp>

#include <navee/gguf/value.hpp>
#include <navee/gguf/writer.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <set>
#include <utility>

namespace navee {
namespace {

constexpr std::string_view kWordMark = "\xE2\x96\x81";  // U+2581, SentencePiece's visible space

size_t utf8_length(unsigned char lead) {
  if (lead >= 0xF0) return 4;
  if (lead >= 0xE0) return 3;
  if (lead >= 0xC0) return 2;
  return 1;
}

// The byte offsets after each UTF-8 character of `s` (so s.substr(0, ends[k]) is the first k+1 characters).
std::vector<size_t> character_ends(std::string_view s) {
  std::vector<size_t> ends;
  for (size_t at = 0; at < s.size();) {
    at = std::min(s.size(), at + utf8_length(static_cast<unsigned char>(s[at])));
    ends.push_back(at);
  }
  return ends;
}

std::string capitalised(std::string_view word) {
  std::string w(word);
  if (!w.empty() && w[0] >= 'a' && w[0] <= 'z') w[0] = static_cast<char>(w[0] - 'a' + 'A');
  return w;
}

// Every prefix of `text` of two characters or more.
void add_prefixes(std::string_view text, std::set<std::string>& out) {
  const auto ends = character_ends(text);
  for (size_t k = 1; k < ends.size(); ++k) out.emplace(text.substr(0, ends[k]));
}

void add(SentencePieceVocabulary& v, std::string piece, float score, TokenType type) {
  v.pieces.push_back(std::move(piece));
  v.scores.push_back(score);
  v.types.push_back(type);
}

template <typename T, typename Convert>
gguf::Value array_of(gguf::ValueType type, const std::vector<T>& items, Convert convert) {
  gguf::Array a{type, {}};
  a.items.reserve(items.size());
  for (const T& item : items) a.items.push_back(gguf::Value{convert(item)});
  return gguf::Value{std::move(a)};
}

}  // namespace

SentencePieceVocabulary demo_vocabulary() {
  SentencePieceVocabulary v;
  add(v, "<unk>", 0.0f, TokenType::Unknown);
  add(v, "<s>", 0.0f, TokenType::Control);
  add(v, "</s>", 0.0f, TokenType::Control);
  for (int b = 0; b < 256; ++b) add(v, fmt::format("<0x{:02X}>", b), 0.0f, TokenType::Byte);

  // Single characters: the word mark and printable ASCII. They are never merge results, so their score
  // only has to stay below every longer piece's.
  add(v, std::string(kWordMark), 1.0f, TokenType::Normal);
  for (char c = '!'; c <= '~'; ++c) add(v, std::string(1, c), 1.0f, TokenType::Normal);

  std::set<std::string> multi;
  for (const std::string_view word : demo_vocabulary_words()) {
    for (const std::string& form : {std::string(word), capitalised(word)}) {
      add_prefixes(std::string(kWordMark) + form, multi);
      add_prefixes(form, multi);
    }
  }
  // Shorter pieces first (as merges build them), then by text: ids do not depend on the list's order.
  std::vector<std::pair<size_t, std::string>> ordered;
  ordered.reserve(multi.size());
  for (const std::string& piece : multi) ordered.emplace_back(character_ends(piece).size(), piece);
  std::sort(ordered.begin(), ordered.end());
  // A piece outranks its parts: the score is its length in characters.
  for (auto& [length, piece] : ordered) add(v, std::move(piece), static_cast<float>(length), TokenType::Normal);
  return v;
}

void set_tokenizer_metadata(gguf::Writer& w, const SentencePieceVocabulary& v) {
  w.set_string("tokenizer.ggml.model", "llama");
  w.set("tokenizer.ggml.tokens", array_of(gguf::ValueType::STRING, v.pieces, [](const std::string& s) { return s; }));
  w.set("tokenizer.ggml.scores", array_of(gguf::ValueType::FLOAT32, v.scores, [](float s) { return s; }));
  w.set("tokenizer.ggml.token_type",
        array_of(gguf::ValueType::INT32, v.types, [](TokenType t) { return static_cast<int32_t>(t); }));
  w.set_u32("tokenizer.ggml.bos_token_id", static_cast<uint32_t>(v.bos_id));
  w.set_u32("tokenizer.ggml.eos_token_id", static_cast<uint32_t>(v.eos_id));
  w.set_u32("tokenizer.ggml.unknown_token_id", static_cast<uint32_t>(v.unk_id));
  w.set_bool("tokenizer.ggml.add_bos_token", true);
  w.set_bool("tokenizer.ggml.add_eos_token", false);
}

}  // namespace navee
