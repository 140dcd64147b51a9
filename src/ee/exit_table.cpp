// The exit table's lookups, its construction from a selection, files, and the model check the runtime
// makes before trusting it.

#include <navee/core/atomic_file.hpp>
#include <navee/core/error.hpp>
#include <navee/ee/exit_table.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

namespace navee {

namespace {

bool same_hash(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace

const ExitTableEntry& ExitTable::entry(std::string_view task) const {
  for (const ExitTableEntry& e : tasks)
    if (e.task == task) return e;
  std::string known;
  for (const ExitTableEntry& e : tasks) known += (known.empty() ? "" : ", ") + e.task;
  fail("exit table has no task '{}' (known: {})", task, known.empty() ? "(none)" : known);
}

ExitTableEntry make_exit_table_entry(const SelectionResult& r, const SelectionOptions& options) {
  ExitTableEntry e;
  e.task = r.task;
  e.exit_layer = r.exit_layer;
  e.policy = std::string(selection_policy_name(r.policy));
  // Only the parameters the policy read, so that the table says what the exit depends on.
  switch (r.policy) {
    case SelectionPolicy::Paper: break;
    case SelectionPolicy::Tolerance: e.epsilon = options.epsilon; break;
    case SelectionPolicy::Risk:
      e.epsilon = options.epsilon;
      e.delta = options.delta;
      break;
    case SelectionPolicy::Fraction: e.fraction = options.fraction; break;
    case SelectionPolicy::Confidence: e.tau = options.tau; break;
  }
  e.select_accuracy = r.select_accuracy;
  e.test_accuracy = r.test_accuracy;
  e.full_test_accuracy = r.full_test_accuracy;
  e.expected_latency_ms = r.expected_latency_ms;
  e.full_latency_ms = r.full_latency_ms;
  return e;
}

ExitTable load_exit_table(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open exit table", path.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail("{}: cannot read exit table", path.string());
  return exit_table_from_yaml(text.str(), path.string());
}

void save_exit_table(const std::filesystem::path& path, const ExitTable& t) {
  const std::string yaml = exit_table_to_yaml(t);
  // Refuse to write what the runtime would refuse to load (the loader's message names the problem).
  exit_table_from_yaml(yaml, path.string() + " (being written)");
  write_text_file_atomically(path, yaml);
}

void check_exit_table_matches(const ExitTable& t, const ModelIdentity& loaded) {
  const ModelIdentity& m = t.model;
  if (!same_hash(m.model_sha256, loaded.model_sha256))
    fail("exit table was made for model {} (sha256 {}), but the loaded model {} has sha256 {}", m.model_path,
         m.model_sha256, loaded.model_path, loaded.model_sha256.empty() ? "(not computed)" : loaded.model_sha256);
  if (!same_hash(m.mmproj_sha256, loaded.mmproj_sha256))
    fail("exit table was made for mmproj {} (sha256 {}), but the loaded mmproj {} has sha256 {}",
         m.mmproj_path.empty() ? "(none)" : m.mmproj_path, m.mmproj_sha256.empty() ? "(none)" : m.mmproj_sha256,
         loaded.mmproj_path.empty() ? "(none)" : loaded.mmproj_path,
         loaded.mmproj_sha256.empty() ? "(none)" : loaded.mmproj_sha256);
  if (m.n_layers != loaded.n_layers)
    fail("exit table was made for a model of {} layers, but the loaded model {} has {}", m.n_layers,
         loaded.model_path, loaded.n_layers);
  if (m.architecture != loaded.architecture)
    fail("exit table was made for architecture '{}', but the loaded model {} is '{}'", m.architecture,
         loaded.model_path, loaded.architecture);
}

}  // namespace navee
