// Profile <-> JSON. The file is the hand-off between profiling runs (shards, MPI ranks, resumed runs) and
// selection, so everything is checked on load, and numbers round-trip exactly: nlohmann writes doubles
// in their shortest round-trip form, and floats are written as a double that rounds back to them, so a
// saved and reloaded profile compares equal to the original (merge and resume equivalence rely on that).
//
// Layout: top-level fields one per line, one sample per line (readable, diffable, streamable by eye).

#include <navee/core/atomic_file.hpp>
#include <navee/core/error.hpp>
#include <navee/ee/profile.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_set>

namespace navee {

namespace {

using Json = nlohmann::ordered_json;

constexpr std::array<std::string_view, 3> kScoringModes{"first-token", "sequence", "generate"};
// Label probabilities are softmax sums in float: allow their rounding above 1.
constexpr double kProbabilitySlack = 1e-4;

// ---- reading: every accessor names the source and the field path in its error ----

struct Field {
  const Json& value;
  std::string where;  // e.g. "samples[3].predicted"
};

class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void error(const std::string& where, const std::string& message) const {
    fail("{}: {}: {}", source_, where, message);
  }

  const Json& member(const Json& object, const std::string& where, const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) error(where, fmt::format("missing key '{}'", key));
    return *it;
  }

  void object(const Json& v, const std::string& where, std::initializer_list<const char*> keys) const {
    if (!v.is_object()) error(where, fmt::format("expected an object, found {}", v.type_name()));
    for (const auto& [key, unused] : v.items()) {
      (void)unused;
      if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return key == k; }))
        error(where, fmt::format("unknown key '{}'", key));
    }
    for (const char* key : keys) member(v, where, key);
  }

  const Json& array(const Json& v, const std::string& where) const {
    if (!v.is_array()) error(where, fmt::format("expected an array, found {}", v.type_name()));
    return v;
  }

  std::string string(const Json& object, const std::string& where, const char* key) const {
    const Json& v = member(object, where, key);
    if (!v.is_string()) error(where + "." + key, fmt::format("expected a string, found {}", v.type_name()));
    return v.get<std::string>();
  }

  int64_t integer(const Json& v, const std::string& where, int64_t lo, int64_t hi) const {
    if (!v.is_number_integer()) error(where, fmt::format("expected an integer, found {}", v.dump()));
    if (v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
      error(where, fmt::format("{} is out of range", v.dump()));
    const auto x = v.get<int64_t>();
    if (x < lo || x > hi) error(where, fmt::format("{} is outside {}..{}", x, lo, hi));
    return x;
  }
  int64_t integer(const Json& object, const std::string& where, const char* key, int64_t lo, int64_t hi) const {
    return integer(member(object, where, key), where + "." + key, lo, hi);
  }

  double number(const Json& v, const std::string& where) const {
    if (!v.is_number()) error(where, fmt::format("expected a number, found {}", v.dump()));
    const auto x = v.get<double>();
    if (!std::isfinite(x)) error(where, "not finite");
    return x;
  }
  double non_negative(const Json& object, const std::string& where, const char* key) const {
    const double x = number(member(object, where, key), where + "." + key);
    if (x < 0) error(where + "." + key, fmt::format("{} is negative", x));
    return x;
  }

 private:
  const std::string& source_;
};

constexpr int64_t kIntMax = std::numeric_limits<int>::max();
constexpr int64_t kInt64Max = std::numeric_limits<int64_t>::max();

ModelIdentity read_model(const Reader& r, const Json& v) {
  r.object(v, "model",
           {"path", "sha256", "mmproj_path", "mmproj_sha256", "architecture", "name", "n_layers"});
  ModelIdentity m;
  m.model_path = r.string(v, "model", "path");
  m.model_sha256 = r.string(v, "model", "sha256");
  m.mmproj_path = r.string(v, "model", "mmproj_path");
  m.mmproj_sha256 = r.string(v, "model", "mmproj_sha256");
  m.architecture = r.string(v, "model", "architecture");
  m.name = r.string(v, "model", "name");
  m.n_layers = static_cast<int>(r.integer(v, "model", "n_layers", 1, kIntMax));
  return m;
}

