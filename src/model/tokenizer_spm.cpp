// SentencePiece segmentation the way llama.cpp's llm_tokenizer_spm does it, so that ids agree with the
// GGUF ecosystem bit for bit:
//   1. cut the text into UTF-8 characters (a malformed lead byte still claims its length, clipped at the
//      end of the text; stray continuation bytes stand alone);
//   2. repeatedly merge the adjacent pair whose concatenation is a piece with the highest score, the
//      leftmost pair first among equal scores;
//   3. emit each remaining symbol's piece, or its bytes as byte tokens when it is not a piece.
// llama.cpp also keeps a table to undo merges in step 3; every merged symbol is a piece by construction,
// so that table never changes the result and is left out here.

#include "model/tokenizer_spm.hpp"

#include <algorithm>
#include <cstddef>
#include <queue>

namespace navee::tokenizer_detail {
namespace {

// Length of the UTF-8 sequence a lead byte announces (continuation and invalid bytes count as 1).
size_t utf8_sequence_length(unsigned char lead) {
  static constexpr unsigned char kByHighNibble[16] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 3, 4};
  return kByHighNibble[lead >> 4];
}

struct Symbol {
  int prev = -1;
  int next = -1;
  size_t offset = 0;
  size_t length = 0;  // bytes; 0 once merged into its left neighbour
};

struct Candidate {
  int left = 0;
  int right = 0;
  float score = 0.0f;
  size_t length = 0;  // bytes of the merged piece, to recognise candidates made stale by other merges
};

// Orders the queue: highest score on top, and among equal scores the leftmost pair.
struct LowerPriority {
  bool operator()(const Candidate& a, const Candidate& b) const {
    return a.score < b.score || (a.score == b.score && a.left > b.left);
  }
};

class Segmenter {
 public:
  Segmenter(const Vocabulary& vocab, std::string_view text) : vocab_(vocab), text_(text) {}

  void run(int32_t unk, std::vector<int32_t>& out) {
    split_characters();
    for (int i = 1; i < static_cast<int>(symbols_.size()); ++i) propose(i - 1, i);
    while (!queue_.empty()) {
      const Candidate c = queue_.top();
      queue_.pop();
      merge(c);
    }
    for (int i = symbols_.empty() ? -1 : 0; i != -1; i = symbols_[static_cast<size_t>(i)].next) {
      emit(symbols_[static_cast<size_t>(i)], unk, out);
    }
  }

 private:
  void split_characters() {
    size_t offset = 0;
    while (offset < text_.size()) {
      const size_t length =
          std::min(text_.size() - offset, utf8_sequence_length(static_cast<unsigned char>(text_[offset])));
      const int index = static_cast<int>(symbols_.size());
      symbols_.push_back({index - 1, offset + length == text_.size() ? -1 : index + 1, offset, length});
      offset += length;
    }
  }

  std::string_view text_of(const Symbol& s) const { return text_.substr(s.offset, s.length); }

  void propose(int left, int right) {
    if (left == -1 || right == -1) return;
    const Symbol& l = symbols_[static_cast<size_t>(left)];
    const Symbol& r = symbols_[static_cast<size_t>(right)];
    // Neighbours are contiguous in the text, so their concatenation is a substring.
    const auto id = vocab_.find(text_.substr(l.offset, l.length + r.length));
    if (!id) return;
    queue_.push({left, right, vocab_.scores[static_cast<size_t>(*id)], l.length + r.length});
  }

  void merge(const Candidate& c) {
    Symbol& left = symbols_[static_cast<size_t>(c.left)];
    Symbol& right = symbols_[static_cast<size_t>(c.right)];
    // Symbols only grow or vanish, so unchanged lengths mean the pair is still the one proposed.
    if (left.length == 0 || right.length == 0 || left.length + right.length != c.length) return;
    left.length += right.length;
    right.length = 0;
    left.next = right.next;
    if (right.next >= 0) symbols_[static_cast<size_t>(right.next)].prev = c.left;
    propose(left.prev, c.left);
    propose(c.left, left.next);
  }

  void emit(const Symbol& s, int32_t unk, std::vector<int32_t>& out) const {
    const std::string_view piece = text_of(s);
    if (const auto id = vocab_.find(piece)) {
      out.push_back(*id);
      return;
    }
    for (const char ch : piece) {
      const auto byte_id = vocab_.byte_ids[static_cast<unsigned char>(ch)];
      out.push_back(byte_id ? *byte_id : unk);
    }
  }

  const Vocabulary& vocab_;
  std::string_view text_;
  std::vector<Symbol> symbols_;
  std::priority_queue<Candidate, std::vector<Candidate>, LowerPriority> queue_;
};

}  // namespace

void spm_segment(const Vocabulary& vocab, std::string_view text, int32_t unk, std::vector<int32_t>& out) {
  Segmenter(vocab, text).run(unk, out);
}

}  // namespace navee::tokenizer_detail
