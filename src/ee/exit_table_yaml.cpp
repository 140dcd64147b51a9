// Exit table <-> YAML. The runtime acts on this file, so the loader trusts nothing: unknown and missing
// keys, types, ranges, duplicates and dangling references are errors naming the source, the line and the
// key. Numbers are written in their shortest round-trip form, so a saved table reloads equal.

#include <navee/core/error.hpp>
#include <navee/ee/exit_table.hpp>

#include <fmt/format.h>
#include "core/yaml_error.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <set>

namespace navee {

namespace {

// ---- writing ----

std::string number_text(double v, const std::string& what) {
  if (!std::isfinite(v)) fail("exit table: {} is {}, expected a finite number", what, v);
  return fmt::format("{}", v);
}

void emit_entry(YAML::Emitter& out, const ExitTableEntry& e) {
  const auto number = [&](const char* key, double v) {
    out << YAML::Key << key << YAML::Value << number_text(v, fmt::format("task '{}' {}", e.task, key));
  };
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "task" << YAML::Value << e.task;
  out << YAML::Key << "exit_layer" << YAML::Value << e.exit_layer;
  out << YAML::Key << "policy" << YAML::Value << e.policy;
  number("epsilon", e.epsilon);
  number("delta", e.delta);
  number("fraction", e.fraction);
  number("tau", e.tau);
  number("select_accuracy", e.select_accuracy);
  number("test_accuracy", e.test_accuracy);
  number("full_test_accuracy", e.full_test_accuracy);
  number("expected_latency_ms", e.expected_latency_ms);
  number("full_latency_ms", e.full_latency_ms);
  out << YAML::EndMap;
}

// ---- reading ----

class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void error(const YAML::Node& at, std::string_view key, const std::string& message) const {
    fail("{}:{}: {}: {}", source_, yaml::line_of(at), key, message);
  }

  void map(const YAML::Node& node, std::string_view what, std::initializer_list<const char*> required,
           std::initializer_list<const char*> optional = {}) const {
    if (!node.IsMap()) error(node, what, "expected a mapping");
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = kv.first.Scalar();
      const auto known = [&](std::initializer_list<const char*> keys) {
        return std::any_of(keys.begin(), keys.end(), [&](const char* k) { return key == k; });
      };
      if (!known(required) && !known(optional))
        error(kv.first, what, fmt::format("unknown key '{}'", key));
      if (!seen.insert(key).second) error(kv.first, what, fmt::format("key '{}' given twice", key));
    }
    for (const char* key : required)
      if (!seen.count(key)) error(node, what, fmt::format("missing key '{}'", key));
  }

  std::string string(const YAML::Node& node, std::string_view key) const {
    if (!node.IsScalar()) error(node, key, "expected a string");
    return node.Scalar();
  }

  int64_t integer(const YAML::Node& node, std::string_view key, int64_t lo, int64_t hi) const {
    const std::string text = node.IsScalar() ? node.Scalar() : std::string();
    int64_t v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (!node.IsScalar() || text.empty() || ec != std::errc() || end != text.data() + text.size())
      error(node, key, fmt::format("expected an integer, found '{}'", text));
    if (v < lo || v > hi) error(node, key, fmt::format("{} is outside {}..{}", v, lo, hi));
    return v;
  }

  double number(const YAML::Node& node, std::string_view key, double lo, double hi) const {
    const std::string text = node.IsScalar() ? node.Scalar() : std::string();
    double v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (!node.IsScalar() || text.empty() || ec != std::errc() || end != text.data() + text.size() ||
        !std::isfinite(v))
      error(node, key, fmt::format("expected a number, found '{}'", text));
    if (v < lo || v > hi) error(node, key, fmt::format("{} is outside {}..{}", v, lo, hi));
    return v;
  }

  // A field that may be absent: `fallback` then.
  double optional_number(const YAML::Node& map, const char* key, double lo, double hi) const {
    const YAML::Node v = map[key];
    return v ? number(v, key, lo, hi) : 0.0;
  }

  std::string sha256(const YAML::Node& node, std::string_view key, bool may_be_empty) const {
    std::string s = string(node, key);
    if (s.empty() && may_be_empty) return s;
    const auto hex = [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; };
    if (s.size() != 64 || !std::all_of(s.begin(), s.end(), hex))
      error(node, key, fmt::format("'{}' is not a sha256 (64 hex digits)", s));
    return s;
  }

 private:
  const std::string& source_;
};

constexpr double kHuge = 1e300;

ModelIdentity read_model(const Reader& r, const YAML::Node& node) {
  r.map(node, "model", {"path", "sha256", "architecture", "n_layers"}, {"mmproj_path", "mmproj_sha256", "name"});
  ModelIdentity m;
  m.model_path = r.string(node["path"], "model.path");
  m.model_sha256 = r.sha256(node["sha256"], "model.sha256", false);
  if (node["mmproj_path"]) m.mmproj_path = r.string(node["mmproj_path"], "model.mmproj_path");
  if (node["mmproj_sha256"]) m.mmproj_sha256 = r.sha256(node["mmproj_sha256"], "model.mmproj_sha256", true);
  m.architecture = r.string(node["architecture"], "model.architecture");
  if (m.architecture.empty()) r.error(node["architecture"], "model.architecture", "empty");
  if (node["name"]) m.name = r.string(node["name"], "model.name");
  m.n_layers = static_cast<int>(r.integer(node["n_layers"], "model.n_layers", 1, 1 << 20));
  return m;
}

