#pragma once
// What the trainer learns from: the shipped driving tasks (config/tasks/*.yaml) asked about frames of the
// demo scene generator (tools/demo_generate.hpp), prepared exactly as navee prepares them at inference —
// the task's crop (ee/crop.hpp), LLaVA-1.5's pad-to-square tile (model/image_preprocess.hpp), the vicuna
// prompt around the image (model/prompt_template.hpp), the label's answer as the tokens that continue the
// prompt (ee/task.hpp tokenize_labels) — so the model sees at training time the inputs it will be scored on.

#include <navee/ee/task.hpp>
#include <navee/model/image_preprocess.hpp>
#include <navee/model/tokenizer.hpp>

#include <torch/torch.h>

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace navee::trainer {

// One task's fixed prompt layout: the tokens before and after the image rows, and per label the answer
// tokens (the label's first answer form) followed by EOS.
struct TaskPrompt {
  TaskDefinition task;
  std::vector<int32_t> prefix;  // BOS + system + "USER:"
  std::vector<int32_t> suffix;  // "\n<question> ASSISTANT:"
  std::vector<std::vector<int32_t>> answers;  // per label
};
std::vector<TaskPrompt> make_task_prompts(const std::vector<TaskDefinition>& tasks, const Tokenizer& tokenizer);

struct Batch {
  int task = 0;             // index into the prompts
  torch::Tensor pixels;     // [B, 3, S, S]
  torch::Tensor prefix;     // [B, P] (the same row B times)
  torch::Tensor suffix;     // [B, S'] suffix + answer tokens but the last (teacher forcing)
  torch::Tensor targets;    // [B, A] the answer tokens + EOS, -100 where an answer is shorter
  std::vector<int> labels;  // per example: label index
};

// An endless, deterministic stream of examples per task: frames (seed, 0, 1, 2, ...) are rendered, every
// record of a trained task becomes one example, queued per task until a batch asks for it.
class ExampleStream {
 public:
  ExampleStream(std::vector<TaskPrompt> prompts, uint64_t seed, int image_size, ImageNormalization norm,
                uint64_t first_frame = 0);
  Batch next(int task, int batch_size);
  uint64_t frames_rendered() const { return next_frame_ - first_frame_; }
  const std::vector<TaskPrompt>& prompts() const { return prompts_; }

 private:
  struct Example {
    std::vector<float> pixels;
    int label = 0;
  };
  void render_next_frame();

  std::vector<TaskPrompt> prompts_;
  uint64_t seed_;
  int image_size_;
  ImageNormalization norm_;
  uint64_t first_frame_, next_frame_;
  std::vector<std::deque<Example>> queues_;
};

}  // namespace navee::trainer
