#pragma once
// A Hugging Face byte-level BPE tokenizer (tokenizer.json + tokenizer_config.json) as llama.cpp stores it in
// GGUF: tokenizer.ggml.model "gpt2", tokens in id order with their types, merges "left right" by rank,
// bos/eos/pad ids, plus navee.tokenizer.pre_steps, the pre-tokenizer sequence exactly as tokenizer.json
// declares it (docs/deepseek-vl2.md, "Tokenizer keys").
//
// Refused with the field's name: a model other than BPE, byte_fallback, continuing-subword prefixes or
// end-of-word suffixes, normalizers, pre-tokenizers other than Split/Digits/ByteLevel (in Sequences),
// added tokens with lstrip/rstrip/single_word, ids that disagree between the vocabulary and added_tokens.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace navee::gguf {
class Writer;
}

namespace navee::hf {

struct BpeTokenizerData {
  std::vector<std::string> tokens;  // id order, [PADn] for ids nothing defines
  std::vector<int32_t> types;       // llama.cpp token types: 1 normal, 3 control, 4 user-defined, 5 unused
  std::vector<std::string> merges;  // "left right", rank order
  std::string pre;                  // llama.cpp's tokenizer.ggml.pre name, "default" when none matches
  std::vector<std::string> pre_steps;  // navee.tokenizer.pre_steps
  bool ignore_merges = false;       // model.ignore_merges: a word found whole in the vocabulary is one token
  std::optional<int32_t> bos, eos, pad;
  bool add_bos = true;
  bool add_eos = false;
};

// Reads DIR/tokenizer.json (required) and DIR/tokenizer_config.json, DIR/special_tokens_map.json (optional:
// the bos/eos/pad names and add_bos/add_eos). `min_vocab` pads the token list up to the model's
// embedding rows (config vocab_size). Throws navee::Error naming the file and the field.
BpeTokenizerData read_hf_bpe_tokenizer(const std::filesystem::path& dir, int64_t min_vocab);

// The tokenizer.ggml.* and navee.tokenizer.* keys.
void write_bpe_tokenizer(gguf::Writer& w, const BpeTokenizerData& t);

}  // namespace navee::hf
