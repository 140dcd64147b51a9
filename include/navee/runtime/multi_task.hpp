#pragma once
// Several driving tasks over one camera frame, sharing what they can (ARCHITECTURE.md, "Online"):
//
//   [system text] [image rows of a view] [task's question] -> label scores at the task's exit layer
//
// The system text is the same for every task and every frame: it is evaluated once and kept, and only
// deepened when a deeper exit than before needs it. Each distinct view (the whole frame, or a task's crop
// around a detector's box) goes through vision once, and its image rows are prefilled once up to the
// deepest exit among the tasks that look at it. Each task's question then runs from that cache at its
// own exit layer (the session is truncated back to the end of the image between tasks). Exiting at K
// only ever reads blocks 0..K-1 of any position, so every task's label probabilities are those of a
// separate run of the model truncated to K, bit for bit (run_separately() is that reference).
//
// Confidence escalation: when a task's top label probability at its exit is under tau, the runner
// continues deeper (to L, or `step` blocks at a time) from the residuals it kept, deepening the system
// text, the image rows and the question only through the blocks not yet run, and reports the extra cost.

#include <navee/ee/task.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/llava_image.hpp>
#include <navee/model/prompt_template.hpp>
#include <navee/model/tokenizer.hpp>
#include <navee/runtime/frame_result.hpp>

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace navee::runtime {

struct MultiTaskOptions {
  PromptTemplate prompt_template = PromptTemplate::Vicuna;
  LlavaImageOptions image_options;
  int n_threads = 0;
  Numerics numerics = Numerics::Exact;
  int64_t n_ctx = 0;          // 0: 4096, enough for LLaVA-1.6's largest grid and a question
  int prefetch_depth = 0;     // blocks paged in at start; the rest on first use (or by pre-switching)
  double confidence_tau = 0;  // 0: no escalation
  int escalation_step = 0;    // 0: straight to full depth
};

// One task to run on the frame: at `exit_layer`, on the whole frame or on the crop around `roi`.
struct TaskRequest {
  std::string task;
  int exit_layer = 0;
  std::optional<BoundingBox> roi;
  std::string fallback, fallback_reason;  // carried into the result
};

struct MultiTaskOutput {
  std::vector<TaskResult> tasks;  // in request order
  double preprocess_ms = 0, vision_ms = 0, prefill_ms = 0, tasks_ms = 0;
  int deepest_exit = 0;          // the deepest block run for this frame (escalation included)
};

class MultiTaskRunner {
 public:
  // Every task's prompt must be [text] <image> [question text] under the template; checked here, naming
  // the task. Label forms are tokenized here too (first-token tasks need distinct first tokens).
  MultiTaskRunner(std::shared_ptr<const LlamaModel> model, std::shared_ptr<const ClipVisionModel> clip,
                  std::vector<TaskDefinition> tasks, const MultiTaskOptions& options);
  ~MultiTaskRunner();
  MultiTaskRunner(const MultiTaskRunner&) = delete;
  MultiTaskRunner& operator=(const MultiTaskRunner&) = delete;

  MultiTaskOutput run(const ImageRGB8& frame, std::span<const TaskRequest> requests);
  // Between frames: puts the kept system text (the same for every frame) in the cache at least `depth`
  // blocks deep, so that the first frame after a switch to a deeper exit does not run it. Returns the
  // milliseconds spent (0 when it already was that deep).
  double prepare_system_text(int depth);
  // The reference: each request alone from an empty cache (system text, its view, its question, all at
  // its exit), nothing shared, no escalation. Leaves the shared cache empty.
  MultiTaskOutput run_separately(const ImageRGB8& frame, std::span<const TaskRequest> requests);

  const LlamaModel& model() const;
  std::shared_ptr<const LlamaModel> model_ptr() const;
  const std::vector<TaskDefinition>& tasks() const;
  const TaskDefinition& task(std::string_view id) const;  // throws naming the known ids
  DecoderSession& session();
  // Deepest block any call has run so far (its weights are paged in).
  int touched_depth() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navee::runtime