std::vector<ProfileTask> read_tasks(const Reader& r, const Json& v) {
  std::vector<ProfileTask> tasks;
  std::set<std::string> ids;
  for (size_t i = 0; i < r.array(v, "tasks").size(); ++i) {
    const std::string where = fmt::format("tasks[{}]", i);
    const Json& t = v[i];
    r.object(t, where, {"id", "labels", "scoring"});
    ProfileTask task;
    task.id = r.string(t, where, "id");
    if (task.id.empty()) r.error(where + ".id", "empty task id");
    if (!ids.insert(task.id).second) r.error(where + ".id", fmt::format("task '{}' listed twice", task.id));
    const Json& labels = r.array(r.member(t, where, "labels"), where + ".labels");
    if (labels.empty()) r.error(where + ".labels", fmt::format("task '{}' has no labels", task.id));
    for (size_t j = 0; j < labels.size(); ++j) {
      const std::string lw = fmt::format("{}.labels[{}]", where, j);
      if (!labels[j].is_string()) r.error(lw, fmt::format("expected a string, found {}", labels[j].type_name()));
      std::string name = labels[j].get<std::string>();
      if (std::find(task.labels.begin(), task.labels.end(), name) != task.labels.end())
        r.error(lw, fmt::format("label '{}' listed twice in task '{}'", name, task.id));
      task.labels.push_back(std::move(name));
    }
    task.scoring = r.string(t, where, "scoring");
    if (std::find(kScoringModes.begin(), kScoringModes.end(), task.scoring) == kScoringModes.end())
      r.error(where + ".scoring",
              fmt::format("unknown scoring '{}' (expected first-token, sequence or generate)", task.scoring));
    tasks.push_back(std::move(task));
  }
  return tasks;
}

std::vector<ShardSpec> read_shards(const Reader& r, const Json& v) {
  std::vector<ShardSpec> shards;
  if (r.array(v, "shards").empty()) r.error("shards", "empty (a whole run lists {\"index\": 0, \"count\": 1})");
  for (size_t i = 0; i < v.size(); ++i) {
    const std::string where = fmt::format("shards[{}]", i);
    r.object(v[i], where, {"index", "count"});
    ShardSpec s;
    s.count = static_cast<int>(r.integer(v[i], where, "count", 1, kIntMax));
    s.index = static_cast<int>(r.integer(v[i], where, "index", 0, s.count - 1));
    if (std::find(shards.begin(), shards.end(), s) != shards.end())
      r.error(where, fmt::format("shard {}/{} listed twice", s.index, s.count));
    shards.push_back(s);
  }
  return shards;
}

std::vector<LayerLatency> read_latency(const Reader& r, const Json& v, int n_layers) {
  std::vector<LayerLatency> latency;
  for (size_t i = 0; i < r.array(v, "latency").size(); ++i) {
    const std::string where = fmt::format("latency[{}]", i);
    r.object(v[i], where, {"exit_layer", "vision_ms", "prefill_ms", "decode_ms"});
    LayerLatency m;
    m.exit_layer = static_cast<int>(r.integer(v[i], where, "exit_layer", 1, n_layers));
    if (!latency.empty() && m.exit_layer <= latency.back().exit_layer)
      r.error(where + ".exit_layer", fmt::format("{} does not follow {}: expected increasing exit layers",
                                                 m.exit_layer, latency.back().exit_layer));
    m.vision_ms = r.non_negative(v[i], where, "vision_ms");
    m.prefill_ms = r.non_negative(v[i], where, "prefill_ms");
    m.decode_ms = r.non_negative(v[i], where, "decode_ms");
    latency.push_back(m);
  }
  return latency;
}

