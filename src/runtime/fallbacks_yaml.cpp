// Fallback configuration <-> YAML. The runtime's safety depends on this file, so nothing is guessed:
// unknown keys, wrong types, negative numbers and unknown actions are errors naming the file, the line and
// the key; every absent key takes the documented default (config/fallbacks.yaml).

#include <navee/core/error.hpp>
#include <navee/runtime/fallbacks.hpp>

#include "core/yaml_error.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace navee::runtime {

namespace {

class FallbackReader {
 public:
  FallbackReader(std::string source, std::filesystem::path base) : source_(std::move(source)), base_(std::move(base)) {}

  void keys(const YAML::Node& node, const std::string& where, std::initializer_list<const char*> allowed) const {
    if (!node.IsMap()) yaml::fail_at(source_, node, where, "expected a mapping");
    const std::set<std::string> ok(allowed.begin(), allowed.end());
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (!ok.contains(key)) {
        std::string list;
        for (const char* a : allowed) list += fmt::format("{}{}", list.empty() ? "" : ", ", a);
        yaml::fail_at(source_, kv.first, where.empty() ? key : where + "." + key,
                      fmt::format("unknown key (expected one of: {})", list));
      }
    }
  }

  double number(const YAML::Node& node, const std::string& key) const {
    return yaml::read_non_negative(source_, node, key);
  }

  int count(const YAML::Node& node, const std::string& key, int min) const {
    const double v = number(node, key);
    // The range check first: converting a double past INT_MAX to int is undefined behaviour.
    if (v > static_cast<double>(std::numeric_limits<int>::max()) || v != std::floor(v) || v < min)
      yaml::fail_at(source_, node, key, fmt::format("expected a whole number >= {}, got {}", min, yaml::scalar_text(node)));
    return static_cast<int>(v);
  }

  std::string word(const YAML::Node& node, const std::string& key, std::initializer_list<const char*> choices) const {
    const std::string v = node.IsScalar() ? node.Scalar() : std::string();
    for (const char* c : choices)
      if (v == c) return v;
    std::string list;
    for (const char* c : choices) list += fmt::format("{}{}", list.empty() ? "" : " | ", c);
    yaml::fail_at(source_, node, key, fmt::format("expected {}, got '{}'", list, yaml::scalar_text(node)));
  }

  std::vector<std::string> ids(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence()) yaml::fail_at(source_, node, key, "expected a list of task ids");
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (const auto& item : node) {
      if (!item.IsScalar() || item.Scalar().empty()) yaml::fail_at(source_, item, key, "expected a task id");
      if (!seen.insert(item.Scalar()).second)
        yaml::fail_at(source_, item, key, fmt::format("task '{}' is listed twice", item.Scalar()));
      out.push_back(item.Scalar());
    }
    return out;
  }

  std::filesystem::path path(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar() || node.Scalar().empty()) yaml::fail_at(source_, node, key, "expected a file path");
    const std::filesystem::path p = node.Scalar();
    return p.is_absolute() ? p : base_ / p;
  }

  StaleAction stale(const YAML::Node& node, const std::string& where, double& max_age) const {
    keys(node, where, {"max_age_s", "action", "table"});
    StaleAction a;
    if (node["max_age_s"]) max_age = number(node["max_age_s"], where + ".max_age_s");
    if (node["action"] && word(node["action"], where + ".action", {"full_depth", "table"}) == "table")
      a.kind = StaleAction::Kind::Table;
    if (node["table"]) a.table = path(node["table"], where + ".table");
    if (a.kind == StaleAction::Kind::Table && a.table.empty())
      yaml::fail_at(source_, node, where + ".table", "action: table needs `table: FILE` (a conservative exit table)");
    if (a.kind == StaleAction::Kind::FullDepth && !a.table.empty())
      yaml::fail_at(source_, node["table"], where + ".table", "given, but action is full_depth (set action: table)");
    return a;
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::filesystem::path base_;
};

