#include "runtime_setup.hpp"

#include "session_util.hpp"

#include <navee/core/error.hpp>
#include <navee/ee/exit_table.hpp>
#include <navee/ee/model_identity.hpp>
#include <navee/model/prompt_template.hpp>
#include <navee/ee/task.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/runtime/multi_task.hpp>

#include <cstdio>
#include <filesystem>

namespace navee::cli {
namespace {

runtime::FallbackConfig fallback_config(const RuntimeArgs& a, const char* command) {
  // The shipped file is the default; run outside the repository, the built-in defaults apply.
  const bool given = a.fallbacks_option != nullptr && a.fallbacks_option->count() > 0;
  if (!given && !std::filesystem::exists(a.fallbacks)) {
    std::fprintf(stderr, "navee %s: %s not found: built-in fallback defaults (--fallbacks FILE)\n", command, a.fallbacks.c_str());
    return {};
  }
  return runtime::load_fallback_config(a.fallbacks);
}

std::optional<ExitTable> conservative(const runtime::StaleAction& action, const ModelIdentity& id) {
  if (action.kind != runtime::StaleAction::Kind::Table) return std::nullopt;
  ExitTable t = load_exit_table(action.table);
  check_exit_table_matches(t, id);
  return t;
}

}  // namespace

void add_runtime_options(CLI::App& cmd, RuntimeArgs& a) {
  cmd.add_option("--exit-table", a.exit_table, "exit table from navee select (its contexts map)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd.add_option("--model,-m", a.model, "text model GGUF (the table's)")->required();
  cmd.add_option("--mmproj", a.mmproj, "mmproj GGUF (the table's)")->required();
  cmd.add_option("--rules", a.rules, "scene-context rules YAML (default: the shipped config/scene_contexts.yaml)")
      ->check(CLI::ExistingFile);
  a.fallbacks_option = cmd.add_option("--fallbacks", a.fallbacks, "safety fallbacks YAML")->capture_default_str();
  cmd.add_option("--tasks", a.tasks, "task definitions: YAML file or folder")->capture_default_str();
  cmd.add_option("--threads,-t", a.threads, "worker threads (0: all cores)");
  cmd.add_option("--template", a.template_name, "vicuna | mistral | raw | deepseek-vl2 (default: the model's navee.prompt_template, else vicuna)");
  cmd.add_option("--numerics", a.numerics, kNumericsHelp);
  cmd.add_option("--vision-precision", a.vision_precision, kVisionPrecisionHelp);
  cmd.add_flag("--no-preswitch", a.no_preswitch, "do not page in the next context's blocks ahead of time");
}

RuntimeSetup build_runtime(const RuntimeArgs& a, const nav::LaneletMap& map, const char* command) {
  const Numerics numerics = parse_numerics(a.numerics);
  const GemmPrecision vision_precision = parse_vision_precision(a.vision_precision);
  if (!a.template_name.empty() && !prompt_template_from_name(a.template_name))
    fail("--template '{}': expected {}", a.template_name, kPromptTemplateNames);  // before loading anything
  RuntimeSetup s;
  s.rules = a.rules.empty() ? nav::default_scene_context_rules() : nav::load_scene_context_rules(a.rules);
  s.fallbacks = fallback_config(a, command);
  const std::filesystem::path task_paths[] = {a.tasks};
  std::vector<TaskDefinition> tasks = load_tasks(task_paths);
  const ExitTable table = load_exit_table(a.exit_table);

  s.model = LlamaModel::load(a.model);
  auto clip = ClipVisionModel::load(a.mmproj, vision_precision);
  const ModelIdentity identity = identify_model_files(a.model, *s.model, a.mmproj);
  check_exit_table_matches(table, identity);
  std::vector<std::string> known;
  for (const auto& t : tasks) known.push_back(t.id);
  runtime::ExitPlanner planner(table, s.fallbacks, s.model->n_layer(), known,
                               conservative(s.fallbacks.stale_pose, identity),
                               conservative(s.fallbacks.stale_route, identity));

  runtime::MultiTaskOptions mo;
  mo.prompt_template = choose_prompt_template(a.template_name, s.model->file());
  mo.n_threads = a.threads;
  mo.numerics = numerics;
  mo.confidence_tau = s.fallbacks.confidence_tau;
  mo.escalation_step = s.fallbacks.escalation_step;
  auto runner = std::make_unique<runtime::MultiTaskRunner>(s.model, clip, std::move(tasks), mo);
  s.navigation = std::make_unique<runtime::NavigationTracker>(map, s.rules);
  runtime::RuntimeOptions ro;
  ro.preswitch = !a.no_preswitch;
  s.runtime = std::make_unique<runtime::NavEeRuntime>(std::move(runner), std::move(planner), *s.navigation, ro);
  return s;
}

}  // namespace navee::cli
