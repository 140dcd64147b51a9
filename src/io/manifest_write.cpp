// The JSONL manifest writer. The split is written only where the record's source gave one: a derived
// split is a function of the id and the loader's fractions and seed, so leaving it out keeps it so.

#include "io/manifest_support.hpp"

#include <navee/core/atomic_file.hpp>
#include <navee/core/error.hpp>

#include <nlohmann/json.hpp>

#include <set>
#include <system_error>

namespace navee {
namespace {

// The image as the loader will resolve it: relative to the manifest's folder when it lies under it,
// otherwise absolute (a path relative to today's working directory would break on reload).
std::string image_for_manifest(const std::filesystem::path& image, const std::filesystem::path& folder) {
  std::error_code ec;
  const std::filesystem::path abs_image = std::filesystem::absolute(image, ec).lexically_normal();
  const std::filesystem::path abs_folder = std::filesystem::absolute(folder.empty() ? "." : folder, ec).lexically_normal();
  if (ec) return image.generic_string();
  const std::filesystem::path relative = abs_image.lexically_relative(abs_folder);
  if (!relative.empty() && *relative.begin() != "..") return relative.generic_string();
  return abs_image.generic_string();
}

}  // namespace

void write_manifest(const std::filesystem::path& path, std::span<const ManifestRecord> records) {
  const std::filesystem::path folder = path.parent_path();
  std::set<std::string, std::less<>> ids;
  std::string text;
  for (const ManifestRecord& r : records) {
    if (r.id.empty() || r.task.empty() || r.label.empty() || r.image.empty()) {
      fail("{}: record '{}' (line {}) needs a non-empty id, image, task and label", path.string(), r.id, r.line);
    }
    if (!ids.insert(r.id).second) fail("{}: duplicate record id '{}'", path.string(), r.id);
    nlohmann::ordered_json object;
    object["id"] = r.id;
    object["image"] = image_for_manifest(r.image, folder);
    if (r.box) {
      if (const std::string why = box_problem(*r.box); !why.empty()) fail("{}: record '{}': {}", path.string(), r.id, why);
      object["box"] = {r.box->x, r.box->y, r.box->width, r.box->height};
    }
    object["task"] = r.task;
    object["label"] = r.label;
    if (r.split_given) object["split"] = std::string(split_name(r.split));
    // Invalid UTF-8 in an id would make dump() throw; replace it so that the file is still written.
    text += object.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
    text += '\n';
  }
  write_text_file_atomically(path, text);
}

}  // namespace navee
