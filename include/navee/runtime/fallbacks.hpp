#pragma once
// The runtime's safety fallbacks, from YAML (config/fallbacks.yaml documents every key and default):
//
//   stale_pose:      {max_age_s: 0.5, action: full_depth}     # or {action: table, table: conservative.yaml}
//   stale_route:     {max_age_s: 0, action: full_depth}       # 0: only a missing route is stale
//   missing_context: {contexts: context_tasks.yaml, tasks: [vehicle]}
//   confidence:      {tau: 0.6, step: 0}                      # tau 0: off; step 0: straight to full depth
//   deadline:        {deadline_ms: 0, queue_capacity: 1, start_late: run}   # or start_late: drop
//   no_roi:          full_depth                               # or skip
//
// Every fallback that fires is logged on the task it changed, with its reason (frames.jsonl "fallback").

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace navee::runtime {

// What to run when the navigation input cannot be trusted.
struct StaleAction {
  enum class Kind { FullDepth, Table } kind = Kind::FullDepth;
  std::filesystem::path table;  // Kind::Table: a conservative exit table for the same model files
};

struct FallbackConfig {
  double pose_max_age_s = 0.5;
  StaleAction stale_pose;
  double route_max_age_s = 0.0;  // 0: a route that arrived once stays valid
  StaleAction stale_route;
  // A context the exit table has no tasks for runs its default tasks (this map, or `default_tasks` for a
  // context it does not name either) at full depth.
  std::map<std::string, std::vector<std::string>> context_default_tasks;
  std::vector<std::string> default_tasks;
  double confidence_tau = 0.0;  // escalate when the top label probability is below this (0: never)
  int escalation_step = 0;      // blocks added per escalation step; 0: straight to full depth
  double deadline_ms = 0.0;     // per frame, from its arrival (0: none)
  int queue_capacity = 1;       // frames waiting (realtime); a newer frame displaces the oldest
  bool drop_if_started_late = false;  // a frame already past its deadline when it could start is dropped
  bool no_roi_skip = false;     // a box task without an ROI is skipped (else: whole frame at full depth)
  std::string source = "<built-in>";
};

// Errors name the source, the line and the key. Relative paths (tables, context maps) resolve against
// base_dir (the YAML file's folder for load_fallback_config).
FallbackConfig parse_fallback_config(std::string_view yaml_text, const std::string& source_name,
                                     const std::filesystem::path& base_dir);
FallbackConfig load_fallback_config(const std::filesystem::path& file);

// A context -> tasks map as config/context_tasks.yaml holds it ({contexts: {name: [task, ...]}}).
std::map<std::string, std::vector<std::string>> load_context_tasks(const std::filesystem::path& file);

}  // namespace navee::runtime
