// `navee select`: a task's exit layer from its profile (Nav-EE's selection, or a safer rule), written as the
// exit table the runtime loads.

#include "cli_util.hpp"
#include "commands.hpp"
#include "policy_options.hpp"

#include <navee/core/error.hpp>
#include <navee/ee/exit_table.hpp>
#include <navee/ee/profile.hpp>

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <set>

namespace navee::cli {

namespace {

constexpr const char* kDefaultContexts = "config/context_tasks.yaml";

struct SelectArgs {
  std::string profile, out, contexts = kDefaultContexts;
  bool contexts_given = false;
  std::vector<std::string> tasks;
  PolicyArgs policy;
};

// config/context_tasks.yaml: `contexts: {traffic_light_zone: [traffic_light_state, ...], ...}`. Tasks
// the profile does not have are left out of the table (and said so): a table holds only what was profiled.
std::map<std::string, std::vector<std::string>> load_context_tasks(const std::string& path,
                                                                   const std::set<std::string>& have) {
  std::map<std::string, std::vector<std::string>> out;
  if (path.empty()) return out;
  if (!std::filesystem::exists(path)) fail("{}: no such file (the scene context -> tasks map for --contexts)", path);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    fail("{}: {}", path, e.what());
  }
  const YAML::Node ctx = root["contexts"];
  if (!ctx || !ctx.IsMap()) fail("{}: expected a `contexts:` map of scene context -> task list", path);
  for (const auto& kv : ctx) {
    const std::string name = kv.first.as<std::string>();
    if (!kv.second.IsSequence()) fail("{}:{}: contexts.{} must be a list of task ids", path, kv.second.Mark().line + 1, name);
    auto& list = out[name];
    for (const auto& t : kv.second) {
      const std::string id = t.as<std::string>();
      if (have.contains(id))
        list.push_back(id);
      else
        std::fprintf(stderr, "navee select: context %s: task %s is not in the profile, left out\n", name.c_str(), id.c_str());
    }
  }
  return out;
}

void run_select(const SelectArgs& a) {
  const SelectionOptions options = policy_options(a.policy);
  const Profile p = load_profile(a.profile);
  std::vector<std::string> ids = a.tasks;
  if (ids.empty())
    for (const auto& t : p.tasks) ids.push_back(t.id);

  ExitTable table;
  table.model = p.model;
  std::printf("%-24s %-10s %5s %7s %9s %9s %9s %11s %11s  %s\n", "task", "policy", "exit", "of L", "sel acc", "test acc",
              "full test", "latency ms", "full ms", "why");
  std::set<std::string> have;
  for (const auto& id : ids) {
    const SelectionResult r = select_exit(p, id, options);
    table.tasks.push_back(make_exit_table_entry(r, options));
    have.insert(id);
    std::printf("%-24s %-10s %5d %6.0f%% %8.1f%% %8.1f%% %8.1f%% %11.1f %11.1f  %s\n", id.c_str(),
                std::string(selection_policy_name(r.policy)).c_str(), r.exit_layer, 100.0 * r.mean_exit_layer / p.n_layers,
                100 * r.select_accuracy, 100 * r.test_accuracy, 100 * r.full_test_accuracy, r.expected_latency_ms,
                r.full_latency_ms, r.detail.c_str());
  }
  // The default map ships with the repository; run elsewhere, a table without contexts is still valid.
  if (!a.contexts_given && !std::filesystem::exists(a.contexts))
    std::fprintf(stderr, "navee select: %s not found: the exit table gets no scene contexts (--contexts FILE)\n",
                 a.contexts.c_str());
  else
    table.contexts = load_context_tasks(a.contexts, have);
  if (!a.out.empty()) {
    save_exit_table(a.out, table);
    std::fprintf(stderr, "navee select: exit table -> %s\n", a.out.c_str());
  }
}

}  // namespace

void register_select(CLI::App& app) {
  auto* cmd = app.add_subcommand("select", "choose each task's exit layer from a profile; write the exit table");
  auto a = std::make_shared<SelectArgs>();
  cmd->add_option("--profile,-p", a->profile, "profile JSON (navee profile)")->required();
  cmd->add_option("--out,-o", a->out, "exit table YAML to write");
  cmd->add_option("--tasks", a->tasks, "only these tasks (default: every task of the profile)")->delimiter(',');
  auto* contexts = cmd->add_option("--contexts", a->contexts, "scene context -> tasks YAML ('' for none)")->capture_default_str();
  add_policy_options(cmd, a->policy);
  cmd->callback([a, contexts] {
    a->contexts_given = contexts->count() > 0;
    run_select(*a);
  });
}

}  // namespace navee::cli
