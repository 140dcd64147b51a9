#pragma once
// SentencePiece (BPE-style) segmentation of one text fragment, as llama.cpp's SPM tokenizer does it.

#include "model/tokenizer_vocab.hpp"

#include <cstdint>
#include <string_view>
#include <vector>

namespace navee::tokenizer_detail {

// `text` is already escaped (spaces are U+2581, the optional leading space included). Appends the ids of
// its pieces to `out`. Characters that no piece covers become byte tokens, or `unk` when the vocabulary
// has no token for that byte either. Never fails: invalid UTF-8 is cut into single bytes.
void spm_segment(const Vocabulary& vocab, std::string_view text, int32_t unk, std::vector<int32_t>& out);

}  // namespace navee::tokenizer_detail
