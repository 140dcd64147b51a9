// Index of a SentencePiece vocabulary: piece -> id, and which token each of the 256 bytes falls back to.

#include "model/tokenizer_vocab.hpp"

#include <navee/core/error.hpp>

#include <fmt/format.h>

#include <algorithm>

namespace navee::tokenizer_detail {
namespace {

std::optional<int> hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return std::nullopt;
}

}  // namespace

std::optional<uint8_t> parse_byte_piece(std::string_view piece) {
  if (piece.size() != 6 || !piece.starts_with("<0x") || piece.back() != '>') return std::nullopt;
  const auto hi = hex_digit(piece[3]);
  const auto lo = hex_digit(piece[4]);
  if (!hi || !lo) return std::nullopt;
  return static_cast<uint8_t>(*hi * 16 + *lo);
}

void index_vocabulary(Vocabulary& vocab, std::string_view where) {
  vocab.index.clear();
  vocab.index.reserve(vocab.pieces.size());
  // A later duplicate wins, as in llama.cpp (real vocabularies have none).
  for (size_t i = 0; i < vocab.pieces.size(); ++i) vocab.index[vocab.pieces[i]] = static_cast<int32_t>(i);

  vocab.byte_values.assign(vocab.pieces.size(), 0);
  for (size_t i = 0; i < vocab.pieces.size(); ++i) {
    if (vocab.types[i] != TokenType::Byte) continue;
    const auto value = parse_byte_piece(vocab.pieces[i]);
    if (!value) {
      fail("{}: token {} has type byte but its text '{}' is not of the form <0xNN>", where, i, vocab.pieces[i]);
    }
    vocab.byte_values[i] = *value;
  }

  vocab.user_defined_longest_first.clear();
  for (size_t i = 0; i < vocab.pieces.size(); ++i) {
    if (vocab.types[i] == TokenType::UserDefined && !vocab.pieces[i].empty()) {
      vocab.user_defined_longest_first.push_back(static_cast<int32_t>(i));
    }
  }
  std::stable_sort(vocab.user_defined_longest_first.begin(), vocab.user_defined_longest_first.end(),
                   [&](int32_t a, int32_t b) {
                     return vocab.pieces[static_cast<size_t>(a)].size() > vocab.pieces[static_cast<size_t>(b)].size();
                   });

  for (int b = 0; b < 256; ++b) {
    // llama.cpp looks for "<0xNN>" (upper-case hex) and then for the one-byte piece itself.
    auto id = vocab.find(fmt::format("<0x{:02X}>", b));
    if (!id) id = vocab.find(std::string(1, static_cast<char>(b)));
    vocab.byte_ids[static_cast<size_t>(b)] = id;
  }
}

}  // namespace navee::tokenizer_detail
