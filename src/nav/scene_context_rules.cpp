// Scene-context rules from YAML, validated key by key: a typo or an impossible band must fail loudly with
// the file, the line and the key, never fall back silently to a default.

#include <navee/core/error.hpp>
#include <navee/nav/scene_context.hpp>

#include "core/yaml_error.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace navee::nav {
namespace {

struct Where {
  const std::string& source;
  std::string key;  // dotted path of the node, e.g. "contexts[1] (crosswalk).enter_distance_m"
};

[[noreturn]] void fail_at(const Where& w, const YAML::Node& node, std::string_view what) {
  yaml::fail_at(w.source, node, w.key, what);
}

using yaml::scalar_text;

double read_non_negative(const Where& w, const YAML::Node& node) {
  return yaml::read_non_negative(w.source, node, w.key);
}

int read_int(const Where& w, const YAML::Node& node) {
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    fail_at(w, node, fmt::format("expected an integer, got '{}'", scalar_text(node)));
  }
}

std::string read_name(const Where& w, const YAML::Node& node) {
  if (!node.IsScalar() || node.Scalar().empty()) fail_at(w, node, "expected a non-empty name");
  const std::string& s = node.Scalar();
  const bool ok = std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
  if (!ok) fail_at(w, node, fmt::format("expected a snake_case name (a-z, 0-9, _), got '{}'", s));
  return s;
}

void reject_unknown_keys(const Where& w, const YAML::Node& map, std::initializer_list<std::string_view> known) {
  for (const auto& kv : map) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("<complex key>");
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (std::string_view k : known) list += fmt::format("{}{}", list.empty() ? "" : ", ", k);
      fail_at(w, kv.first, fmt::format("unknown key '{}' (expected one of: {})", key, list));
    }
  }
}

Where child(const Where& w, std::string_view key) { return Where{w.source, fmt::format("{}.{}", w.key, key)}; }

ContextRule read_rule(const std::string& source, const YAML::Node& node, size_t index) {
  Where w{source, fmt::format("contexts[{}]", index)};
  if (!node.IsMap()) fail_at(w, node, "expected a map with name, events, priority, horizon and enter keys");
  if (node["name"]) w.key += fmt::format(" ({})", scalar_text(node["name"]));
  reject_unknown_keys(w, node,
                      {"name", "events", "priority", "horizon_m", "horizon_s", "enter_distance_m", "enter_time_s",
                       "leave_distance_m", "release_margin_m", "min_dwell_s"});
  const auto require = [&](std::string_view key) {
    const YAML::Node n = node[std::string(key)];
    if (!n) fail_at(w, node, fmt::format("missing required key '{}'", key));
    return n;
  };
  ContextRule rule;
  rule.name = read_name(child(w, "name"), require("name"));

  const YAML::Node events = require("events");
  const Where we = child(w, "events");
  if (!events.IsSequence() || events.size() == 0) fail_at(we, events, "expected a non-empty list of event kinds");
  for (size_t i = 0; i < events.size(); ++i) {
    const Where wi{source, fmt::format("{}[{}]", we.key, i)};
    const std::string name = scalar_text(events[i]);
    const auto kind = event_kind_from_string(name);
    if (!kind) {
      std::string list;
      for (EventKind k : kAllEventKinds) list += fmt::format("{}{}", list.empty() ? "" : ", ", to_string(k));
      fail_at(wi, events[i], fmt::format("unknown event kind '{}' (expected one of: {})", name, list));
    }
    if (std::find(rule.events.begin(), rule.events.end(), *kind) != rule.events.end()) {
      fail_at(wi, events[i], fmt::format("event kind '{}' listed twice", name));
    }
    rule.events.push_back(*kind);
  }

  rule.priority = read_int(child(w, "priority"), require("priority"));
  if (const YAML::Node n = node["horizon_m"]) rule.horizon_m = read_non_negative(child(w, "horizon_m"), n);
  if (const YAML::Node n = node["horizon_s"]) rule.horizon_s = read_non_negative(child(w, "horizon_s"), n);
  if (!rule.horizon_m && !rule.horizon_s) fail_at(w, node, "needs a horizon: horizon_m and/or horizon_s");
  const YAML::Node enter = require("enter_distance_m");
  rule.enter_distance_m = read_non_negative(child(w, "enter_distance_m"), enter);
  if (rule.horizon_m && rule.enter_distance_m > *rule.horizon_m) {
    fail_at(child(w, "enter_distance_m"), enter,
            fmt::format("{} exceeds horizon_m {}: a context cannot start before it is announced",
                        rule.enter_distance_m, *rule.horizon_m));
  }
  if (const YAML::Node n = node["enter_time_s"]) {
    rule.enter_time_s = read_non_negative(child(w, "enter_time_s"), n);
    if (rule.horizon_s && *rule.enter_time_s > *rule.horizon_s) {
      fail_at(child(w, "enter_time_s"), n,
              fmt::format("{} exceeds horizon_s {}: a context cannot start before it is announced",
                          *rule.enter_time_s, *rule.horizon_s));
    }
  }
  if (const YAML::Node n = node["leave_distance_m"]) rule.leave_distance_m = read_non_negative(child(w, "leave_distance_m"), n);
  if (const YAML::Node n = node["release_margin_m"]) rule.release_margin_m = read_non_negative(child(w, "release_margin_m"), n);
  if (const YAML::Node n = node["min_dwell_s"]) rule.min_dwell_s = read_non_negative(child(w, "min_dwell_s"), n);
  return rule;
}

}  // namespace

SceneContextRules parse_scene_context_rules(std::string_view yaml_text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    fail("{}:{}: invalid YAML: {}", source_name, e.mark.line + 1, e.msg);
  }
  const Where top{source_name, "<top level>"};
  if (!root.IsMap()) fail_at(top, root, "expected a map with the keys default_context and contexts");
  reject_unknown_keys(top, root, {"default_context", "contexts"});

  SceneContextRules rules;
  rules.source = source_name;
  if (const YAML::Node d = root["default_context"]) {
    const Where w{source_name, "default_context"};
    if (!d.IsMap()) fail_at(w, d, "expected a map with name and min_dwell_s");
    reject_unknown_keys(w, d, {"name", "min_dwell_s"});
    if (const YAML::Node n = d["name"]) rules.default_context = read_name(child(w, "name"), n);
    if (const YAML::Node n = d["min_dwell_s"]) rules.default_min_dwell_s = read_non_negative(child(w, "min_dwell_s"), n);
  }
  const YAML::Node contexts = root["contexts"];
  if (!contexts) fail_at(top, root, "missing required key 'contexts'");
  if (!contexts.IsSequence()) fail_at(Where{source_name, "contexts"}, contexts, "expected a list of context rules");
  std::set<std::string> names{rules.default_context};
  for (size_t i = 0; i < contexts.size(); ++i) {
    ContextRule rule = read_rule(source_name, contexts[i], i);
    if (!names.insert(rule.name).second) {
      fail_at(Where{source_name, fmt::format("contexts[{}].name", i)}, contexts[i]["name"],
              fmt::format("context '{}' is defined twice (or is the default context's name)", rule.name));
    }
    rules.contexts.push_back(std::move(rule));
  }
  return rules;
}

SceneContextRules load_scene_context_rules(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("{}: cannot open scene-context rules", file.string());
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene_context_rules(text.str(), file.string());
}

}  // namespace navee::nav
