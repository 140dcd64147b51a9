// Tokenizer::from_gguf: the vocabulary and flags of a llama.cpp GGUF file (tokenizer.ggml.* keys), with
// llama.cpp's defaults for what a file leaves out, and a clear error for what it gets wrong.

#include <navee/model/tokenizer.hpp>

#include "model/tokenizer_vocab.hpp"

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>

#include <cmath>

namespace navee {
namespace {

constexpr std::string_view kModelKey = "tokenizer.ggml.model";
constexpr std::string_view kTokensKey = "tokenizer.ggml.tokens";
constexpr std::string_view kScoresKey = "tokenizer.ggml.scores";
constexpr std::string_view kTypesKey = "tokenizer.ggml.token_type";

const gguf::Array& require_array_of(const gguf::Reader& file, std::string_view key, size_t expected_length) {
  const gguf::Array* array = file.get_array(key);
  if (array == nullptr) fail("{}: metadata key '{}' is missing", file.display_name(), key);
  if (expected_length != 0 && array->items.size() != expected_length) {
    fail("{}: metadata key '{}' has {} entries, expected {} (one per entry of '{}')", file.display_name(), key,
         array->items.size(), expected_length, kTokensKey);
  }
  return *array;
}

std::vector<std::string> read_pieces(const gguf::Reader& file) {
  const gguf::Array* array = file.get_array(kTokensKey);
  if (array == nullptr) fail("{}: metadata key '{}' is missing (no vocabulary)", file.display_name(), kTokensKey);
  if (array->items.empty()) fail("{}: metadata key '{}' is empty", file.display_name(), kTokensKey);
  if (array->items.size() > static_cast<size_t>(INT32_MAX)) {
    fail("{}: metadata key '{}' has {} entries, more than token ids can number", file.display_name(), kTokensKey,
         array->items.size());
  }
  std::vector<std::string> pieces;
  pieces.reserve(array->items.size());
  for (size_t i = 0; i < array->items.size(); ++i) {
    const std::string* s = array->items[i].as_string();
    if (s == nullptr) {
      fail("{}: metadata key '{}' entry {} is of type {}, expected string", file.display_name(), kTokensKey, i,
           gguf::value_type_name(array->items[i].type()));
    }
    pieces.push_back(*s);
  }
  return pieces;
}

// Missing scores mean 0 for every piece, as in llama.cpp.
std::vector<float> read_scores(const gguf::Reader& file, size_t n) {
  std::vector<float> scores(n, 0.0f);
  if (file.find(kScoresKey) == nullptr) return scores;
  const gguf::Array& array = require_array_of(file, kScoresKey, n);
  for (size_t i = 0; i < n; ++i) {
    const auto v = array.items[i].as_float();
    if (!v || !std::isfinite(*v)) {
      fail("{}: metadata key '{}' entry {} is not a finite number", file.display_name(), kScoresKey, i);
    }
    scores[i] = static_cast<float>(*v);
  }
  return scores;
}

// Missing types mean every piece is normal, as in llama.cpp.
std::vector<TokenType> read_types(const gguf::Reader& file, size_t n) {
  std::vector<TokenType> types(n, TokenType::Normal);
  if (file.find(kTypesKey) == nullptr) return types;
  const gguf::Array& array = require_array_of(file, kTypesKey, n);
  for (size_t i = 0; i < n; ++i) {
    const auto v = array.items[i].as_int();
    if (!v || *v < static_cast<int64_t>(TokenType::Normal) || *v > static_cast<int64_t>(TokenType::Byte)) {
      fail("{}: metadata key '{}' entry {} is {}, expected a token type 1..6 (normal, unknown, control, "
           "user-defined, unused, byte)",
           file.display_name(), kTypesKey, i, array.items[i].to_display());
    }
    types[i] = static_cast<TokenType>(*v);
  }
  return types;
}

// An absent key keeps llama.cpp's default, which must still name a token of this vocabulary.
int32_t read_token_id(const gguf::Reader& file, std::string_view key, int32_t fallback, int32_t n_vocab) {
  const auto v = file.get_int(key);
  if (!v) {
    if (fallback >= n_vocab) {
      fail("{}: metadata key '{}' is missing and its default {} is outside the vocabulary of {}",
           file.display_name(), key, fallback, n_vocab);
    }
    return fallback;
  }
  if (*v < 0 || *v >= n_vocab) {
    fail("{}: metadata key '{}' is {}, expected a token id below the vocabulary size {}", file.display_name(), key,
         *v, n_vocab);
  }
  return static_cast<int32_t>(*v);
}

}  // namespace

Tokenizer Tokenizer::from_gguf(const gguf::Reader& file) {
  const auto model = file.get_string(kModelKey);
  if (!model) fail("{}: metadata key '{}' is missing (no tokenizer)", file.display_name(), kModelKey);
  if (*model != "llama") {
    fail("{}: tokenizer model '{}' ({}) is not supported; only 'llama' (SentencePiece) is", file.display_name(),
         *model, kModelKey);
  }

  auto impl = std::make_unique<Impl>();
  auto& vocab = impl->vocab;
  vocab.pieces = read_pieces(file);
  vocab.scores = read_scores(file, vocab.pieces.size());
  vocab.types = read_types(file, vocab.pieces.size());
  tokenizer_detail::index_vocabulary(vocab, file.display_name());

  const int32_t n = vocab.size();
  // llama.cpp's defaults for SentencePiece models: <unk>=0, <s>=1, </s>=2, no padding token.
  impl->bos = read_token_id(file, "tokenizer.ggml.bos_token_id", 1, n);
  impl->eos = read_token_id(file, "tokenizer.ggml.eos_token_id", 2, n);
  impl->unk = read_token_id(file, "tokenizer.ggml.unknown_token_id", 0, n);
  impl->pad = read_token_id(file, "tokenizer.ggml.padding_token_id", -1, n);
  impl->add_bos = file.get_bool("tokenizer.ggml.add_bos_token").value_or(true);
  impl->add_eos = file.get_bool("tokenizer.ggml.add_eos_token").value_or(false);
  impl->add_space_prefix = file.get_bool("tokenizer.ggml.add_space_prefix").value_or(true);
  return Tokenizer(std::move(impl));
}

}  // namespace navee
