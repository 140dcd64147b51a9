#pragma once
// Tokenizer built from GGUF metadata, of either model llama.cpp stores:
// - "llama" (SentencePiece): tokenizer.ggml.tokens / scores / token_type, bos/eos/unk/pad ids, add_bos/
//   add_eos flags and add_space_prefix. Matches SentencePiece and llama.cpp: whitespace becomes U+2581, the
//   text gets a leading space piece, merges follow the piece scores, unknown bytes fall back to <0xNN>.
// - "gpt2" (byte-level BPE: DeepSeek, LLaMA-3, ...): tokens, token_type, merges by rank; the pre-tokenizer
//   from navee.tokenizer.pre_steps (written by navee convert: tokenizer.json's exact sequence) or from
//   llama.cpp's tokenizer.ggml.pre name; control and user-defined tokens are matched whole in the text
//   first, as Hugging Face matches added tokens. Matches Hugging Face tokenizers' encode(text,
//   add_special_tokens=False) plus BOS/EOS as the flags say; no space prefix.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::gguf {
class Reader;
}

namespace navee {

enum class TokenType : int32_t { Normal = 1, Unknown = 2, Control = 3, UserDefined = 4, Unused = 5, Byte = 6 };

class Tokenizer {
 public:
  // Throws navee::Error naming the GGUF file and key when the vocabulary is missing or inconsistent
  // (for example a scores array whose length differs from the tokens array, a merge naming no token, a
  // pre-tokenizer regex that does not compile), or the model is neither "llama" nor "gpt2".
  static Tokenizer from_gguf(const gguf::Reader& file);

  struct EncodeOptions {
    bool add_bos = true;            // callers pass add_bos_default() for "as the model says"
    bool add_space_prefix = true;   // SentencePiece's leading space; per chunk for multimodal prompts
    bool add_eos = false;           // callers pass add_eos_default() for "as the model says"
  };
  std::vector<int32_t> encode(std::string_view text, const EncodeOptions& options) const;
  std::vector<int32_t> encode(std::string_view text) const;  // model defaults

  // Concatenated pieces with U+2581 turned into spaces, byte tokens turned into bytes, control tokens
  // dropped; strip_leading_space removes the space that the first piece's prefix adds. Byte-level BPE:
  // pieces mapped back to their bytes (no prefix space to strip).
  std::string decode(std::span<const int32_t> ids, bool strip_leading_space = true) const;
  const std::string& piece(int32_t id) const;  // raw piece text; throws for an id out of range

  int32_t n_vocab() const;
  int32_t bos_id() const;
  int32_t eos_id() const;
  int32_t unk_id() const;
  int32_t pad_id() const;  // -1 when the model names no padding token
  bool add_bos_default() const;
  bool add_eos_default() const;
  bool add_space_prefix_default() const;
  TokenType token_type(int32_t id) const;

  ~Tokenizer();
  Tokenizer(Tokenizer&&) noexcept;
  Tokenizer& operator=(Tokenizer&&) noexcept;

 private:
  struct Impl;
  explicit Tokenizer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace navee
