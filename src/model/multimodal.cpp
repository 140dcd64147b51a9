#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/multimodal.hpp>

namespace navee {

void check_vision_fits_text(const ClipVisionModel& clip, const LlamaModel& text) {
  if (clip.n_output_embd() != text.n_embd())
    fail("{} projects images to {} features but {} has n_embd {}: the mmproj does not belong to this model",
         clip.file().display_name(), clip.n_output_embd(), text.file().display_name(), text.n_embd());
}

namespace {

void check_images_match(std::span<const PromptChunk> chunks, std::span<const ImageEmbedding* const> images) {
  size_t n_images = 0;
  for (const auto& c : chunks) n_images += c.kind == PromptChunk::Kind::Image ? 1 : 0;
  if (n_images != images.size())
    fail("the prompt has {} <image> markers but {} images were given", n_images, images.size());
}

}  // namespace

int64_t prompt_positions(std::span<const PromptChunk> chunks, std::span<const ImageEmbedding* const> images) {
  check_images_match(chunks, images);
  int64_t n = 0;
  size_t image = 0;
  for (const auto& c : chunks)
    n += c.kind == PromptChunk::Kind::Text ? static_cast<int64_t>(c.tokens.size()) : images[image++]->n_rows;
  return n;
}

std::vector<float> eval_prompt(DecoderSession& session, std::span<const PromptChunk> chunks,
                               std::span<const ImageEmbedding* const> images, const EvalRequest& request) {
  check_images_match(chunks, images);
  if (chunks.empty()) fail("the prompt is empty");
  EvalRequest quiet = request;
  quiet.logits = LogitsFor::None;
  std::vector<float> logits;
  size_t image = 0;
  for (size_t i = 0; i < chunks.size(); ++i) {
    const EvalRequest& req = i + 1 == chunks.size() ? request : quiet;
    if (chunks[i].kind == PromptChunk::Kind::Text) {
      logits = session.eval_tokens(chunks[i].tokens, req);
    } else {
      const ImageEmbedding& e = *images[image++];
      logits = session.eval_embeddings(e.rows, e.n_rows, req);
    }
  }
  return logits;
}

}  // namespace navee
