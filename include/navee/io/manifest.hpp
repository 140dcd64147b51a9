#pragma once
// Labelled datasets for offline profiling: a JSONL manifest, one record per line:
//   {"id": "coda/0042/3", "image": "images/0042.jpg", "box": [x, y, w, h], "task": "pedestrian",
//    "label": "yes", "split": "test"}
// `box` (pixels, top-left origin, width/height) and `split` are optional; `image` is relative to the
// manifest's folder unless absolute. Records keep their line numbers so that every problem names
// file:line. A record that cannot be used is reported (and counted), not silently dropped; with `strict`
// the first problem is fatal.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee {

struct BoundingBox {
  double x = 0, y = 0, width = 0, height = 0;  // pixels
};

// train: where the paper's rule reads Acc(l); calibration: where the risk-controlled rule tests;
// test: held out, only reported.
enum class Split { Train, Calibration, Test };
std::string_view split_name(Split s);                        // train | calibration | test
std::optional<Split> split_from_name(std::string_view name);  // also accepts "calib", "val" -> calibration

struct SplitFractions {
  double train = 0.6, calibration = 0.2, test = 0.2;  // must be >= 0 and sum to 1
};
// Deterministic split from the record id alone (a stable 64-bit hash, the same on every machine and run),
// so adding or removing other records never moves a record between splits.
Split split_for_id(std::string_view id, const SplitFractions& fractions = {}, uint64_t seed = 0);
// Throws navee::Error unless every fraction is finite and >= 0 and they sum to 1 (within 1e-6).
void validate_split_fractions(const SplitFractions& fractions);

struct ManifestRecord {
  std::string id;                     // unique in the manifest
  std::filesystem::path image;        // resolved (absolute or relative to the working directory)
  std::optional<BoundingBox> box;
  std::string task;
  std::string label;
  Split split = Split::Train;         // from the record, else split_for_id(id)
  bool split_given = false;
  int line = 0;                       // 1-based line in the source file (0: made in memory)
};

struct ManifestProblem {
  std::filesystem::path file;
  int line = 0;
  std::string record_id;  // may be empty when the line has none
  std::string message;
};

struct ManifestLoadOptions {
  bool strict = false;               // the first problem throws navee::Error
  bool check_images = true;          // a missing image file is a problem
  SplitFractions split_fractions;    // for records without a split
  uint64_t split_seed = 0;
  // When given: task id -> its label names; unknown tasks or labels are problems.
  using KnownLabels = std::vector<std::pair<std::string, std::vector<std::string>>>;
  KnownLabels known_labels;
};

struct Manifest {
  std::filesystem::path path;
  std::vector<ManifestRecord> records;   // the usable ones, in file order
  std::vector<ManifestProblem> problems;
  int64_t lines_read = 0;
  // Entries left out on purpose, not problems (importers: "occluded", "box smaller than min_box_size",
  // "category not in the mapping"): reason -> count.
  std::map<std::string, int64_t> skipped;
};

// Why `box` cannot be used ("width 0 is not positive", ...), or empty when it can. A box reaching past the
// image's right or bottom edge is not detected here: that needs the image's size, i.e. decoding it, which
// is left to the consumer that loads the image anyway.
std::string box_problem(const BoundingBox& box);

Manifest load_manifest(const std::filesystem::path& path, const ManifestLoadOptions& options = {});
// The same over text already in memory; `source` names it in problems and its folder is where relative
// image paths are resolved.
Manifest parse_manifest(std::string_view text, const std::filesystem::path& source,
                        const ManifestLoadOptions& options = {});
// Writes records as JSONL (atomically); image paths are written relative to the manifest's folder when
// they lie under it.
void write_manifest(const std::filesystem::path& path, std::span<const ManifestRecord> records);
// "3 problems in FILE:\n  FILE:12 (id ...): message\n..." (at most `max_lines` listed, then a count).
// Empty when there are none. Problems without a line (JSON importers) print as "FILE (annotation 7): ...".
std::string format_problems(std::span<const ManifestProblem> problems, int max_lines = 20);
// One problem on one line, as format_problems lists it: "FILE:12 (id X): message".
std::string format_problem(const ManifestProblem& problem);

}  // namespace navee
