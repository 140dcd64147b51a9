// frames.jsonl: one FrameResult per line. Milliseconds are rounded to the microsecond (timer noise below
// that is not information); everything else is written in nlohmann's shortest round-trip form, so that
// probabilities, times and positions read back bit-identical and a report made from the file says what
// the drive saw. Reading is strict: every documented key must be there (null where it may be absent) with
// its type, so that a file from another version fails naming the key rather than loading zeros; keys
// that are not documented are ignored.

#include <navee/core/error.hpp>
#include <navee/runtime/drive_io.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace navee::runtime {
namespace {

using ojson = nlohmann::ordered_json;
using json = nlohmann::json;

double json_ms(double v) { return std::round(v * 1000.0) / 1000.0; }

template <typename T>
ojson nullable(const std::optional<T>& v) {
  return v ? ojson(*v) : ojson(nullptr);
}

ojson box_json(const BoundingBox& b) { return ojson::array({b.x, b.y, b.width, b.height}); }

ojson task_json(const TaskResult& t) {
  ojson probs = ojson::object();
  for (const auto& [label, p] : t.probs) probs[label] = p;
  return {{"task", t.task},
          {"planned_exit", t.planned_exit},
          {"exit_layer", t.exit_layer},
          {"label", t.label},
          {"probs", std::move(probs)},
          {"confidence", t.confidence},
          {"fallback", t.fallback},
          {"fallback_reason", t.fallback_reason},
          {"roi", t.roi ? box_json(*t.roi) : ojson(nullptr)},
          {"escalation_path", t.escalation_path},
          {"ms", json_ms(t.ms)},
          {"escalation_ms", json_ms(t.escalation_ms)}};
}

// Reads one object's keys, naming "source: key 'tasks[2].probs': ..." in every error.
class Reader {
 public:
  Reader(const json& object, std::string source, std::string prefix)
      : j_(object), source_(std::move(source)), prefix_(std::move(prefix)) {}

  [[nodiscard]] std::string name(std::string_view key) const { return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key); }

  const json& at(std::string_view key) const {
    const auto it = j_.find(key);
    if (it == j_.end()) fail("{}: key '{}' is missing", source_, name(key));
    return *it;
  }
  [[noreturn]] void wrong(std::string_view key, std::string_view expected, const json& v) const {
    fail("{}: key '{}': expected {}, got {}", source_, name(key), expected, v.dump());
  }

  double number(std::string_view key) const { return as_number(key, at(key)); }
  double as_number(std::string_view key, const json& v) const {
    if (!v.is_number()) wrong(key, "a number", v);
    return v.get<double>();
  }
  std::optional<double> optional_number(std::string_view key) const {
    const json& v = at(key);
    if (v.is_null()) return std::nullopt;
    if (!v.is_number()) wrong(key, "a number or null", v);
    return v.get<double>();
  }
  int64_t integer(std::string_view key) const {
    const json& v = at(key);
    if (!v.is_number_integer()) wrong(key, "an integer", v);
    return v.get<int64_t>();
  }
  int layer(std::string_view key) const { return as_layer(key, at(key)); }
  int as_layer(std::string_view key, const json& v) const {
    if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > std::numeric_limits<int>::max()) {
      wrong(key, "a layer (an integer >= 0)", v);
    }
    return static_cast<int>(v.get<int64_t>());
  }
  std::string string(std::string_view key) const { return as_string(key, at(key)); }
  std::string as_string(std::string_view key, const json& v) const {
    if (!v.is_string()) wrong(key, "a string", v);
    return v.get<std::string>();
  }
  std::optional<std::string> optional_string(std::string_view key) const {
    const json& v = at(key);
    if (v.is_null()) return std::nullopt;
    if (!v.is_string()) wrong(key, "a string or null", v);
    return v.get<std::string>();
  }
  bool boolean(std::string_view key) const {
    const json& v = at(key);
    if (!v.is_boolean()) wrong(key, "true or false", v);
    return v.get<bool>();
  }
  const json& object(std::string_view key) const {
    const json& v = at(key);
    if (!v.is_object()) wrong(key, "an object", v);
    return v;
  }
  const json& array(std::string_view key) const {
    const json& v = at(key);
    if (!v.is_array()) wrong(key, "an array", v);
    return v;
  }
  const std::string& source() const { return source_; }

 private:
  const json& j_;
  std::string source_;
  std::string prefix_;
};

TaskResult read_task(const Reader& r) {
  TaskResult t;
  t.task = r.string("task");
  t.planned_exit = r.layer("planned_exit");
  t.exit_layer = r.layer("exit_layer");
  t.label = r.string("label");
  for (const auto& [label, p] : r.object("probs").items()) t.probs[label] = r.as_number("probs." + label, p);
  t.confidence = r.number("confidence");
  t.fallback = r.string("fallback");
  t.fallback_reason = r.string("fallback_reason");
  if (const json& roi = r.at("roi"); !roi.is_null()) {
    if (!roi.is_array() || roi.size() != 4) r.wrong("roi", "[x, y, width, height] or null", roi);
    for (const json& v : roi) {
      if (!v.is_number()) r.wrong("roi", "[x, y, width, height] (numbers) or null", roi);
    }
    t.roi = BoundingBox{roi[0].get<double>(), roi[1].get<double>(), roi[2].get<double>(), roi[3].get<double>()};
  }
  const json& path = r.array("escalation_path");
  for (size_t i = 0; i < path.size(); ++i) t.escalation_path.push_back(r.as_layer(fmt::format("escalation_path[{}]", i), path[i]));
  t.ms = r.number("ms");
  t.escalation_ms = r.number("escalation_ms");
  return t;
}

}  // namespace

