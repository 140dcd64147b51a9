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

namespace navee::gguf {
class Reader;
}

namespace navee {

enum class PromptTemplate {
  Vicuna,       // LLaVA-1.5 / LLaVA-1.6-Vicuna (conv "vicuna_v1"): "A chat between ... USER: <image>\n... ASSISTANT:"
  Mistral,      // LLaVA-1.6-Mistral: "[INST] <image>\n... [/INST]"
  Raw,          // the text as given
  DeepseekVl2,  // DeepSeek-VL2 (conversation "deepseek", format_messages_v2): "<|User|>: <image>\n...\n\n<|Assistant|>:"
};

// vicuna | mistral | raw | deepseek-vl2
std::optional<PromptTemplate> prompt_template_from_name(std::string_view name);
std::string_view prompt_template_name(PromptTemplate t);
inline constexpr std::string_view kPromptTemplateNames = "vicuna, mistral, raw or deepseek-vl2";

// The template a model file asks for (navee.prompt_template, written by navee convert), nullopt when it
// names none. Throws navee::Error naming the file when the key holds an unknown name.
std::optional<PromptTemplate> prompt_template_of_model(const gguf::Reader& model);
// What a command uses: `name` when given (throws for an unknown one, naming the option), else the
// model's own, else Vicuna (LLaVA files carry no template key).
PromptTemplate choose_prompt_template(std::string_view name, const gguf::Reader& model);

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

// The flat id sequence the reference feeds (DeepSeek-VL2's input_ids): every image chunk becomes
// image_tokens[k] copies of `image_token_id` (k-th image), text chunks stay. Throws when the counts and
// the image chunks differ in number.
std::vector<int32_t> expand_image_chunks(const std::vector<PromptChunk>& chunks, int32_t image_token_id,
                                         const std::vector<int64_t>& image_tokens);

}  // namespace navee
