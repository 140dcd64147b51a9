// Task definitions from YAML (config/tasks/*.yaml), validated key by key. A typo in a task file silently
// falling back to a default would profile the wrong question for hours, so every problem is an error that
// names the file, the line and the key.

#include <navee/core/error.hpp>
#include <navee/ee/task.hpp>

#include "core/yaml_error.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>

namespace navee {
namespace {

// A task file is a few kilobytes; anything far bigger is not a task file (and would only be slow to parse).
constexpr std::uintmax_t kMaxTaskFileBytes = 4u << 20;
// Generate mode decodes this many tokens at most per question: answers are a word or two, and a bound keeps
// a typo ("max_answer_tokens: 80000") from turning profiling into open-ended generation.
constexpr int kMaxAnswerTokensLimit = 256;

struct Where {
  const std::string& source;
  std::string key;  // dotted path of the node, e.g. "tasks[1] (cyclist).labels[0].answers[2]"
};

[[noreturn]] void fail_at(const Where& w, const YAML::Node& node, std::string_view what) {
  yaml::fail_at(w.source, node, w.key, what);
}

std::string line_of(const std::string& source, const YAML::Node& node) { return yaml::location(source, node); }

Where child(const Where& w, std::string_view key) { return Where{w.source, fmt::format("{}.{}", w.key, key)}; }
Where item(const Where& w, size_t index) { return Where{w.source, fmt::format("{}[{}]", w.key, index)}; }

using yaml::scalar_text;

std::string join(std::initializer_list<std::string_view> items) {
  std::string s;
  for (std::string_view k : items) s += fmt::format("{}{}", s.empty() ? "" : ", ", k);
  return s;
}

// Also catches a key given twice: yaml-cpp keeps both and answers lookups with the first, so the second
// would be ignored without a word.
void reject_unknown_keys(const Where& w, const YAML::Node& map, std::initializer_list<std::string_view> known) {
  std::set<std::string> seen;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) fail_at(w, kv.first, "expected a plain key");
    const std::string& key = kv.first.Scalar();
    if (std::find(known.begin(), known.end(), key) == known.end())
      fail_at(w, kv.first, fmt::format("unknown key '{}' (expected one of: {})", key, join(known)));
    if (!seen.insert(key).second) fail_at(child(w, key), kv.first, fmt::format("key '{}' is given twice", key));
  }
}

YAML::Node require(const Where& w, const YAML::Node& map, std::string_view key) {
  const YAML::Node n = map[std::string(key)];
  if (!n) fail_at(w, map, fmt::format("missing required key '{}'", key));
  return n;
}

bool is_blank(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; });
}

std::string read_text(const Where& w, const YAML::Node& node) {
  if (!node.IsScalar() || is_blank(node.Scalar())) fail_at(w, node, "expected a non-empty string");
  return node.Scalar();
}

// Task ids and label names end up in manifests, profile JSON/CSV columns and exit tables: keep them plain.
std::string read_name(const Where& w, const YAML::Node& node) {
  if (!node.IsScalar() || node.Scalar().empty()) fail_at(w, node, "expected a non-empty name");
  const std::string& s = node.Scalar();
  const bool ok = std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
  if (!ok) fail_at(w, node, fmt::format("expected a snake_case name (a-z, 0-9, _), got '{}'", s));
  return s;
}

// The tokenizer adds the leading space itself (the answer continues the prompt); a space written into the
// answer would become a second one.
std::string read_answer(const Where& w, const YAML::Node& node) {
  const std::string s = read_text(w, node);
  if (std::isspace(static_cast<unsigned char>(s.front())) != 0 || std::isspace(static_cast<unsigned char>(s.back())) != 0)
    fail_at(w, node, fmt::format("answer '{}' has leading or trailing whitespace (the leading space is added when "
                                 "it is tokenized as the prompt's continuation)", s));
  return s;
}

