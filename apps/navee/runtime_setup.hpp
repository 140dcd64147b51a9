#pragma once
// The online runtime as `navee drive` and `navee autoware` build it from their command lines: tasks, exit
// table (checked against the model files), fallbacks, scene-context rules, model + mmproj, the
// multi-task runner and the navigation tracker over a map. One place, so both commands run the same thing.

#include <navee/model/llama_model.hpp>
#include <navee/nav/map.hpp>
#include <navee/nav/scene_context.hpp>
#include <navee/runtime/fallbacks.hpp>
#include <navee/runtime/navigation.hpp>
#include <navee/runtime/runtime.hpp>

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace navee::cli {

struct RuntimeArgs {
  std::string exit_table, model, mmproj;
  std::string rules, fallbacks = "config/fallbacks.yaml", tasks = "config/tasks";
  std::string template_name, numerics = "exact";  // template: empty = the model's own
  std::string vision_precision = "exact";
  int threads = 0;
  bool no_preswitch = false;
  CLI::Option* fallbacks_option = nullptr;  // set by add_runtime_options: was --fallbacks given?
};

// --exit-table, --model, --mmproj (required), --rules, --fallbacks, --tasks, --threads, --template,
// --numerics, --vision-precision, --no-preswitch.
void add_runtime_options(CLI::App& command, RuntimeArgs& args);

struct RuntimeSetup {
  nav::SceneContextRules rules;
  runtime::FallbackConfig fallbacks;
  std::shared_ptr<const LlamaModel> model;
  std::unique_ptr<runtime::NavigationTracker> navigation;
  std::unique_ptr<runtime::NavEeRuntime> runtime;
};

// Keeps a reference to `map` (through the navigation tracker). `command` names the command in messages.
RuntimeSetup build_runtime(const RuntimeArgs& args, const nav::LaneletMap& map, const char* command);

}  // namespace navee::cli