ExitTableEntry read_entry(const Reader& r, const YAML::Node& node, int n_layers) {
  r.map(node, "tasks[]", {"task", "exit_layer", "policy"},
        {"epsilon", "delta", "fraction", "tau", "select_accuracy", "test_accuracy", "full_test_accuracy",
         "expected_latency_ms", "full_latency_ms"});
  ExitTableEntry e;
  e.task = r.string(node["task"], "task");
  if (e.task.empty()) r.error(node["task"], "task", "empty task id");
  e.exit_layer = static_cast<int>(r.integer(node["exit_layer"], "exit_layer", 1, n_layers));
  e.policy = r.string(node["policy"], "policy");
  if (!selection_policy_from_name(e.policy))
    r.error(node["policy"], "policy",
            fmt::format("unknown policy '{}' (expected paper, tolerance, risk, fraction or confidence)", e.policy));
  e.epsilon = r.optional_number(node, "epsilon", 0, 1);
  e.delta = r.optional_number(node, "delta", 0, 1);
  e.fraction = r.optional_number(node, "fraction", 0, 1);
  e.tau = r.optional_number(node, "tau", 0, 1);
  e.select_accuracy = r.optional_number(node, "select_accuracy", 0, 1);
  e.test_accuracy = r.optional_number(node, "test_accuracy", 0, 1);
  e.full_test_accuracy = r.optional_number(node, "full_test_accuracy", 0, 1);
  e.expected_latency_ms = r.optional_number(node, "expected_latency_ms", 0, kHuge);
  e.full_latency_ms = r.optional_number(node, "full_latency_ms", 0, kHuge);
  return e;
}

}  // namespace

std::string exit_table_to_yaml(const ExitTable& t) {
  YAML::Emitter out;
  out << YAML::Comment("navee exit table: per task the decoder layer to exit at (navee select)");
  out << YAML::BeginMap;
  out << YAML::Key << "schema_version" << YAML::Value << ExitTable::kSchemaVersion;
  out << YAML::Key << "model" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "path" << YAML::Value << t.model.model_path;
  out << YAML::Key << "sha256" << YAML::Value << t.model.model_sha256;
  out << YAML::Key << "mmproj_path" << YAML::Value << t.model.mmproj_path;
  out << YAML::Key << "mmproj_sha256" << YAML::Value << t.model.mmproj_sha256;
  out << YAML::Key << "architecture" << YAML::Value << t.model.architecture;
  out << YAML::Key << "name" << YAML::Value << t.model.name;
  out << YAML::Key << "n_layers" << YAML::Value << t.model.n_layers;
  out << YAML::EndMap;
  out << YAML::Key << "tasks" << YAML::Value << YAML::BeginSeq;
  for (const ExitTableEntry& e : t.tasks) emit_entry(out, e);
  out << YAML::EndSeq;
  out << YAML::Key << "contexts" << YAML::Value << YAML::BeginMap;
  for (const auto& [context, tasks] : t.contexts) {
    out << YAML::Key << context << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const std::string& task : tasks) out << task;
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  out << YAML::EndMap;
  if (!out.good()) fail("exit table: cannot write YAML: {}", out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

ExitTable exit_table_from_yaml(std::string_view text, const std::string& source) {
  YAML::Node loaded;
  try {
    loaded = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    fail("{}:{}: not valid YAML: {}", source, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
  }
  // Read through a const node: yaml-cpp's non-const operator[] would add the keys it looks up.
  const YAML::Node& root = loaded;
  const Reader r(source);
  if (!root.IsMap()) r.error(root, "top level", "expected a mapping with schema_version, model, tasks, contexts");
  // The version first: a future layout should fail on its version, not on a renamed key.
  if (!root["schema_version"]) r.error(root, "top level", "missing key 'schema_version'");
  const int64_t version = r.integer(root["schema_version"], "schema_version", 0, 1 << 30);
  if (version != ExitTable::kSchemaVersion)
    r.error(root["schema_version"], "schema_version",
            fmt::format("{} is not supported (this build reads version {})", version, ExitTable::kSchemaVersion));
  r.map(root, "top level", {"schema_version", "model", "tasks"}, {"contexts"});

  ExitTable t;
  t.model = read_model(r, root["model"]);
  const YAML::Node tasks = root["tasks"];
  if (!tasks.IsSequence()) r.error(tasks, "tasks", "expected a list of {task, exit_layer, policy, ...}");
  for (const YAML::Node& node : tasks) {
    ExitTableEntry e = read_entry(r, node, t.model.n_layers);
    if (std::any_of(t.tasks.begin(), t.tasks.end(), [&](const ExitTableEntry& x) { return x.task == e.task; }))
      r.error(node["task"], "task", fmt::format("task '{}' listed twice", e.task));
    t.tasks.push_back(std::move(e));
  }

  if (const YAML::Node contexts = root["contexts"]) {
    if (contexts.IsNull()) return t;  // `contexts:` with nothing under it
    if (!contexts.IsMap()) r.error(contexts, "contexts", "expected a mapping of context -> [tasks]");
    for (const auto& kv : contexts) {
      const std::string context = r.string(kv.first, "contexts");
      const std::string key = "contexts." + context;
      if (t.contexts.count(context)) r.error(kv.first, key, "context listed twice");
      if (!kv.second.IsSequence()) r.error(kv.second, key, "expected a list of task ids");
      std::vector<std::string> names;
      for (const YAML::Node& task : kv.second) {
        std::string name = r.string(task, key);
        if (std::none_of(t.tasks.begin(), t.tasks.end(), [&](const ExitTableEntry& e) { return e.task == name; }))
          r.error(task, key, fmt::format("task '{}' is not in the table's tasks", name));
        if (std::find(names.begin(), names.end(), name) != names.end())
          r.error(task, key, fmt::format("task '{}' listed twice", name));
        names.push_back(std::move(name));
      }
      t.contexts.emplace(context, std::move(names));
    }
  }
  return t;
}

}  // namespace navee