std::string lower_ascii(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

double read_margin(const Where& w, const YAML::Node& node) {
  return yaml::read_non_negative(w.source, node, w.key, "a number >= 0 (a share of the box's size)");
}

int read_int_in(const Where& w, const YAML::Node& node, int lo, int hi) {
  int v = 0;
  try {
    v = node.as<int>();
  } catch (const YAML::Exception&) {
    fail_at(w, node, fmt::format("expected an integer in [{}, {}], got '{}'", lo, hi, scalar_text(node)));
  }
  if (v < lo || v > hi) fail_at(w, node, fmt::format("expected an integer in [{}, {}], got {}", lo, hi, v));
  return v;
}

CropPolicy::Mode read_crop_mode(const Where& w, const YAML::Node& node) {
  const std::string name = scalar_text(node);
  if (name == "frame") return CropPolicy::Mode::Frame;
  if (name == "box") return CropPolicy::Mode::Box;
  fail_at(w, node, fmt::format("unknown crop mode '{}' (expected frame or box)", name));
}

// `crop: frame`, `crop: box` (default margin and size) or `crop: {mode: box, margin: 0.25, min_size: 32}`.
CropPolicy read_crop(const Where& w, const YAML::Node& node) {
  CropPolicy crop;
  if (node.IsScalar()) {
    crop.mode = read_crop_mode(w, node);
    return crop;
  }
  if (!node.IsMap()) fail_at(w, node, "expected frame, box, or a map with mode, margin and min_size");
  reject_unknown_keys(w, node, {"mode", "margin", "min_size"});
  crop.mode = read_crop_mode(child(w, "mode"), require(w, node, "mode"));
  const YAML::Node margin = node["margin"];
  const YAML::Node min_size = node["min_size"];
  if (crop.mode == CropPolicy::Mode::Frame) {
    // Probably meant `mode: box`: a margin around the whole frame means nothing.
    for (const auto& [key, n] : {std::pair{"margin", margin}, std::pair{"min_size", min_size}})
      if (n) fail_at(child(w, key), n, fmt::format("'{}' applies only to mode: box", key));
    return crop;
  }
  if (margin) crop.margin = read_margin(child(w, "margin"), margin);
  if (min_size) crop.min_size = read_int_in(child(w, "min_size"), min_size, 0, 1 << 16);
  return crop;
}

TaskLabel read_label(const Where& w_in, const YAML::Node& node) {
  Where w = w_in;
  if (!node.IsMap()) fail_at(w, node, "expected a map with name and answers, e.g. {name: red, answers: [Red, red]}");
  reject_unknown_keys(w, node, {"name", "answers"});
  TaskLabel label;
  label.name = read_name(child(w, "name"), require(w, node, "name"));
  w.key += fmt::format(" ({})", label.name);
  const Where wa = child(w, "answers");
  const YAML::Node answers = require(w, node, "answers");
  if (!answers.IsSequence() || answers.size() == 0) fail_at(wa, answers, "expected a non-empty list of answer strings");
  for (size_t i = 0; i < answers.size(); ++i) {
    std::string answer = read_answer(item(wa, i), answers[i]);
    // The same form twice would count its probability twice.
    if (std::find(label.answers.begin(), label.answers.end(), answer) != label.answers.end())
      fail_at(item(wa, i), answers[i], fmt::format("answer '{}' is listed twice", answer));
    label.answers.push_back(std::move(answer));
  }
  return label;
}

TaskDefinition read_task(const std::string& source, const YAML::Node& node, size_t index) {
  Where w{source, fmt::format("tasks[{}]", index)};
  if (!node.IsMap()) fail_at(w, node, "expected a map with id, question and labels");
  // Named by its id in every message (when it has one), so that an error in the fifth task is easy to find.
  if (const YAML::Node id = node["id"]; id && id.IsScalar()) w.key += fmt::format(" ({})", id.Scalar());
  reject_unknown_keys(w, node, {"id", "description", "question", "labels", "scoring", "crop", "max_answer_tokens"});
  TaskDefinition task;
  task.source = line_of(source, node);
  task.id = read_name(child(w, "id"), require(w, node, "id"));
  if (const YAML::Node n = node["description"]) {
    if (!n.IsScalar()) fail_at(child(w, "description"), n, "expected a string");
    task.description = n.Scalar();
  }
  task.question = read_text(child(w, "question"), require(w, node, "question"));

  const Where wl = child(w, "labels");
  const YAML::Node labels = require(w, node, "labels");
  if (!labels.IsSequence()) fail_at(wl, labels, "expected a list of labels");
  // A one-label task is always right: its accuracy says nothing about any exit layer.
  if (labels.size() < 2) fail_at(wl, labels, fmt::format("expected at least 2 labels, got {}", labels.size()));
  std::map<std::string, std::string> answer_owner;  // lower-cased answer -> label name
  for (size_t i = 0; i < labels.size(); ++i) {
    TaskLabel label = read_label(item(wl, i), labels[i]);
    if (task.label_index(label.name) >= 0)
      fail_at(item(wl, i), labels[i]["name"], fmt::format("label '{}' is defined twice", label.name));
    // Generate mode matches case-insensitively, and first-token mode could not tell the two apart either.
    for (size_t a = 0; a < label.answers.size(); ++a) {
      const auto [it, fresh] = answer_owner.emplace(lower_ascii(label.answers[a]), label.name);
      if (!fresh && it->second != label.name)
        fail_at(Where{source, fmt::format("{}[{}] ({}).answers[{}]", wl.key, i, label.name, a)}, labels[i]["answers"][a],
                fmt::format("answer '{}' of label '{}' is also an answer of label '{}' (compared ignoring case)",
                            label.answers[a], label.name, it->second));
    }
    task.labels.push_back(std::move(label));
  }

  if (const YAML::Node n = node["scoring"]) {
    const auto mode = scoring_mode_from_name(scalar_text(n));
    if (!mode)
      fail_at(child(w, "scoring"), n,
              fmt::format("unknown scoring mode '{}' (expected first-token, sequence or generate)", scalar_text(n)));
    task.scoring = *mode;
  }
  if (const YAML::Node n = node["crop"]) task.crop = read_crop(child(w, "crop"), n);
  if (const YAML::Node n = node["max_answer_tokens"])
    task.max_answer_tokens = read_int_in(child(w, "max_answer_tokens"), n, 1, kMaxAnswerTokensLimit);
  return task;
}

std::vector<TaskDefinition> parse_task_file(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) fail("{}: cannot read task file: {}", source, ec.message());
  if (size > kMaxTaskFileBytes) fail("{}: {} bytes is too large for a task file (at most {})", source, size, kMaxTaskFileBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open task file", source);
  std::ostringstream text;
  text << in.rdbuf();

  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    fail("{}:{}: invalid YAML: {}", source, e.mark.line + 1, e.msg);
  }
  const Where top{source, "<top level>"};
  if (!root.IsMap()) fail_at(top, root, "expected a map with the key tasks");
  reject_unknown_keys(top, root, {"tasks"});
  const YAML::Node tasks = require(top, root, "tasks");
  const Where wt{source, "tasks"};
  if (!tasks.IsSequence() || tasks.size() == 0) fail_at(wt, tasks, "expected a non-empty list of tasks");
  std::vector<TaskDefinition> out;
  for (size_t i = 0; i < tasks.size(); ++i) out.push_back(read_task(source, tasks[i], i));
  return out;
}

