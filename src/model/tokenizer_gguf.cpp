// Tokenizer::from_gguf: the vocabulary and flags of a llama.cpp GGUF file (tokenizer.ggml.* keys), with
// llama.cpp's defaults for what a file leaves out, and a clear error for what it gets wrong.

#include <navee/model/tokenizer.hpp>

#include "model/tokenizer_bpe.hpp"
#include "model/tokenizer_vocab.hpp"

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>

#include <algorithm>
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

std::vector<std::string> read_string_array(const gguf::Reader& file, std::string_view key) {
  const gguf::Array& array = require_array_of(file, key, 0);
  std::vector<std::string> out;
  out.reserve(array.items.size());
  for (size_t i = 0; i < array.items.size(); ++i) {
    const std::string* s = array.items[i].as_string();
    if (s == nullptr) {
      fail("{}: metadata key '{}' entry {} is of type {}, expected string", file.display_name(), key, i,
           gguf::value_type_name(array.items[i].type()));
    }
    out.push_back(*s);
  }
  return out;
}

// Byte-level BPE (llama.cpp's "gpt2" model): merges "left right" by rank, the pre-tokenizer from navee's
// exact steps when present, else from llama.cpp's name for it. Every control and user-defined token is
// matched whole in the text, as Hugging Face matches added tokens. (A template so that it can name no
// private type: ImplT is Tokenizer::Impl.)
template <typename ImplT>
void fill_bpe(const gguf::Reader& file, ImplT* impl) {
  auto& vocab = impl->vocab;
  auto bpe = std::make_shared<tokenizer_detail::BpeModel>();
  const std::string where = file.display_name();
  const auto merges = read_string_array(file, "tokenizer.ggml.merges");
  bpe->merges.reserve(merges.size());
  for (size_t rank = 0; rank < merges.size(); ++rank) {
    const std::string& m = merges[rank];
    const size_t sp = m.find(' ');
    if (sp == std::string::npos || sp == 0 || sp + 1 >= m.size() || m.find(' ', sp + 1) != std::string::npos)
      fail("{}: tokenizer.ggml.merges entry {} is '{}', expected 'left right'", where, rank, m);
    const auto left = vocab.find(std::string_view(m).substr(0, sp));
    const auto right = vocab.find(std::string_view(m).substr(sp + 1));
    const auto merged = vocab.find(m.substr(0, sp) + m.substr(sp + 1));
    if (!left || !right || !merged)
      fail("{}: tokenizer.ggml.merges entry {} '{}' names a token the vocabulary lacks", where, rank, m);
    const uint64_t key = (static_cast<uint64_t>(static_cast<uint32_t>(*left)) << 32) | static_cast<uint32_t>(*right);
    // A repeated pair keeps its first (lowest) rank, as Hugging Face's merge map does.
    bpe->merges.emplace(key, tokenizer_detail::BpeModel::Merge{static_cast<int32_t>(rank), *merged});
  }
  if (file.find("navee.tokenizer.pre_steps") != nullptr) {
    bpe->pre = tokenizer_detail::PreTokenizer::from_steps(read_string_array(file, "navee.tokenizer.pre_steps"),
                                                          where + " (navee.tokenizer.pre_steps)");
    bpe->ignore_merges = file.get_bool("navee.tokenizer.ignore_merges").value_or(false);
  } else {
    const std::string pre = file.get_string("tokenizer.ggml.pre").value_or("default");
    bpe->pre = tokenizer_detail::PreTokenizer::from_llama_name(pre, where + " (tokenizer.ggml.pre)");
    bpe->ignore_merges = pre == "llama-bpe" || pre == "llama3";  // as llama.cpp sets it for LLaMA-3
  }
  for (int32_t id = 0; id < vocab.size(); ++id) {
    const TokenType t = vocab.types[static_cast<size_t>(id)];
    if ((t == TokenType::Control || t == TokenType::UserDefined) && !vocab.pieces[static_cast<size_t>(id)].empty())
      bpe->specials_longest_first.push_back(id);
  }
  std::stable_sort(bpe->specials_longest_first.begin(), bpe->specials_longest_first.end(), [&](int32_t a, int32_t b) {
    return vocab.pieces[static_cast<size_t>(a)].size() > vocab.pieces[static_cast<size_t>(b)].size();
  });

  const int32_t n = vocab.size();
  // No token is implied: a BPE file names its specials (llama.cpp's GPT-2 defaults do not fit other models).
  impl->bos = read_token_id(file, "tokenizer.ggml.bos_token_id", -1, n);
  impl->eos = read_token_id(file, "tokenizer.ggml.eos_token_id", -1, n);
  impl->unk = read_token_id(file, "tokenizer.ggml.unknown_token_id", -1, n);
  impl->pad = read_token_id(file, "tokenizer.ggml.padding_token_id", -1, n);
  impl->add_bos = file.get_bool("tokenizer.ggml.add_bos_token").value_or(false);
  impl->add_eos = file.get_bool("tokenizer.ggml.add_eos_token").value_or(false);
  impl->add_space_prefix = false;
  if (impl->add_bos && impl->bos < 0)
    fail("{}: tokenizer.ggml.add_bos_token is true but tokenizer.ggml.bos_token_id is missing", where);
  if (impl->add_eos && impl->eos < 0)
    fail("{}: tokenizer.ggml.add_eos_token is true but tokenizer.ggml.eos_token_id is missing", where);
  impl->bpe = std::move(bpe);
}

}  // namespace

Tokenizer Tokenizer::from_gguf(const gguf::Reader& file) {
  const auto model = file.get_string(kModelKey);
  if (!model) fail("{}: metadata key '{}' is missing (no tokenizer)", file.display_name(), kModelKey);
  if (*model != "llama" && *model != "gpt2") {
    fail("{}: tokenizer model '{}' ({}) is not supported; 'llama' (SentencePiece) and 'gpt2' (byte-level BPE) are",
         file.display_name(), *model, kModelKey);
  }
  if (*model == "gpt2") {
    auto impl = std::make_unique<Impl>();
    impl->vocab.pieces = read_pieces(file);
    impl->vocab.scores.assign(impl->vocab.pieces.size(), 0.0f);
    impl->vocab.types = read_types(file, impl->vocab.pieces.size());
    tokenizer_detail::index_vocabulary(impl->vocab, file.display_name());
    fill_bpe(file, impl.get());
    return Tokenizer(std::move(impl));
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
