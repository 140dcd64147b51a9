#pragma once
// Latency against exit layer: Lat(l) of the Nav-EE method, measured on the machine that will run it.
// For each exit K a fresh session sized to K blocks prefills a prompt and decodes greedily, as a
// deployment exiting at K would.

#include <navee/model/llama_model.hpp>
#include <navee/model/llava_image.hpp>
#include <navee/model/prompt_template.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace navee {

class Progress;

struct ExitLatencyOptions {
  std::vector<int> exits;  // empty: K = L/4, L/2, 3L/4, L
  int n_prompt = 512;      // prefill tokens
  int n_decode = 32;       // decoded tokens after the prompt
  int repeats = 3;         // the median of this many runs is reported
  int n_threads = 0;
  uint64_t seed = 1;       // prompt ids are pseudo-random, reproducible
  // A real multimodal prompt instead of random ids (bench-exits --mmproj --image; the profiler's Lat(l)):
  // the chunks go through eval_prompt with `images` at the image markers, and n_prompt is ignored.
  std::vector<PromptChunk> chunks;
  std::vector<const ImageEmbedding*> images;
  double vision_ms = 0;    // measured by the caller (vision does not depend on K); on every row
};

struct ExitLatencyRow {
  int exit_layer = 0;
  double vision_ms = 0;     // preprocessing + vision encoder + projector, once per frame
  double prefill_ms = 0;    // whole prompt
  double decode_ms = 0;     // per decoded token
  double prefill_tokens_per_s() const { return prefill_ms > 0 ? 1000.0 * n_prompt / prefill_ms : 0; }
  double decode_tokens_per_s() const { return decode_ms > 0 ? 1000.0 / decode_ms : 0; }
  double total_ms() const { return vision_ms + prefill_ms + decode_ms * n_decode; }
  int n_prompt = 0, n_decode = 0;
};

// The default exit set for a model of n_layer blocks: L/4, L/2, 3L/4, L (rounded, distinct, >= 1).
std::vector<int> quarter_exits(int n_layer);

std::vector<ExitLatencyRow> measure_exit_latency(std::shared_ptr<const LlamaModel> model,
                                                 const ExitLatencyOptions& options, Progress* progress = nullptr);

// Preprocessing + CLIP + projector of one image: the image's rows (from a first, untimed run that also
// pages the weights in) and the median wall time of `repeats` further runs.
struct VisionLatency {
  ImageEmbedding embedding;
  double median_ms = 0;
};
VisionLatency measure_vision_latency(const ClipVisionModel& clip, const ImageRGB8& image,
                                     const LlavaImageOptions& options, int repeats, ThreadPool& pool);

// Table for terminals: exit, share of L, vision ms (when measured), prefill ms and tokens/s, decode ms/token and tokens/s, total,
// saving against the full model (the last row whose exit is L, if measured).
std::string format_exit_latency_table(const std::vector<ExitLatencyRow>& rows, int n_layer);
// {"exits":[{"exit_layer":..,"prefill_ms":..,...}]}
std::string exit_latency_json(const std::vector<ExitLatencyRow>& rows, int n_layer);
// SVG chart: prefill and decode time against exit layer.
std::string exit_latency_svg(const std::vector<ExitLatencyRow>& rows, int n_layer, const std::string& title);

}  // namespace navee
