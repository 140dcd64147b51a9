// The COCO category -> task/label mapping (YAML), validated key by key: a typo in a mapping would
// silently drop a category from a task, so unknown keys, empty lists and repeated tasks are errors that
// name the file, the line and the key.

#include <navee/core/error.hpp>
#include <navee/io/dataset_import.hpp>

#include "core/yaml_error.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

namespace navee {
namespace {

struct Where {
  std::string source;
  [[noreturn]] void fail_at(const YAML::Node& node, std::string_view key, std::string_view what) const {
    yaml::fail_at(source, node, key, what);
  }
};

std::string read_name(const Where& w, const YAML::Node& node, std::string_view key) {
  if (!node || !node.IsScalar() || node.Scalar().empty()) w.fail_at(node, key, "expected a non-empty string");
  return node.Scalar();
}

void reject_unknown_keys(const Where& w, const YAML::Node& map, std::string_view where,
                         std::initializer_list<std::string_view> known) {
  for (const auto& entry : map) {
    const std::string key = yaml::scalar_text(entry.first);
    bool ok = false;
    for (const std::string_view k : known) ok = ok || key == k;
    if (!ok) {
      std::string list;
      for (const std::string_view k : known) list += fmt::format("{}{}", list.empty() ? "" : ", ", k);
      w.fail_at(entry.first, where, fmt::format("unknown key '{}' (expected {})", key, list));
    }
  }
}

CocoTaskMapping read_task(const Where& w, const YAML::Node& node, size_t index) {
  const std::string where = fmt::format("tasks[{}]", index);
  if (!node.IsMap()) w.fail_at(node, where, "expected a map with task, mode and categories");
  reject_unknown_keys(w, node, where, {"task", "mode", "categories", "label_present", "label_absent"});
  CocoTaskMapping t;
  t.task = read_name(w, node["task"], where + ".task");
  const std::string here = fmt::format("tasks[{}] ({})", index, t.task);
  if (const YAML::Node mode = node["mode"]) {
    const std::string m = read_name(w, mode, here + ".mode");
    if (m == "object") {
      t.mode = CocoTaskMapping::Mode::Object;
    } else if (m == "presence") {
      t.mode = CocoTaskMapping::Mode::Presence;
    } else {
      w.fail_at(mode, here + ".mode", fmt::format("unknown mode '{}' (expected object or presence)", m));
    }
  }
  const YAML::Node categories = node["categories"];
  if (!categories) w.fail_at(node, here, "missing 'categories'");
  if (t.mode == CocoTaskMapping::Mode::Object) {
    if (!categories.IsMap() || categories.size() == 0) {
      w.fail_at(categories, here + ".categories", "object mode needs a non-empty map {category: label}");
    }
    for (const auto& entry : categories) {
      const std::string category = read_name(w, entry.first, here + ".categories");
      t.object_labels[category] = read_name(w, entry.second, here + ".categories." + category);
    }
    if (node["label_present"] || node["label_absent"]) {
      w.fail_at(node, here, "label_present/label_absent belong to presence mode (object mode labels each category)");
    }
  } else {
    if (!categories.IsSequence() || categories.size() == 0) {
      w.fail_at(categories, here + ".categories", "presence mode needs a non-empty list of categories");
    }
    std::set<std::string> seen;
    for (const auto& c : categories) {
      std::string name = read_name(w, c, here + ".categories");
      if (!seen.insert(name).second) w.fail_at(c, here + ".categories", fmt::format("category '{}' listed twice", name));
      t.presence_categories.push_back(std::move(name));
    }
    if (const YAML::Node n = node["label_present"]) t.label_present = read_name(w, n, here + ".label_present");
    if (const YAML::Node n = node["label_absent"]) t.label_absent = read_name(w, n, here + ".label_absent");
    if (t.label_present == t.label_absent) {
      w.fail_at(node, here, fmt::format("label_present and label_absent are both '{}'", t.label_present));
    }
  }
  return t;
}

}  // namespace

CocoMapping load_coco_mapping(const std::filesystem::path& path) {
  const Where w{path.string()};
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::BadFile&) {
    fail("{}: cannot open the COCO mapping", path.string());
  } catch (const YAML::Exception& e) {
    fail("{}: not valid YAML: {}", path.string(), e.what());
  }
  if (!root.IsMap()) w.fail_at(root, "<top>", "expected a map with 'tasks' (and optionally 'min_box_size')");
  reject_unknown_keys(w, root, "<top>", {"tasks", "min_box_size"});
  CocoMapping mapping;
  mapping.source = path;
  const YAML::Node tasks = root["tasks"];
  if (!tasks || !tasks.IsSequence() || tasks.size() == 0) w.fail_at(root, "tasks", "expected a non-empty list");
  std::set<std::string> ids;
  for (size_t i = 0; i < tasks.size(); ++i) {
    CocoTaskMapping t = read_task(w, tasks[i], i);
    if (!ids.insert(t.task).second) w.fail_at(tasks[i], "tasks", fmt::format("task '{}' is mapped twice", t.task));
    mapping.tasks.push_back(std::move(t));
  }
  if (const YAML::Node n = root["min_box_size"]) {
    double v = -1;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      w.fail_at(n, "min_box_size", "expected a number >= 0");
    }
    if (!std::isfinite(v) || v < 0) w.fail_at(n, "min_box_size", "expected a number >= 0");
    mapping.min_box_size = v;
  }
  return mapping;
}

}  // namespace navee
