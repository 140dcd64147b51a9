#pragma once
// The exit table: what offline profiling hands to the runtime. Versioned YAML, validated on load:
//
//   schema_version: 1
//   model: {path: ..., sha256: ..., mmproj_path: ..., mmproj_sha256: ..., architecture: llama, n_layers: 32}
//   tasks:
//     - {task: vehicle, exit_layer: 14, policy: paper, epsilon: 0.02, delta: 0.1,
//        select_accuracy: 0.91, test_accuracy: 0.90, full_test_accuracy: 0.89, expected_latency_ms: 301.2}
//   contexts:                       # scene context (config/scene_contexts.yaml) -> tasks to run there
//     traffic_light_zone: [traffic_light_state, pedestrian]
//     open_road: [vehicle]
//
// The runtime refuses a table whose model does not match the loaded files (sha256), whose exit layers are
// outside 1..n_layers, or whose contexts name tasks the table does not define.

#include <navee/ee/profile.hpp>
#include <navee/ee/selection.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace navee {

struct ExitTableEntry {
  std::string task;
  int exit_layer = 0;
  std::string policy;  // selection_policy_name
  double epsilon = 0, delta = 0, fraction = 0, tau = 0;  // the policy's parameters (those it uses)
  double select_accuracy = 0, test_accuracy = 0, full_test_accuracy = 0;
  double expected_latency_ms = 0, full_latency_ms = 0;
  bool operator==(const ExitTableEntry&) const = default;
};

struct ExitTable {
  static constexpr int kSchemaVersion = 1;
  ModelIdentity model;
  std::vector<ExitTableEntry> tasks;
  std::map<std::string, std::vector<std::string>> contexts;
  const ExitTableEntry& entry(std::string_view task) const;  // throws naming the known tasks
  bool operator==(const ExitTable&) const = default;
};

ExitTableEntry make_exit_table_entry(const SelectionResult& r, const SelectionOptions& options);

std::string exit_table_to_yaml(const ExitTable& t);
ExitTable exit_table_from_yaml(std::string_view text, const std::string& source);  // errors name source, line, key
ExitTable load_exit_table(const std::filesystem::path& path);
void save_exit_table(const std::filesystem::path& path, const ExitTable& t);  // atomically

// Throws naming both hashes (or layer counts) when the table was made for other files.
void check_exit_table_matches(const ExitTable& t, const ModelIdentity& loaded);

}  // namespace navee
