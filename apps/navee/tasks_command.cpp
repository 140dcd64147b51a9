// `navee tasks list FILE|DIR...`: the task definitions found there (id, scoring, crop, labels, question).
// `navee tasks check FILE|DIR... [--model M.gguf]`: loads and validates them; with a model, also tokenizes
// every label's answers as the prompt's continuation and runs the first-token check, printing each form's
// pieces, so that a task file can be fixed before hours of profiling instead of after.

#include "cli_util.hpp"
#include "commands.hpp"

#include <navee/core/error.hpp>
#include <navee/ee/task.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/tokenizer.hpp>

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace navee::cli {
namespace {

struct TasksOptions {
  std::vector<std::string> paths;
  std::string model;
};

std::vector<TaskDefinition> load(const TasksOptions& options) {
  const std::vector<std::filesystem::path> paths(options.paths.begin(), options.paths.end());
  return load_tasks(paths);
}

std::string describe_crop(const CropPolicy& crop) {
  if (crop.mode == CropPolicy::Mode::Frame) return "frame";
  return fmt::format("box (margin {:g}, min {} px)", crop.margin, crop.min_size);
}

std::string label_names(const TaskDefinition& task) {
  std::string s;
  for (const auto& label : task.labels) s += fmt::format("{}{}", s.empty() ? "" : ", ", label.name);
  return s;
}

void print_task_header(const TaskDefinition& task) {
  fmt::print("{}  [{}, crop {}", task.id, scoring_mode_name(task.scoring), describe_crop(task.crop));
  if (task.scoring == ScoringMode::Generate) fmt::print(", at most {} answer tokens", task.max_answer_tokens);
  fmt::print("]  {}\n", task.source);
}

void run_list(const TasksOptions& options) {
  const auto tasks = load(options);
  for (const auto& task : tasks) {
    print_task_header(task);
    if (!task.description.empty()) fmt::print("  {}\n", escape_for_terminal(task.description));
    fmt::print("  question: {}\n", escape_for_terminal(task.question));
    fmt::print("  labels: {}\n", label_names(task));
  }
  fmt::print("{} task{}\n", tasks.size(), tasks.size() == 1 ? "" : "s");
}

std::string pieces(const Tokenizer& tokenizer, const std::vector<int32_t>& tokens) {
  std::string s;
  for (const int32_t t : tokens) s += fmt::format("{}{} ({})", s.empty() ? "" : " ", escape_for_terminal(tokenizer.piece(t)), t);
  return s;
}

// The forms as the profiler will score them: label, the text they decode to, the first token, all tokens.
void print_forms(const TaskDefinition& task, const LabelForms& forms, const Tokenizer& tokenizer) {
  size_t n_answers = 0;
  for (const auto& label : task.labels) n_answers += label.answers.size();
  for (size_t f = 0; f < forms.tokens.size(); ++f) {
    const auto& label = task.labels[static_cast<size_t>(forms.label[f])];
    fmt::print("  {:<12} {:<14} first {:<20} all {}\n", label.name,
               escape_for_terminal(tokenizer.decode(forms.tokens[f])),
               fmt::format("{} ({})", escape_for_terminal(tokenizer.piece(forms.first_tokens[f])), forms.first_tokens[f]),
               pieces(tokenizer, forms.tokens[f]));
  }
  if (forms.tokens.size() < n_answers)
    fmt::print("  ({} answer{} share a first token with another answer of the same label and are scored once)\n",
               n_answers - forms.tokens.size(), n_answers - forms.tokens.size() == 1 ? "" : "s");
}

void run_check(const TasksOptions& options) {
  const auto tasks = load(options);
  if (options.model.empty()) {
    for (const auto& task : tasks) print_task_header(task);
    fmt::print("{} task{} valid\n", tasks.size(), tasks.size() == 1 ? "" : "s");
    return;
  }
  const auto file = gguf::Reader::open(options.model);
  const Tokenizer tokenizer = Tokenizer::from_gguf(*file);
  // Every task is checked, so that one run lists every task that needs fixing.
  std::vector<std::string> failed;
  for (const auto& task : tasks) {
    print_task_header(task);
    try {
      print_forms(task, tokenize_labels(task, tokenizer), tokenizer);
    } catch (const Error& e) {
      fmt::print("  error: {}\n", e.what());
      failed.push_back(task.id);
    }
  }
  if (!failed.empty()) {
    std::fflush(stdout);  // the details above, before main() prints this summary on stderr
    fail("{} of {} task{} failed the label check under {}: {} (see the errors above)", failed.size(), tasks.size(),
         tasks.size() == 1 ? "" : "s", options.model, fmt::join(failed, ", "));
  }
  fmt::print("{} task{} valid under {}\n", tasks.size(), tasks.size() == 1 ? "" : "s", options.model);
}

}  // namespace

void register_tasks(CLI::App& app) {
  CLI::App* tasks = app.add_subcommand("tasks", "Inspect and validate task definitions (config/tasks/*.yaml)");
  tasks->require_subcommand(1);

  auto list = std::make_shared<TasksOptions>();
  CLI::App* list_cmd = tasks->add_subcommand("list", "List the tasks that task files or folders define");
  list_cmd->add_option("paths", list->paths, "Task files, or folders whose *.yaml files are read")->required();
  list_cmd->callback([list] { run_list(*list); });

  auto check = std::make_shared<TasksOptions>();
  CLI::App* check_cmd = tasks->add_subcommand(
      "check", "Validate task files; with --model, tokenize the answers and check first-token scoring");
  check_cmd->add_option("paths", check->paths, "Task files, or folders whose *.yaml files are read")->required();
  check_cmd->add_option("--model,-m", check->model, "GGUF model whose tokenizer the answers are checked under");
  check_cmd->callback([check] { run_check(*check); });
}

}  // namespace navee::cli