SampleResult read_sample(const Reader& r, const Json& v, size_t position, const Profile& p) {
  std::string where = fmt::format("samples[{}]", position);
  r.object(v, where, {"index", "id", "task", "split", "label", "predicted", "label_probs"});
  SampleResult s;
  s.index = r.integer(v, where, "index", 0, kInt64Max);
  s.id = r.string(v, where, "id");
  where += fmt::format(" (index {}, id '{}')", s.index, s.id);

  s.task = r.string(v, where, "task");
  const auto task = std::find_if(p.tasks.begin(), p.tasks.end(), [&](const ProfileTask& t) { return t.id == s.task; });
  if (task == p.tasks.end()) r.error(where + ".task", fmt::format("unknown task '{}'", s.task));
  const auto n_labels = static_cast<int64_t>(task->labels.size());

  const std::string split = r.string(v, where, "split");
  const auto parsed_split = split_from_name(split);
  if (!parsed_split)
    r.error(where + ".split", fmt::format("unknown split '{}' (expected train, calibration or test)", split));
  s.split = *parsed_split;

  s.label = static_cast<int>(r.integer(v, where, "label", 0, n_labels - 1));

  const auto n_layers = static_cast<size_t>(p.n_layers);
  const Json& predicted = r.array(r.member(v, where, "predicted"), where + ".predicted");
  if (predicted.size() != n_layers)
    r.error(where + ".predicted", fmt::format("{} entries, expected n_layers = {}", predicted.size(), n_layers));
  s.predicted.reserve(n_layers);
  for (size_t l = 0; l < n_layers; ++l)
    s.predicted.push_back(
        static_cast<int>(r.integer(predicted[l], fmt::format("{}.predicted[{}]", where, l), -1, n_labels - 1)));

  const Json& probs = r.array(r.member(v, where, "label_probs"), where + ".label_probs");
  if (!probs.empty()) {  // empty: generate mode has no probabilities
    if (probs.size() != n_layers)
      r.error(where + ".label_probs", fmt::format("{} rows, expected n_layers = {}", probs.size(), n_layers));
    s.label_probs.reserve(n_layers * static_cast<size_t>(n_labels));
    for (size_t l = 0; l < n_layers; ++l) {
      const std::string row_where = fmt::format("{}.label_probs[{}]", where, l);
      const Json& row = r.array(probs[l], row_where);
      if (row.size() != static_cast<size_t>(n_labels))
        r.error(row_where, fmt::format("{} entries, expected the task's {} labels", row.size(), n_labels));
      for (size_t j = 0; j < row.size(); ++j) {
        const double x = r.number(row[j], fmt::format("{}[{}]", row_where, j));
        if (x < 0 || x > 1 + kProbabilitySlack)
          r.error(fmt::format("{}[{}]", row_where, j), fmt::format("probability {} outside 0..1", x));
        s.label_probs.push_back(static_cast<float>(x));
      }
    }
  }
  return s;
}

bool in_shards(int64_t index, const std::vector<ShardSpec>& shards) {
  return std::any_of(shards.begin(), shards.end(),
                     [&](const ShardSpec& s) { return index % s.count == s.index; });
}

// ---- writing ----

Json model_json(const ModelIdentity& m) {
  return Json{{"path", m.model_path},   {"sha256", m.model_sha256},           {"mmproj_path", m.mmproj_path},
              {"mmproj_sha256", m.mmproj_sha256}, {"architecture", m.architecture}, {"name", m.name},
              {"n_layers", m.n_layers}};
}

// The shortest decimal that reads back as the same float, where one exists (it nearly always does):
// "0.3" instead of the widened double's "0.30000001192092896" halves the file. The check keeps the round
// trip exact even where double rounding would move it.
double compact_float(float f) {
  const std::string shortest = fmt::format("{}", f);
  double d = 0;
  const auto [end, ec] = std::from_chars(shortest.data(), shortest.data() + shortest.size(), d);
  return ec == std::errc() && static_cast<float>(d) == f ? d : static_cast<double>(f);
}

Json sample_json(const SampleResult& s, size_t n_labels) {
  Json probs = Json::array();
  if (n_labels > 0)
    for (size_t at = 0; at + n_labels <= s.label_probs.size(); at += n_labels) {
      Json row = Json::array();
      for (size_t j = 0; j < n_labels; ++j) row.push_back(compact_float(s.label_probs[at + j]));
      probs.push_back(std::move(row));
    }
  return Json{{"index", s.index},  {"id", s.id},               {"task", s.task},
              {"split", split_name(s.split)}, {"label", s.label}, {"predicted", s.predicted},
              {"label_probs", std::move(probs)}};
}

}  // namespace