std::string read_file(const std::filesystem::path& file, const char* what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("{}: cannot open ({})", file.string(), what);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

YAML::Node parse_yaml(std::string_view text, const std::string& source) {
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    fail("{}:{}: {}", source, e.mark.line + 1, e.msg);
  }
}

std::map<std::string, std::vector<std::string>> context_tasks_from(const YAML::Node& root, const FallbackReader& r) {
  std::map<std::string, std::vector<std::string>> out;
  r.keys(root, "", {"contexts"});
  const YAML::Node ctx = root["contexts"];
  if (!ctx || !ctx.IsMap()) yaml::fail_at(r.source(), root, "contexts", "expected a mapping of scene context -> task list");
  for (const auto& kv : ctx) {
    const std::string name = kv.first.as<std::string>();
    if (out.contains(name)) yaml::fail_at(r.source(), kv.first, "contexts." + name, "context listed twice");
    out[name] = r.ids(kv.second, "contexts." + name);
  }
  return out;
}

}  // namespace

std::map<std::string, std::vector<std::string>> load_context_tasks(const std::filesystem::path& file) {
  const std::string text = read_file(file, "the scene context -> tasks map");
  const FallbackReader r(file.string(), file.parent_path());
  return context_tasks_from(parse_yaml(text, file.string()), r);
}

FallbackConfig parse_fallback_config(std::string_view yaml_text, const std::string& source_name,
                                     const std::filesystem::path& base_dir) {
  const YAML::Node root = parse_yaml(yaml_text, source_name);
  FallbackConfig c;
  c.source = source_name;
  if (root.IsNull()) return c;  // an empty file: every default
  const FallbackReader r(source_name, base_dir);
  r.keys(root, "", {"stale_pose", "stale_route", "missing_context", "confidence", "deadline", "no_roi"});
  if (const auto n = root["stale_pose"]) c.stale_pose = r.stale(n, "stale_pose", c.pose_max_age_s);
  if (const auto n = root["stale_route"]) c.stale_route = r.stale(n, "stale_route", c.route_max_age_s);
  if (const auto n = root["missing_context"]) {
    r.keys(n, "missing_context", {"contexts", "tasks"});
    if (const auto file = n["contexts"]) {
      const std::filesystem::path p = r.path(file, "missing_context.contexts");
      // A missing map is this file's error (the line that names it); errors inside the map name the map.
      if (!std::filesystem::is_regular_file(p))
        yaml::fail_at(source_name, file, "missing_context.contexts",
                      fmt::format("cannot open {} (the scene context -> tasks map)", p.string()));
      c.context_default_tasks = load_context_tasks(p);
    }
    if (n["tasks"]) c.default_tasks = r.ids(n["tasks"], "missing_context.tasks");
  }
  if (const auto n = root["confidence"]) {
    r.keys(n, "confidence", {"tau", "step"});
    if (n["tau"]) {
      c.confidence_tau = r.number(n["tau"], "confidence.tau");
      if (c.confidence_tau > 1.0)
        yaml::fail_at(source_name, n["tau"], "confidence.tau", fmt::format("expected a probability in [0, 1], got {}", c.confidence_tau));
    }
    if (n["step"]) c.escalation_step = r.count(n["step"], "confidence.step", 0);
  }
  if (const auto n = root["deadline"]) {
    r.keys(n, "deadline", {"deadline_ms", "queue_capacity", "start_late"});
    if (n["deadline_ms"]) c.deadline_ms = r.number(n["deadline_ms"], "deadline.deadline_ms");
    if (n["queue_capacity"]) c.queue_capacity = r.count(n["queue_capacity"], "deadline.queue_capacity", 1);
    if (n["start_late"]) c.drop_if_started_late = r.word(n["start_late"], "deadline.start_late", {"run", "drop"}) == "drop";
  }
  if (const auto n = root["no_roi"]) c.no_roi_skip = r.word(n, "no_roi", {"full_depth", "skip"}) == "skip";
  return c;
}

FallbackConfig load_fallback_config(const std::filesystem::path& file) {
  return parse_fallback_config(read_file(file, "fallback configuration"), file.string(), file.parent_path());
}

}  // namespace navee::runtime
