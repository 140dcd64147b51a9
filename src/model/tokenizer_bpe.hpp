#pragma once
// Byte-level BPE (GPT-2 family: DeepSeek, LLaMA-3, ...): the pre-tokenizer steps of Hugging Face's
// tokenizer.json (Split / Digits / ByteLevel) or, for GGUFs made by llama.cpp, the regexes its
// tokenizer.ggml.pre names; then merges by rank over the GPT-2 byte alphabet. Internal to navee_model.

#include "model/tokenizer_vocab.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace navee::tokenizer_detail {

// GPT-2's bytes_to_unicode: the printable Latin-1 bytes stand for themselves, the other 68 are moved to
// U+0100.. in byte order. Returns the UTF-8 of the character byte b stands for.
const std::string& byte_to_unicode(uint8_t b);
// Inverse: the byte a code point stands for, or -1 when it is not one of the 256.
int unicode_to_byte(uint32_t code_point);
// Appends the bytes a byte-level piece stands for; characters outside the alphabet are copied as they are.
void append_byte_level_decoded(std::string_view piece, std::string& out);

class PreTokenizer {
 public:
  // Steps in the navee.tokenizer.pre_steps form ("split isolated 0 REGEX", "digits 1", "byte_level 0 0").
  // `where` names the source (file and key) for errors (a malformed step, a regex ICU rejects).
  static std::shared_ptr<const PreTokenizer> from_steps(const std::vector<std::string>& steps, const std::string& where);
  // llama.cpp's built-in sequence for a tokenizer.ggml.pre name (deepseek-llm, deepseek-v3, llama-bpe,
  // gpt-2/default); throws naming the name when navee does not know it.
  static std::shared_ptr<const PreTokenizer> from_llama_name(std::string_view pre, const std::string& where);

  // Pieces of `text`, in order, each already in the byte-level alphabet (when a ByteLevel step ran).
  std::vector<std::string> split(std::string_view text) const;

  struct Step;
  ~PreTokenizer();
  PreTokenizer();

 private:
  std::vector<std::unique_ptr<Step>> steps_;
};

struct BpeModel {
  std::shared_ptr<const PreTokenizer> pre;
  // (left id << 32 | right id) -> rank and merged id
  struct Merge {
    int32_t rank;
    int32_t id;
  };
  std::unordered_map<uint64_t, Merge> merges;
  bool ignore_merges = false;  // llama-3: a pre-token found whole in the vocabulary is one token
  // Control and user-defined tokens, longest first: matched whole in the raw text before anything else
  // (Hugging Face matches every added token, special or not).
  std::vector<int32_t> specials_longest_first;

  // Appends the ids of one text fragment (no special tokens in it).
  void encode_fragment(const Vocabulary& vocab, std::string_view text, std::vector<int32_t>& out) const;
};

}  // namespace navee::tokenizer_detail