// Files as given; folders: their *.yaml files, sorted by name so that the order (and any error) is the
// same on every machine.
std::vector<std::filesystem::path> expand_paths(std::span<const std::filesystem::path> paths) {
  std::vector<std::filesystem::path> files;
  for (const auto& p : paths) {
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) {
      std::vector<std::filesystem::path> found;
      // Stepped with error codes: an unreadable entry must become a message, not an uncaught exception.
      for (std::filesystem::directory_iterator it(p, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code ec_entry;
        if (it->path().extension() == ".yaml" && it->is_regular_file(ec_entry)) found.push_back(it->path());
      }
      if (ec) fail("{}: cannot list the task folder: {}", p.string(), ec.message());
      if (found.empty()) fail("{}: the folder holds no *.yaml task files", p.string());
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (std::filesystem::exists(p, ec)) {
      files.push_back(p);
    } else {
      fail("{}: no such task file or folder", p.string());
    }
  }
  return files;
}

}  // namespace

std::vector<TaskDefinition> load_tasks(const std::filesystem::path& path) { return load_tasks(std::span(&path, 1)); }

std::vector<TaskDefinition> load_tasks(std::span<const std::filesystem::path> paths) {
  if (paths.empty()) fail("no task files given");
  std::vector<TaskDefinition> all;
  for (const auto& file : expand_paths(paths)) {
    for (auto& task : parse_task_file(file)) {
      for (const auto& other : all)
        if (other.id == task.id) fail("{}: id: task '{}' is defined twice (first at {})", task.source, task.id, other.source);
      all.push_back(std::move(task));
    }
  }
  return all;
}

}  // namespace navee
