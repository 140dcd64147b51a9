// Scene context -> tasks and exit layers, with the safety fallbacks. The order of precedence is the order
// of trust: a context the table does not know runs its default tasks at full depth; stale navigation
// input then overrides every exit (the context itself may be wrong), to full depth or to a conservative
// table's exits, whichever is deeper.

#include <navee/core/error.hpp>
#include <navee/runtime/exit_plan.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <set>

namespace navee::runtime {

namespace {

void append_fallback(PlannedTask& t, const char* name, const std::string& reason) {
  fallback::append(t.fallback, t.reason, name, reason);
}

void check_known(const std::vector<std::string>& tasks, const std::set<std::string>& known, const std::string& where) {
  for (const auto& t : tasks)
    if (!known.contains(t)) fail("{}: task '{}' has no definition (check --tasks)", where, t);
}

void check_table(const ExitTable& t, int n_layers, const std::string& what) {
  for (const auto& e : t.tasks)
    if (e.exit_layer < 1 || e.exit_layer > n_layers)
      fail("{}: task '{}' exit layer {} is outside 1 .. {} (the model's blocks)", what, e.task, e.exit_layer, n_layers);
}

}  // namespace

int ExitPlan::deepest_exit() const {
  int d = 0;
  for (const auto& t : tasks) d = std::max(d, t.exit_layer);
  return d;
}

ExitPlanner::ExitPlanner(ExitTable table, FallbackConfig config, int n_layers, const std::vector<std::string>& known_tasks,
                         std::optional<ExitTable> conservative_for_pose, std::optional<ExitTable> conservative_for_route)
    : table_(std::move(table)),
      config_(std::move(config)),
      n_layers_(n_layers),
      conservative_pose_(std::move(conservative_for_pose)),
      conservative_route_(std::move(conservative_for_route)) {
  if (n_layers_ < 1) fail("exit planner: the model has {} blocks", n_layers_);
  const std::set<std::string> known(known_tasks.begin(), known_tasks.end());
  check_table(table_, n_layers_, "exit table");
  for (const auto& [context, tasks] : table_.contexts) check_known(tasks, known, "exit table contexts." + context);
  for (const auto& [context, tasks] : config_.context_default_tasks)
    check_known(tasks, known, fmt::format("{}: missing_context.contexts.{}", config_.source, context));
  check_known(config_.default_tasks, known, config_.source + ": missing_context.tasks");
  if (config_.stale_pose.kind == StaleAction::Kind::Table && !conservative_pose_)
    fail("{}: stale_pose.action is table, but no conservative table was loaded ({})", config_.source,
         config_.stale_pose.table.string());
  if (config_.stale_route.kind == StaleAction::Kind::Table && !conservative_route_)
    fail("{}: stale_route.action is table, but no conservative table was loaded ({})", config_.source,
         config_.stale_route.table.string());
  if (conservative_pose_) check_table(*conservative_pose_, n_layers_, config_.stale_pose.table.string());
  if (conservative_route_) check_table(*conservative_route_, n_layers_, config_.stale_route.table.string());
}

ExitPlan ExitPlanner::plan(const std::string& context, const NavigationFreshness& f) const {
  ExitPlan p;
  p.context = context;
  const auto found = table_.contexts.find(context);
  if (found != table_.contexts.end() && !found->second.empty()) {
    for (const auto& id : found->second) {
      const auto e = std::find_if(table_.tasks.begin(), table_.tasks.end(), [&](const auto& x) { return x.task == id; });
      PlannedTask t{id, n_layers_, "", ""};
      if (e != table_.tasks.end())
        t.exit_layer = e->exit_layer;
      else
        append_fallback(t, fallback::kMissingTask, fmt::format("the exit table has no exit for '{}': full depth", id));
      p.tasks.push_back(std::move(t));
    }
  } else {
    const auto defaults = config_.context_default_tasks.find(context);
    const std::vector<std::string>& ids =
        defaults != config_.context_default_tasks.end() ? defaults->second : config_.default_tasks;
    for (const auto& id : ids) {
      PlannedTask t{id, n_layers_, "", ""};
      append_fallback(t, fallback::kMissingContext,
                      fmt::format("context '{}' has no tasks in the exit table: default tasks at full depth", context));
      p.tasks.push_back(std::move(t));
    }
  }

  const auto apply_stale = [&](const char* name, const StaleAction& action, const std::optional<ExitTable>& table,
                               const std::string& reason) {
    for (auto& t : p.tasks) {
      int exit = n_layers_;
      std::string how = "full depth";
      if (action.kind == StaleAction::Kind::Table) {
        const auto e = std::find_if(table->tasks.begin(), table->tasks.end(), [&](const auto& x) { return x.task == t.task; });
        if (e != table->tasks.end()) {
          exit = e->exit_layer;
          how = fmt::format("exit {} of {}", exit, action.table.filename().string());
        }
      }
      // Never shallower than the normal exit: a conservative table only ever adds depth.
      if (t.exit_layer > exit) how = fmt::format("kept exit {} (deeper than {})", t.exit_layer, how);
      t.exit_layer = std::max(t.exit_layer, exit);
      append_fallback(t, name, fmt::format("{}: {}", reason, how));
    }
  };
  if (!f.pose_age_s || !(*f.pose_age_s <= config_.pose_max_age_s))
    apply_stale(fallback::kStalePose, config_.stale_pose, conservative_pose_,
                f.pose_age_s ? fmt::format("newest pose is {:.2f} s old (limit {:.2f} s)", *f.pose_age_s, config_.pose_max_age_s)
                             : std::string("no pose received yet"));
  if (!f.route_age_s || (config_.route_max_age_s > 0 && !(*f.route_age_s <= config_.route_max_age_s)))
    apply_stale(fallback::kStaleRoute, config_.stale_route, conservative_route_,
                f.route_age_s ? fmt::format("route is {:.1f} s old (limit {:.1f} s)", *f.route_age_s, config_.route_max_age_s)
                              : std::string("no route received yet"));
  return p;
}

}  // namespace navee::runtime
