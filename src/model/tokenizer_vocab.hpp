#pragma once
// The SentencePiece vocabulary as the tokenizer uses it: pieces, merge scores, token types, a piece -> id
// index and the ids of the 256 byte-fallback tokens. Internal to navee_model.

#include <navee/model/tokenizer.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace navee::tokenizer_detail {

// Hashes std::string and std::string_view alike, so look-ups of a piece need no temporary string.
struct PieceHash {
  using is_transparent = void;
  size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
};

struct Vocabulary {
  std::vector<std::string> pieces;
  std::vector<float> scores;
  std::vector<TokenType> types;
  std::unordered_map<std::string, int32_t, PieceHash, std::equal_to<>> index;
  // Byte b encodes as byte_ids[b] when the piece "<0xNN>" (or, failing that, the one-byte piece) exists.
  std::array<std::optional<int32_t>, 256> byte_ids{};
  // For byte tokens: the byte their "<0xNN>" text stands for (decoding).
  std::vector<uint8_t> byte_values;
  // User-defined pieces, longest first: llama.cpp matches these in the raw text before segmentation,
  // even when special-token text is otherwise left literal.
  std::vector<int32_t> user_defined_longest_first;

  int32_t size() const { return static_cast<int32_t>(pieces.size()); }
  std::optional<int32_t> find(std::string_view piece) const {
    const auto it = index.find(piece);
    if (it == index.end()) return std::nullopt;
    return it->second;
  }
};

// Parses "<0xNN>" (two hex digits, either case). nullopt for anything else.
std::optional<uint8_t> parse_byte_piece(std::string_view piece);

// Fills index, byte_ids and byte_values from pieces/types. `where` names the source for errors.
void index_vocabulary(Vocabulary& vocab, std::string_view where);

struct BpeModel;  // tokenizer_bpe.hpp

}  // namespace navee::tokenizer_detail

namespace navee {

struct Tokenizer::Impl {
  tokenizer_detail::Vocabulary vocab;
  int32_t bos = 1;
  int32_t eos = 2;
  int32_t unk = 0;
  int32_t pad = -1;  // -1: the model names none
  bool add_bos = true;
  bool add_eos = false;
  bool add_space_prefix = true;
  // Set for byte-level BPE vocabularies (tokenizer.ggml.model "gpt2"); SentencePiece otherwise.
  std::shared_ptr<const tokenizer_detail::BpeModel> bpe;
};

}  // namespace navee
