// Tokenizer: encoding (escape whitespace, optional leading space, SentencePiece segmentation, BOS/EOS)
// and decoding (pieces back to text). Loading from GGUF lives in tokenizer_gguf.cpp.

#include <navee/model/tokenizer.hpp>

#include "model/tokenizer_bpe.hpp"
#include "model/tokenizer_spm.hpp"
#include "model/tokenizer_vocab.hpp"

#include <navee/core/error.hpp>

namespace navee {
namespace {

constexpr std::string_view kSpaceMark = "\xE2\x96\x81";  // U+2581, SentencePiece's visible space

// SentencePiece escapes only the ASCII space; tabs and newlines stay themselves (and become byte tokens).
std::string escape_spaces(std::string_view text, bool add_space_prefix) {
  std::string out;
  out.reserve(text.size() + 16);  // each space grows by two bytes; most texts have few
  if (add_space_prefix) out += kSpaceMark;
  for (const char c : text) {
    if (c == ' ') {
      out += kSpaceMark;
    } else {
      out += c;
    }
  }
  return out;
}

void append_unescaped(std::string_view piece, std::string& out) {
  size_t pos = 0;
  while (pos < piece.size()) {
    const size_t mark = piece.find(kSpaceMark, pos);
    if (mark == std::string_view::npos) {
      out.append(piece.substr(pos));
      break;
    }
    out.append(piece.substr(pos, mark - pos));
    out += ' ';
    pos = mark + kSpaceMark.size();
  }
}

// A stretch of the input: either text still to segment or a user-defined token already matched.
struct Fragment {
  std::string_view text;
  int32_t token = -1;
};

// Cuts the text at every occurrence of the given pieces, longest first, as llama.cpp's
// tokenizer_st_partition does. SentencePiece passes the user-defined pieces (special-token parsing off:
// control and unknown pieces stay text); byte-level BPE passes control and user-defined ones, because
// Hugging Face matches every added token whole.
std::vector<Fragment> split_special(const tokenizer_detail::Vocabulary& vocab, const std::vector<int32_t>& longest_first,
                                    std::string_view text) {
  std::vector<Fragment> fragments;
  if (!text.empty()) fragments.push_back({text, -1});
  for (const int32_t id : longest_first) {
    const std::string_view piece = vocab.pieces[static_cast<size_t>(id)];
    std::vector<Fragment> next;
    for (const Fragment& f : fragments) {
      if (f.token >= 0) {
        next.push_back(f);
        continue;
      }
      std::string_view rest = f.text;
      for (size_t at = rest.find(piece); at != std::string_view::npos; at = rest.find(piece)) {
        if (at > 0) next.push_back({rest.substr(0, at), -1});
        next.push_back({{}, id});
        rest.remove_prefix(at + piece.size());
      }
      if (!rest.empty()) next.push_back({rest, -1});
    }
    fragments = std::move(next);
  }
  return fragments;
}

}  // namespace

Tokenizer::Tokenizer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Tokenizer::~Tokenizer() = default;
Tokenizer::Tokenizer(Tokenizer&&) noexcept = default;
Tokenizer& Tokenizer::operator=(Tokenizer&&) noexcept = default;

std::vector<int32_t> Tokenizer::encode(std::string_view text, const EncodeOptions& options) const {
  std::vector<int32_t> ids;
  ids.reserve(text.size() / 3 + 4);
  if (options.add_bos) ids.push_back(impl_->bos);
  if (impl_->bpe) {
    // Byte-level BPE has no space prefix: add_space_prefix does not apply.
    for (const Fragment& f : split_special(impl_->vocab, impl_->bpe->specials_longest_first, text)) {
      if (f.token >= 0) ids.push_back(f.token);
      else impl_->bpe->encode_fragment(impl_->vocab, f.text, ids);
    }
    if (options.add_eos) ids.push_back(impl_->eos);
    return ids;
  }
  // Like llama.cpp, an empty text adds nothing, not even the leading space piece; and the space prefix
  // goes on the first text fragment and on every fragment that follows a user-defined token.
  bool after_token = true;
  for (const Fragment& f : split_special(impl_->vocab, impl_->vocab.user_defined_longest_first, text)) {
    if (f.token >= 0) {
      ids.push_back(f.token);
      after_token = true;
      continue;
    }
    const std::string escaped = escape_spaces(f.text, options.add_space_prefix && after_token);
    tokenizer_detail::spm_segment(impl_->vocab, escaped, impl_->unk, ids);
    after_token = false;
  }
  if (options.add_eos) ids.push_back(impl_->eos);
  return ids;
}

std::vector<int32_t> Tokenizer::encode(std::string_view text) const {
  EncodeOptions options;
  options.add_bos = impl_->add_bos;
  options.add_eos = impl_->add_eos;
  options.add_space_prefix = impl_->add_space_prefix;
  return encode(text, options);
}

std::string Tokenizer::decode(std::span<const int32_t> ids, bool strip_leading_space) const {
  std::string out;
  if (impl_->bpe) {
    // Byte-level pieces back to bytes; no prefix space was added, so there is none to strip.
    for (const int32_t id : ids) {
      const TokenType type = token_type(id);
      const std::string& piece = impl_->vocab.pieces[static_cast<size_t>(id)];
      if (type == TokenType::UserDefined) out += piece;
      if (type == TokenType::Normal) tokenizer_detail::append_byte_level_decoded(piece, out);
    }
    return out;
  }
  bool strip_pending = strip_leading_space;
  for (const int32_t id : ids) {
    const size_t before = out.size();
    switch (token_type(id)) {
      case TokenType::Normal:
        append_unescaped(impl_->vocab.pieces[static_cast<size_t>(id)], out);
        break;
      case TokenType::UserDefined:  // llama.cpp copies these verbatim
        out += impl_->vocab.pieces[static_cast<size_t>(id)];
        break;
      case TokenType::Byte:
        out += static_cast<char>(impl_->vocab.byte_values[static_cast<size_t>(id)]);
        break;
      case TokenType::Control:
      case TokenType::Unknown:
      case TokenType::Unused:
        break;  // not text (llama.cpp renders them only when asked for special tokens)
    }
    // The prefix space belongs to the first piece that produced text (BOS produces none).
    if (strip_pending && out.size() > before) {
      if (out[before] == ' ') out.erase(before, 1);
      strip_pending = false;
    }
  }
  return out;
}

const std::string& Tokenizer::piece(int32_t id) const {
  if (id < 0 || id >= impl_->vocab.size()) fail("token id {} is out of range (vocabulary of {})", id, n_vocab());
  return impl_->vocab.pieces[static_cast<size_t>(id)];
}

TokenType Tokenizer::token_type(int32_t id) const {
  if (id < 0 || id >= impl_->vocab.size()) fail("token id {} is out of range (vocabulary of {})", id, n_vocab());
  return impl_->vocab.types[static_cast<size_t>(id)];
}

int32_t Tokenizer::n_vocab() const { return impl_->vocab.size(); }
int32_t Tokenizer::bos_id() const { return impl_->bos; }
int32_t Tokenizer::eos_id() const { return impl_->eos; }
int32_t Tokenizer::unk_id() const { return impl_->unk; }
int32_t Tokenizer::pad_id() const { return impl_->pad; }
bool Tokenizer::add_bos_default() const { return impl_->add_bos; }
bool Tokenizer::add_eos_default() const { return impl_->add_eos; }
bool Tokenizer::add_space_prefix_default() const { return impl_->add_space_prefix; }

}  // namespace navee