std::string profile_to_json(const Profile& p) {
  Json tasks = Json::array();
  for (const ProfileTask& t : p.tasks) tasks.push_back(Json{{"id", t.id}, {"labels", t.labels}, {"scoring", t.scoring}});
  Json shards = Json::array();
  for (const ShardSpec& s : p.shards) shards.push_back(Json{{"index", s.index}, {"count", s.count}});
  Json latency = Json::array();
  for (const LayerLatency& m : p.latency)
    latency.push_back(Json{{"exit_layer", m.exit_layer}, {"vision_ms", m.vision_ms}, {"prefill_ms", m.prefill_ms},
                           {"decode_ms", m.decode_ms}});

  std::string out = "{\n";
  const auto field = [&](const char* key, const Json& value) {
    out += fmt::format("  \"{}\": {},\n", key, value.dump());
  };
  field("schema_version", Profile::kSchemaVersion);
  field("model", model_json(p.model));
  field("manifest", Json{{"path", p.manifest_path}, {"sha256", p.manifest_sha256}});
  field("prompt_template", p.prompt_template);
  field("tasks", tasks);
  field("n_layers", p.n_layers);
  field("records_total", p.records_total);
  field("shards", shards);
  field("latency", latency);
  out += "  \"samples\": [";
  for (size_t i = 0; i < p.samples.size(); ++i) {
    const SampleResult& s = p.samples[i];
    const auto task = std::find_if(p.tasks.begin(), p.tasks.end(), [&](const ProfileTask& t) { return t.id == s.task; });
    const size_t n_labels = task == p.tasks.end() ? 0 : task->labels.size();
    if (!s.label_probs.empty() && (n_labels == 0 || s.label_probs.size() % n_labels != 0))
      fail("profile sample {} ('{}'): {} label probabilities do not fill rows of task '{}''s {} labels", s.index,
           s.id, s.label_probs.size(), s.task, n_labels);
    out += i == 0 ? "\n    " : ",\n    ";
    out += sample_json(s, n_labels).dump();
  }
  out += p.samples.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

Profile profile_from_json(std::string_view text, const std::string& source) {
  Json root;
  try {
    root = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    fail("{}: not valid JSON: {}", source, e.what());
  }
  const Reader r(source);
  if (!root.is_object()) r.error("top level", fmt::format("expected an object, found {}", root.type_name()));
  // The version first: a future layout should fail on its version, not on a renamed key.
  const int64_t version = r.integer(r.member(root, "top level", "schema_version"), "schema_version", 0, kInt64Max);
  if (version != Profile::kSchemaVersion)
    r.error("schema_version", fmt::format("{} is not supported (this build reads version {})", version,
                                          Profile::kSchemaVersion));
  r.object(root, "top level",
           {"schema_version", "model", "manifest", "prompt_template", "tasks", "n_layers", "records_total", "shards",
            "latency", "samples"});

  Profile p;
  p.model = read_model(r, root["model"]);
  const Json& manifest = root["manifest"];
  r.object(manifest, "manifest", {"path", "sha256"});
  p.manifest_path = r.string(manifest, "manifest", "path");
  p.manifest_sha256 = r.string(manifest, "manifest", "sha256");
  p.prompt_template = r.string(root, "top level", "prompt_template");
  p.n_layers = static_cast<int>(r.integer(root, "top level", "n_layers", 1, kIntMax));
  if (p.n_layers != p.model.n_layers)
    r.error("n_layers", fmt::format("{} differs from model.n_layers = {}", p.n_layers, p.model.n_layers));
  p.tasks = read_tasks(r, root["tasks"]);
  p.records_total = r.integer(root, "top level", "records_total", 0, kInt64Max);
  p.shards = read_shards(r, root["shards"]);
  p.latency = read_latency(r, root["latency"], p.n_layers);

  const Json& samples = r.array(root["samples"], "samples");
  if (static_cast<int64_t>(samples.size()) > p.records_total)
    r.error("samples", fmt::format("{} samples but records_total is {}", samples.size(), p.records_total));
  p.samples.reserve(samples.size());
  std::unordered_set<std::string> ids;
  for (size_t i = 0; i < samples.size(); ++i) {
    SampleResult s = read_sample(r, samples[i], i, p);
    const std::string where = fmt::format("samples[{}] (index {}, id '{}')", i, s.index, s.id);
    if (!p.samples.empty() && s.index <= p.samples.back().index)
      r.error(where, fmt::format("index {} after {}: expected increasing, unique indices", s.index,
                                 p.samples.back().index));
    if (s.index >= p.records_total)
      r.error(where, fmt::format("index {} outside the manifest's {} records", s.index, p.records_total));
    if (!in_shards(s.index, p.shards)) r.error(where, "index belongs to none of the profile's shards");
    if (!ids.insert(s.id).second) r.error(where, fmt::format("id '{}' appears twice", s.id));
    p.samples.push_back(std::move(s));
  }
  return p;
}

Profile load_profile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open profile", path);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail("{}: cannot read profile", path);
  return profile_from_json(text.str(), path);
}

void save_profile(const std::string& path, const Profile& p) { write_text_file_atomically(path, profile_to_json(p)); }

}  // namespace navee
