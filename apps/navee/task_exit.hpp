#pragma once
// `navee run --task ID [--exit-table T.yaml]`: the online side of Nav-EE for one frame. The task gives the
// question and the labels; the exit table (from `navee select`) gives the task's exit layer, after checking
// that it was made for these very files.

#include <navee/ee/task.hpp>
#include <navee/model/llama_model.hpp>
#include <navee/model/tokenizer.hpp>

#include <optional>
#include <span>
#include <string>

namespace navee::cli {

struct TaskAtExit {
  std::optional<TaskDefinition> task;
  int exit_layer = 0;   // 0: all blocks
  std::string why;      // where the exit came from, for the report line
};

// exit_layer_flag is --exit-layer (0 when not given); a table's exit that contradicts it is refused.
TaskAtExit resolve_task_exit(const std::string& task_id, const std::string& tasks_path, const std::string& exit_table,
                             int exit_layer_flag, const std::string& model_path, const LlamaModel& model,
                             const std::string& mmproj_path);

// "red 0.41  yellow 0.22 ..." from the answer position's logits (first-token scoring), or the label the
// generated answer names (generate scoring); the labelled result the runtime hands on.
std::string label_result(const TaskDefinition& task, const Tokenizer& tokenizer, std::span<const float> answer_logits,
                         const std::string& answer_text);

}  // namespace navee::cli
