#pragma once
// What the manifest loader and the importers share: one place that records a problem (and makes it fatal
// in strict mode), image path resolution, and the per-record checks every source of records runs.

#include <navee/io/manifest.hpp>

#include <filesystem>
#include <set>
#include <string>
#include <string_view>

namespace navee::io_detail {

// Appends problems to a manifest; in strict mode the first one throws navee::Error with its formatted line.
class ProblemLog {
 public:
  ProblemLog(Manifest& manifest, bool strict) : manifest_(manifest), strict_(strict) {}
  void add(const std::filesystem::path& file, int line, std::string record_id, std::string message);

 private:
  Manifest& manifest_;
  bool strict_;
};

// `image` as written in a source file, resolved against `root` unless absolute.
std::filesystem::path resolve_image(const std::filesystem::path& root, std::string_view image);

// Checks a record made by a loader or importer before it is kept: its id is new, its box (if any) is
// usable, its image exists (when asked) and its task/label are known (when a list is given). Returns the
// reasons it cannot be used, empty when it can; a usable record's id is remembered.
class RecordChecks {
 public:
  RecordChecks(bool check_images, const ManifestLoadOptions::KnownLabels* known_labels)
      : check_images_(check_images), known_labels_(known_labels) {}
  std::vector<std::string> problems(const ManifestRecord& record) const;
  void keep(const ManifestRecord& record) { ids_.insert(record.id); }

 private:
  bool check_images_;
  const ManifestLoadOptions::KnownLabels* known_labels_;
  std::set<std::string, std::less<>> ids_;
};

}  // namespace navee::io_detail
