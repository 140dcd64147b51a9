#pragma once
// A prompt of text chunks and images through the decoder: text as token ids, each image as embedding rows
// at its marker, positions continuing through the image. Early exit applies to the whole sequence.

#include <navee/model/decoder_session.hpp>
#include <navee/model/llava_image.hpp>
#include <navee/model/prompt_template.hpp>

#include <span>
#include <vector>

namespace navee {

// Checks that the projector's output width is the text model's embedding width (both numbers named).
void check_vision_fits_text(const ClipVisionModel& clip, const LlamaModel& text);

// Positions the prompt occupies: every text chunk's tokens and every image's rows (the session's n_ctx
// must hold them). Throws, as eval_prompt does, when the counts of image chunks and images differ.
int64_t prompt_positions(std::span<const PromptChunk> chunks, std::span<const ImageEmbedding* const> images);

// Evaluates the chunks in order (the i-th image chunk takes images[i]) and returns the last position's
// logits, computed at `request.exit_layer`. Throws when the counts of image chunks and images differ.
std::vector<float> eval_prompt(DecoderSession& session, std::span<const PromptChunk> chunks,
                               std::span<const ImageEmbedding* const> images, const EvalRequest& request = {});

}  // namespace navee
