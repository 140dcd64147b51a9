#include "task_exit.hpp"

#include <navee/core/error.hpp>
#include <navee/ee/exit_table.hpp>
#include <navee/ee/model_identity.hpp>

#include <fmt/format.h>

#include <filesystem>

namespace navee::cli {

TaskAtExit resolve_task_exit(const std::string& task_id, const std::string& tasks_path, const std::string& exit_table,
                             int exit_layer_flag, const std::string& model_path, const LlamaModel& model,
                             const std::string& mmproj_path) {
  TaskAtExit r;
  r.exit_layer = exit_layer_flag;
  r.why = exit_layer_flag > 0 ? "--exit-layer" : "full depth";
  if (task_id.empty()) {
    if (!exit_table.empty()) fail("--exit-table needs --task: the table holds one exit layer per task");
    return r;
  }
  const std::filesystem::path paths[] = {tasks_path};
  r.task = find_task(load_tasks(paths), task_id);
  if (exit_table.empty()) return r;
  const ExitTable table = load_exit_table(exit_table);
  check_exit_table_matches(table, identify_model_files(model_path, model, mmproj_path));
  const ExitTableEntry& e = table.entry(task_id);
  if (exit_layer_flag != 0 && exit_layer_flag != e.exit_layer)
    fail("--exit-layer {} contradicts {}, which gives task '{}' exit layer {}", exit_layer_flag, exit_table, task_id,
         e.exit_layer);
  r.exit_layer = e.exit_layer;
  r.why = fmt::format("{} ({} policy)", exit_table, e.policy);
  return r;
}

std::string label_result(const TaskDefinition& task, const Tokenizer& tokenizer, std::span<const float> answer_logits,
                         const std::string& answer_text) {
  if (task.scoring == ScoringMode::Generate) {
    const int label = match_generated_answer(task, answer_text);
    return label < 0 ? std::string("(the answer names no label)") : task.labels[static_cast<size_t>(label)].name;
  }
  if (task.scoring == ScoringMode::Sequence)
    return "(sequence scoring reads every answer's tokens: navee profile computes it; here only the answer)";
  const LabelForms forms = tokenize_labels(task, tokenizer);
  std::vector<float> scores;
  for (int32_t t : forms.first_tokens) scores.push_back(answer_logits[static_cast<size_t>(t)]);
  const auto p = label_probabilities(forms, scores);
  const int best = argmax_label(p);
  std::string s = best >= 0 ? task.labels[static_cast<size_t>(best)].name : std::string("?");
  s += "  (";
  for (size_t l = 0; l < p.size(); ++l) s += fmt::format("{}{} {:.3f}", l ? ", " : "", task.labels[l].name, p[l]);
  return s + ")";
}

}  // namespace navee::cli
