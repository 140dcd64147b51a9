// Byte-level BPE merges over one pre-token, as Hugging Face's BPE model does them: start from one symbol
// per character of the byte-level text, repeatedly merge the adjacent pair of lowest merge rank (the
// leftmost of equal ranks), look the symbols up in the vocabulary.

#include "model/tokenizer_bpe.hpp"

#include <limits>

namespace navee::tokenizer_detail {
namespace {

uint64_t pair_key(int32_t a, int32_t b) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

// Length of the UTF-8 sequence starting with byte c (1 for anything that does not start one).
size_t utf8_len(unsigned char c) {
  if (c >= 0xF0 && c < 0xF8) return 4;
  if (c >= 0xE0) return c < 0xF0 ? 3 : 1;
  if (c >= 0xC0) return 2;
  return 1;
}

}  // namespace

void BpeModel::encode_fragment(const Vocabulary& vocab, std::string_view text, std::vector<int32_t>& out) const {
  for (const std::string& piece : pre->split(text)) {
    if (ignore_merges) {
      if (const auto id = vocab.find(piece)) {
        out.push_back(*id);
        continue;
      }
    }
    // One symbol per character. A character the vocabulary lacks is dropped, as Hugging Face does for a
    // BPE model without an unknown token (with the full byte alphabet in the vocabulary it never happens).
    std::vector<int32_t> symbols;
    for (size_t i = 0; i < piece.size();) {
      const size_t len = std::min(utf8_len(static_cast<unsigned char>(piece[i])), piece.size() - i);
      if (const auto id = vocab.find(std::string_view(piece).substr(i, len))) symbols.push_back(*id);
      i += len;
    }
    while (symbols.size() > 1) {
      int32_t best_rank = std::numeric_limits<int32_t>::max();
      size_t best = 0;
      int32_t best_id = -1;
      for (size_t i = 0; i + 1 < symbols.size(); ++i) {
        const auto it = merges.find(pair_key(symbols[i], symbols[i + 1]));
        if (it != merges.end() && it->second.rank < best_rank) {
          best_rank = it->second.rank;
          best = i;
          best_id = it->second.id;
        }
      }
      if (best_id < 0) break;
      symbols[best] = best_id;
      symbols.erase(symbols.begin() + static_cast<std::ptrdiff_t>(best) + 1);
    }
    out.insert(out.end(), symbols.begin(), symbols.end());
  }
}

}  // namespace navee::tokenizer_detail
