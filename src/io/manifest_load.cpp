// The JSONL manifest loader: one JSON object per line, every line checked on its own so that one bad
// record costs only itself, and every problem names file:line and, when it has one, the record's id.
// Blank lines and lines starting with '#' are skipped (so a manifest can carry comments).

#include "io/manifest_support.hpp"

#include <navee/core/csv_lines.hpp>
#include <navee/core/error.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

namespace navee {
namespace {

using nlohmann::json;

constexpr std::string_view kKnownKeys[] = {"id", "image", "box", "task", "label", "split"};

const char* json_type(const json& v) { return v.type_name(); }

// A required non-empty string field; appends the reason to `why` when it is not one.
std::string read_text(const json& object, const char* key, std::vector<std::string>& why) {
  const auto it = object.find(key);
  if (it == object.end()) {
    why.push_back(fmt::format("missing \"{}\"", key));
    return {};
  }
  if (!it->is_string()) {
    why.push_back(fmt::format("\"{}\" must be a string, got {}", key, json_type(*it)));
    return {};
  }
  std::string value = it->get<std::string>();
  if (value.empty()) why.push_back(fmt::format("\"{}\" is empty", key));
  return value;
}

std::optional<BoundingBox> read_box(const json& object, std::vector<std::string>& why) {
  const auto it = object.find("box");
  if (it == object.end() || it->is_null()) return std::nullopt;
  if (!it->is_array() || it->size() != 4) {
    why.push_back(fmt::format("\"box\" must be [x, y, w, h], got {}", it->is_array() ? fmt::format("{} values", it->size())
                                                                                      : std::string(json_type(*it))));
    return std::nullopt;
  }
  double v[4] = {};
  for (size_t i = 0; i < 4; ++i) {
    const json& e = (*it)[i];
    if (!e.is_number()) {
      why.push_back(fmt::format("\"box\"[{}] must be a number, got {}", i, json_type(e)));
      return std::nullopt;
    }
    v[i] = e.get<double>();
  }
  return BoundingBox{v[0], v[1], v[2], v[3]};
}

void check_keys(const json& object, std::vector<std::string>& why) {
  for (const auto& [key, value] : object.items()) {
    bool known = false;
    for (const std::string_view k : kKnownKeys) known = known || key == k;
    if (!known) why.push_back(fmt::format("unknown key \"{}\" (expected id, image, box, task, label, split)", key));
  }
}

}  // namespace

Manifest parse_manifest(std::string_view text, const std::filesystem::path& source, const ManifestLoadOptions& options) {
  validate_split_fractions(options.split_fractions);
  Manifest manifest;
  manifest.path = source;
  io_detail::ProblemLog log(manifest, options.strict);
  io_detail::RecordChecks checks(options.check_images, &options.known_labels);
  const std::filesystem::path folder = source.parent_path();

  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte-order mark
  int line_number = 0;
  while (!text.empty()) {
    const size_t end = text.find('\n');
    const std::string_view raw = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    ++line_number;
    ++manifest.lines_read;
    const std::string_view line = csv_trim(raw);
    if (line.empty() || line.front() == '#') continue;

    json object;
    try {
      object = json::parse(line);
    } catch (const json::exception& e) {
      log.add(source, line_number, {}, fmt::format("not valid JSON ({})", e.what()));
      continue;
    }
    if (!object.is_object()) {
      log.add(source, line_number, {}, fmt::format("expected a JSON object, got {}", json_type(object)));
      continue;
    }

    std::vector<std::string> why;
    check_keys(object, why);
    ManifestRecord record;
    record.line = line_number;
    record.id = read_text(object, "id", why);
    const std::string image = read_text(object, "image", why);
    record.task = read_text(object, "task", why);
    record.label = read_text(object, "label", why);
    record.box = read_box(object, why);
    if (!image.empty()) record.image = io_detail::resolve_image(folder, image);
    if (const auto it = object.find("split"); it != object.end() && !it->is_null()) {
      if (!it->is_string()) {
        why.push_back(fmt::format("\"split\" must be a string, got {}", json_type(*it)));
      } else if (const auto split = split_from_name(it->get<std::string>())) {
        record.split = *split;
        record.split_given = true;
      } else {
        why.push_back(fmt::format("unknown split '{}' (expected train, calibration or test)", it->get<std::string>()));
      }
    }
    for (std::string& reason : checks.problems(record)) why.push_back(std::move(reason));
    if (!why.empty()) {
      std::string message;
      for (const auto& reason : why) message += (message.empty() ? "" : "; ") + reason;
      log.add(source, line_number, record.id.empty() ? std::string() : "id " + record.id, std::move(message));
      continue;
    }
    if (!record.split_given) record.split = split_for_id(record.id, options.split_fractions, options.split_seed);
    checks.keep(record);
    manifest.records.push_back(std::move(record));
  }
  return manifest;
}

Manifest load_manifest(const std::filesystem::path& path, const ManifestLoadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open the manifest", path.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail("{}: read error", path.string());
  return parse_manifest(text.str(), path, options);
}

}  // namespace navee
