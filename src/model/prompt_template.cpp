#include <navee/core/error.hpp>
#include <navee/model/prompt_template.hpp>

namespace navee {

namespace {

// LLaVA's conv_vicuna_v1 system prompt (llava/conversation.py), as LLaVA-1.5 and LLaVA-1.6-Vicuna use it.
constexpr std::string_view kVicunaSystem =
    "A chat between a curious human and an artificial intelligence assistant. "
    "The assistant gives helpful, detailed, and polite answers to the human's questions.";

}  // namespace

std::optional<PromptTemplate> prompt_template_from_name(std::string_view name) {
  if (name == "vicuna") return PromptTemplate::Vicuna;
  if (name == "mistral") return PromptTemplate::Mistral;
  if (name == "raw") return PromptTemplate::Raw;
  return std::nullopt;
}

std::string_view prompt_template_name(PromptTemplate t) {
  switch (t) {
    case PromptTemplate::Vicuna: return "vicuna";
    case PromptTemplate::Mistral: return "mistral";
    case PromptTemplate::Raw: return "raw";
  }
  return "raw";
}

std::string apply_prompt_template(PromptTemplate t, std::string_view user_text, bool with_image) {
  std::string user(user_text);
  if (with_image && user.find(kImageMarker) == std::string::npos) user = std::string(kImageMarker) + "\n" + user;
  switch (t) {
    case PromptTemplate::Vicuna: return std::string(kVicunaSystem) + " USER: " + user + " ASSISTANT:";
    case PromptTemplate::Mistral: return "[INST] " + user + " [/INST]";
    case PromptTemplate::Raw: return user;
  }
  return user;
}

std::vector<PromptChunk> tokenize_prompt(const Tokenizer& tokenizer, std::string_view prompt) {
  std::vector<PromptChunk> chunks;
  bool first_text = true;
  const auto add_text = [&](std::string_view text) {
    if (text.empty()) return;
    Tokenizer::EncodeOptions o;
    o.add_bos = first_text && tokenizer.add_bos_default();
    o.add_space_prefix = tokenizer.add_space_prefix_default();
    PromptChunk c;
    c.tokens = tokenizer.encode(text, o);
    first_text = false;
    if (!c.tokens.empty()) chunks.push_back(std::move(c));
  };
  size_t pos = 0;
  while (true) {
    const size_t at = prompt.find(kImageMarker, pos);
    if (at == std::string_view::npos) {
      add_text(prompt.substr(pos));
      break;
    }
    add_text(prompt.substr(pos, at - pos));
    if (first_text && tokenizer.add_bos_default()) {
      // The image comes first: BOS still opens the sequence.
      PromptChunk bos;
      bos.tokens = {tokenizer.bos_id()};
      chunks.push_back(std::move(bos));
      first_text = false;
    }
    PromptChunk img;
    img.kind = PromptChunk::Kind::Image;
    chunks.push_back(std::move(img));
    pos = at + kImageMarker.size();
  }
  return chunks;
}

}  // namespace navee