std::string frame_result_json(const FrameResult& r) {
  ojson tasks = ojson::array();
  for (const TaskResult& t : r.tasks) tasks.push_back(task_json(t));
  ojson labels = ojson::object();
  for (const auto& [key, label] : r.full_depth_labels) labels[key] = label;
  const StageLatency& l = r.latency;
  const ojson j = {{"t", r.t_s},
                   {"index", r.index},
                   {"image", r.image.string()},
                   {"camera", r.camera},
                   {"context", r.context},
                   {"next_context", nullable(r.next_context)},
                   {"next_distance_m", nullable(r.next_distance_m)},
                   {"pose_age_s", nullable(r.pose_age_s)},
                   {"arc_position_m", nullable(r.arc_position_m)},
                   {"x", nullable(r.x)},
                   {"y", nullable(r.y)},
                   {"tasks", std::move(tasks)},
                   {"latency_ms",
                    {{"decode", json_ms(l.decode_ms)},
                     {"preprocess", json_ms(l.preprocess_ms)},
                     {"vision", json_ms(l.vision_ms)},
                     {"prefill", json_ms(l.prefill_ms)},
                     {"tasks", json_ms(l.tasks_ms)},
                     {"total", json_ms(l.total_ms)}}},
                   {"deepest_exit", r.deepest_exit},
                   {"late", r.late},
                   {"dropped", r.dropped},
                   {"drop_reason", r.drop_reason},
                   {"queue_wait_ms", json_ms(r.queue_wait_ms)},
                   {"prefetched_for_next", r.prefetched_for_next},
                   {"full_depth_total_ms",
                    r.full_depth_total_ms ? ojson(json_ms(*r.full_depth_total_ms)) : ojson(nullptr)},
                   {"full_depth_labels", std::move(labels)}};
  // A label or path that is not valid UTF-8 is replaced rather than aborting the drive's output.
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

FrameResult frame_result_from_json(std::string_view line, const std::string& source_name) {
  json j;
  try {
    j = json::parse(line.begin(), line.end());
  } catch (const json::parse_error& e) {
    fail("{}: invalid JSON at byte {}: {}", source_name, e.byte, e.what());
  }
  if (!j.is_object()) fail("{}: expected a JSON object (one frame), got {}", source_name, j.type_name());
  const Reader r(j, source_name, "");
  FrameResult f;
  f.t_s = r.number("t");
  f.index = r.integer("index");
  f.image = r.string("image");
  f.camera = r.string("camera");
  f.context = r.string("context");
  f.next_context = r.optional_string("next_context");
  f.next_distance_m = r.optional_number("next_distance_m");
  f.pose_age_s = r.optional_number("pose_age_s");
  f.arc_position_m = r.optional_number("arc_position_m");
  f.x = r.optional_number("x");
  f.y = r.optional_number("y");
  const json& tasks = r.array("tasks");
  for (size_t i = 0; i < tasks.size(); ++i) {
    const std::string key = fmt::format("tasks[{}]", i);
    if (!tasks[i].is_object()) r.wrong(key, "an object (one task result)", tasks[i]);
    f.tasks.push_back(read_task(Reader(tasks[i], source_name, key)));
  }
  const Reader lat(r.object("latency_ms"), source_name, "latency_ms");
  f.latency.decode_ms = lat.number("decode");
  f.latency.preprocess_ms = lat.number("preprocess");
  f.latency.vision_ms = lat.number("vision");
  f.latency.prefill_ms = lat.number("prefill");
  f.latency.tasks_ms = lat.number("tasks");
  f.latency.total_ms = lat.number("total");
  f.deepest_exit = r.layer("deepest_exit");
  f.late = r.boolean("late");
  f.dropped = r.boolean("dropped");
  f.drop_reason = r.string("drop_reason");
  f.queue_wait_ms = r.number("queue_wait_ms");
  f.prefetched_for_next = r.boolean("prefetched_for_next");
  f.full_depth_total_ms = r.optional_number("full_depth_total_ms");
  for (const auto& [key, label] : r.object("full_depth_labels").items()) {
    f.full_depth_labels[key] = r.as_string("full_depth_labels." + key, label);
  }
  return f;
}

std::vector<FrameResult> load_frames_jsonl(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("{}: cannot open frames file", file.string());
  std::vector<FrameResult> frames;
  std::string line;
  for (size_t line_no = 1; std::getline(in, line); ++line_no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    frames.push_back(frame_result_from_json(line, fmt::format("{}:{}", file.string(), line_no)));
  }
  if (frames.empty()) fail("{}: no frames (expected one JSON object per line, as `navee drive` writes)", file.string());
  return frames;
}

}  // namespace navee::runtime
