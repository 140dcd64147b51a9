#pragma once
// Multimodal chat prompts: a template wraps the user's text, and `<image>` marks where the image rows go.
// Text chunks around the marker are tokenized separately, as llama.cpp and the LLaVA reference do: the
// first chunk with BOS, every chunk with SentencePiece's leading-space rule.

#include <navee/model/tokenizer.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace navee {

enum class PromptTemplate {
  Vicuna,   // LLaVA-1.5 / LLaVA-1.6-Vicuna (conv "vicuna_v1"): "A chat between ... USER: <image>\n... ASSISTANT:"
  Mistral,  // LLaVA-1.6-Mistral: "[INST] <image>\n... [/INST]"
  Raw,      // the text as given
};

std::optional<PromptTemplate> prompt_template_from_name(std::string_view name);  // vicuna | mistral | raw
std::string_view prompt_template_name(PromptTemplate t);

inline constexpr std::string_view kImageMarker = "<image>";

// The full prompt text. When the user text has no <image> marker and with_image is set, the marker is put
// first followed by a newline, as the LLaVA chat templates do.
std::string apply_prompt_template(PromptTemplate t, std::string_view user_text, bool with_image);

struct PromptChunk {
  enum class Kind { Text, Image } kind = Kind::Text;
  std::vector<int32_t> tokens;  // Text chunks only
};

// Splits at every <image> marker and tokenizes the text between them. An empty text chunk is dropped.
std::vector<PromptChunk> tokenize_prompt(const Tokenizer& tokenizer, std::string_view prompt);

}  // namespace navee
