#pragma once
// From the scene context to what runs on the next frame: the context's tasks (the exit table's
// `contexts` map) and each task's exit layer, with the safety fallbacks of fallbacks.hpp applied when
// the navigation input is stale or the table has nothing for the context. Pure: no model, no clock.

#include <navee/ee/exit_table.hpp>
#include <navee/runtime/fallbacks.hpp>
#include <navee/runtime/frame_result.hpp>

#include <optional>
#include <string>
#include <vector>

namespace navee::runtime {

struct PlannedTask {
  std::string task;
  int exit_layer = 0;
  std::string fallback;  // "" or fallback:: names joined with '+'
  std::string reason;    // the numbers behind it
};

struct ExitPlan {
  std::string context;
  std::vector<PlannedTask> tasks;
  int deepest_exit() const;  // 0 for no tasks
};

// How fresh the navigation input is at the frame's time.
struct NavigationFreshness {
  std::optional<double> pose_age_s;   // nullopt: no pose yet
  std::optional<double> route_age_s;  // nullopt: no route yet
};

class ExitPlanner {
 public:
  // Checks every reference up front, naming the file: tasks of the table's contexts and of the fallback
  // defaults must be defined (`known_tasks`), a conservative table must hold exits within 1..n_layers.
  // `conservative_*` are loaded by the caller (who checks them against the model files).
  ExitPlanner(ExitTable table, FallbackConfig config, int n_layers, const std::vector<std::string>& known_tasks,
              std::optional<ExitTable> conservative_for_pose = std::nullopt,
              std::optional<ExitTable> conservative_for_route = std::nullopt);

  ExitPlan plan(const std::string& context, const NavigationFreshness& freshness) const;
  // The plan when everything is fresh: what pre-switching prepares for an announced context.
  ExitPlan plan_fresh(const std::string& context) const { return plan(context, {0.0, 0.0}); }

  const ExitTable& table() const { return table_; }
  const FallbackConfig& config() const { return config_; }
  int n_layers() const { return n_layers_; }

 private:
  ExitTable table_;
  FallbackConfig config_;
  int n_layers_ = 0;
  std::optional<ExitTable> conservative_pose_, conservative_route_;
};

}  // namespace navee::runtime
