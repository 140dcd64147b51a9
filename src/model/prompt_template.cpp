#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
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
  if (name == "deepseek-vl2") return PromptTemplate::DeepseekVl2;
  return std::nullopt;
}

std::string_view prompt_template_name(PromptTemplate t) {
  switch (t) {
    case PromptTemplate::Vicuna: return "vicuna";
    case PromptTemplate::Mistral: return "mistral";
    case PromptTemplate::Raw: return "raw";
    case PromptTemplate::DeepseekVl2: return "deepseek-vl2";
  }
  return "raw";
}

std::optional<PromptTemplate> prompt_template_of_model(const gguf::Reader& model) {
  const auto name = model.get_string("navee.prompt_template");
  if (!name) return std::nullopt;
  const auto t = prompt_template_from_name(*name);
  if (!t) fail("{}: navee.prompt_template is '{}', expected {}", model.display_name(), *name, kPromptTemplateNames);
  return t;
}

PromptTemplate choose_prompt_template(std::string_view name, const gguf::Reader& model) {
  if (!name.empty()) {
    const auto t = prompt_template_from_name(name);
    if (!t) fail("--template '{}': expected {}", name, kPromptTemplateNames);
    return *t;
  }
  return prompt_template_of_model(model).value_or(PromptTemplate::Vicuna);
}

namespace {

// DeepSeek-VL2's whitespace strip (Python's str.strip, ASCII whitespace) of the user's content.
std::string strip(std::string_view s) {
  const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; };
  while (!s.empty() && ws(s.front())) s.remove_prefix(1);
  while (!s.empty() && ws(s.back())) s.remove_suffix(1);
  return std::string(s);
}

}  // namespace

std::string apply_prompt_template(PromptTemplate t, std::string_view user_text, bool with_image) {
  std::string user(user_text);
  if (with_image && user.find(kImageMarker) == std::string::npos) user = std::string(kImageMarker) + "\n" + user;
  switch (t) {
    case PromptTemplate::Vicuna: return std::string(kVicunaSystem) + " USER: " + user + " ASSISTANT:";
    case PromptTemplate::Mistral: return "[INST] " + user + " [/INST]";
    case PromptTemplate::Raw: return user;
    // format_messages_v2 for one user turn and the empty assistant turn (inference mode): the content
    // stripped, then "\n\n" (sep) and the assistant role with ":" and nothing after it.
    case PromptTemplate::DeepseekVl2: return "<|User|>: " + strip(user) + "\n\n<|Assistant|>:";
  }
  return user;
}

std::vector<int32_t> expand_image_chunks(const std::vector<PromptChunk>& chunks, int32_t image_token_id,
                                         const std::vector<int64_t>& image_tokens) {
  std::vector<int32_t> ids;
  size_t k = 0;
  for (const PromptChunk& c : chunks) {
    if (c.kind == PromptChunk::Kind::Text) {
      ids.insert(ids.end(), c.tokens.begin(), c.tokens.end());
      continue;
    }
    if (k >= image_tokens.size())
      fail("prompt: image {} has no token count ({} given)", k + 1, image_tokens.size());
    if (image_tokens[k] < 0) fail("prompt: image {} has a negative token count {}", k + 1, image_tokens[k]);
    ids.insert(ids.end(), static_cast<size_t>(image_tokens[k]), image_token_id);
    ++k;
  }
  if (k != image_tokens.size()) fail("prompt: {} token counts given for {} images", image_tokens.size(), k);
  return ids;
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
