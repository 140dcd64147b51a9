// `navee dataset import coco|bosch|csv|waymo` and `navee dataset check`: labelled datasets into navee's JSONL
// manifest (docs/datasets.md), and what a manifest holds. Summaries go to stdout, problems to stderr.
// With --strict, any problem makes the command fail (and an import writes nothing); without it, unusable
// entries are listed, counted and left out.

#include "commands.hpp"

#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/ee/task.hpp>
#include <navee/io/dataset_import.hpp>
#include <navee/io/manifest.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace navee::cli {
namespace {

struct ImportArgs {
  std::string source;  // the annotation / label / CSV file
  std::string mapping;
  std::string images;
  std::string out;
  bool strict = false;
  bool no_check_images = false;
  bool include_occluded = false;
  double min_box = 0;
  std::string task = "traffic_light_state";  // the shipped Bosch task (config/tasks/bosch.yaml)
};

struct CheckArgs {
  std::string manifest;
  std::vector<std::string> tasks;
  bool strict = false;
  bool no_check_images = false;
};

// "1 record", "3 records".
std::string count(size_t n, std::string_view noun, std::string_view plural = {}) {
  if (n == 1) return fmt::format("1 {}", noun);
  return plural.empty() ? fmt::format("{} {}s", n, noun) : fmt::format("{} {}", n, plural);
}

// Records per task and label, split by split, as an aligned table.
std::string summary_table(const std::vector<ManifestRecord>& records) {
  std::map<std::pair<std::string, std::string>, std::array<int64_t, 3>> counts;
  for (const ManifestRecord& r : records) ++counts[{r.task, r.label}][static_cast<size_t>(r.split)];
  size_t task_width = 4, label_width = 5;
  for (const auto& [key, n] : counts) {
    task_width = std::max(task_width, key.first.size());
    label_width = std::max(label_width, key.second.size());
  }
  std::string out = fmt::format("  {:<{}}  {:<{}}  {:>7}  {:>11}  {:>7}  {:>7}\n", "task", task_width, "label", label_width,
                                "train", "calibration", "test", "total");
  std::array<int64_t, 3> total{};
  for (const auto& [key, n] : counts) {
    out += fmt::format("  {:<{}}  {:<{}}  {:>7}  {:>11}  {:>7}  {:>7}\n", key.first, task_width, key.second, label_width,
                       n[0], n[1], n[2], n[0] + n[1] + n[2]);
    for (size_t i = 0; i < 3; ++i) total[i] += n[i];
  }
  out += fmt::format("  {:<{}}  {:<{}}  {:>7}  {:>11}  {:>7}  {:>7}\n", "all", task_width, "", label_width, total[0], total[1],
                     total[2], total[0] + total[1] + total[2]);
  return out;
}

std::string skipped_lines(const Manifest& m) {
  std::string out;
  for (const auto& [reason, n] : m.skipped) out += fmt::format("  skipped {}: {}\n", reason, n);
  return out;
}

void report_problems(const Manifest& m) {
  if (!m.problems.empty()) std::fprintf(stderr, "%s", format_problems(m.problems, 50).c_str());
}

// `source` names what was read (default: the manifest's path), `entries` what lines_read counts.
void finish_import(const Manifest& m, const ImportArgs& a, std::string_view what, std::string source = {},
                   std::string_view entry = "entry", std::string_view entries = "entries") {
  if (source.empty()) source = m.path.string();
  report_problems(m);
  if (a.strict && !m.problems.empty()) {
    fail("{}: {} (--strict): {} not written", source, count(m.problems.size(), "problem"), a.out);
  }
  if (m.records.empty()) fail("{}: no usable records, {} not written", source, a.out);
  write_manifest(a.out, m.records);
  std::printf("%s", fmt::format("wrote {} to {} ({} from {}: {} read, {})\n", count(m.records.size(), "record"), a.out, what,
                                source, count(static_cast<size_t>(m.lines_read), entry, entries), count(m.problems.size(), "problem"))
                        .c_str());
  std::printf("%s%s", skipped_lines(m).c_str(), summary_table(m.records).c_str());
}

struct WaymoArgs : ImportArgs {
  std::vector<std::string> segments;
  std::string images_dir;
  std::vector<std::string> cameras, types;
  bool skip_bad = false;
};

void run_waymo_import(const WaymoArgs& a) {
  WaymoImportOptions o;
  o.strict = false;  // every problem is listed first; --strict then fails the command
  o.images_dir = a.images_dir;
  o.min_box_size = a.min_box;
  o.skip_bad = a.skip_bad;
  for (const std::string& name : a.cameras) {
    const auto camera = waymo::camera_from_name(name);
    if (!camera) {
      fail("--cameras: unknown camera '{}' (Waymo cameras: FRONT, FRONT_LEFT, FRONT_RIGHT, SIDE_LEFT, SIDE_RIGHT, REAR_LEFT, REAR, "
           "REAR_RIGHT)", name);
    }
    o.cameras.push_back(*camera);
  }
  if (!a.types.empty()) {
    o.types.clear();
    for (const std::string& name : a.types) {
      const auto type = waymo::object_type_from_name(name);
      if (!type) fail("--types: unknown object type '{}' (Waymo camera label types: pedestrian, cyclist, vehicle, sign)", name);
      o.types.push_back(*type);
    }
  }
  const std::vector<std::filesystem::path> segments(a.segments.begin(), a.segments.end());
  Progress progress("waymo import", 0, "frames");
  o.progress = &progress;
  const Manifest m = import_waymo(segments, o);
  progress.finish();
  const std::string source = segments.size() == 1 ? segments.front().string() : fmt::format("{} segment files", segments.size());
  finish_import(m, a, "Waymo", source, "frame", "frames");
}

ImportOptions import_options(const ImportArgs& a) {
  ImportOptions o;
  o.strict = false;  // every problem is listed first; --strict then fails the command
  o.check_images = !a.no_check_images;
  o.image_root = a.images;
  return o;
}

void add_common(CLI::App* cmd, const std::shared_ptr<ImportArgs>& a) {
  cmd->add_option("--images", a->images, "folder the images are looked up under (default: the input file's folder)");
  cmd->add_option("--out,-o", a->out, "manifest to write (JSONL)")->required();
  cmd->add_flag("--strict", a->strict, "fail on any problem and write nothing");
  cmd->add_flag("--no-check-images", a->no_check_images, "do not require the image files to exist");
}

void register_import(CLI::App& dataset) {
  auto* import = dataset.add_subcommand("import", "convert a dataset's annotations into a navee manifest");
  import->require_subcommand(1);

  auto coco = std::make_shared<ImportArgs>();
  auto* c = import->add_subcommand("coco", "COCO-format annotations (CODA) with a category -> task/label mapping");
  c->add_option("--annotations", coco->source, "COCO JSON file")->required()->check(CLI::ExistingFile);
  c->add_option("--mapping", coco->mapping, "mapping YAML (categories -> tasks and labels)")->required()->check(CLI::ExistingFile);
  add_common(c, coco);
  c->callback([coco] {
    const CocoMapping mapping = load_coco_mapping(coco->mapping);
    finish_import(import_coco(coco->source, mapping, import_options(*coco)), *coco, "COCO");
  });

  auto bosch = std::make_shared<ImportArgs>();
  auto* b = import->add_subcommand("bosch", "Bosch Small Traffic Lights label YAML (train.yaml / test.yaml)");
  b->add_option("--yaml", bosch->source, "label file")->required()->check(CLI::ExistingFile);
  b->add_flag("--include-occluded", bosch->include_occluded, "keep boxes marked occluded");
  b->add_option("--min-box", bosch->min_box, "skip boxes narrower or lower than this many pixels")->capture_default_str();
  b->add_option("--task", bosch->task, "task id of the records")->capture_default_str();
  add_common(b, bosch);
  b->callback([bosch] {
    BoschImportOptions o;
    static_cast<ImportOptions&>(o) = import_options(*bosch);
    o.include_occluded = bosch->include_occluded;
    o.min_box_size = bosch->min_box;
    o.task = bosch->task;
    finish_import(import_bosch(bosch->source, o), *bosch, "Bosch");
  });

  auto csv = std::make_shared<ImportArgs>();
  auto* v = import->add_subcommand("csv", "plain CSV: image,task,label[,x,y,w,h][,split][,id]");
  v->add_option("--csv", csv->source, "CSV file")->required()->check(CLI::ExistingFile);
  add_common(v, csv);
  v->callback([csv] { finish_import(import_csv(csv->source, import_options(*csv)), *csv, "CSV"); });

  auto waymo = std::make_shared<WaymoArgs>();
  auto* w = import->add_subcommand("waymo", "Waymo Open Dataset perception segments (TFRecord files of Frame records)");
  w->add_option("segments", waymo->segments, "segment files (.tfrecord)")->required()->check(CLI::ExistingFile);
  w->add_option("--out,-o", waymo->out, "manifest to write (JSONL)")->required();
  w->add_option("--images-dir", waymo->images_dir, "folder the camera images are written to (as JPEG files)")->required();
  w->add_option("--cameras", waymo->cameras, "only these cameras (default: all), e.g. FRONT,FRONT_LEFT")->delimiter(',');
  w->add_option("--types", waymo->types, "object types to import (default: pedestrian,cyclist,vehicle,sign)")->delimiter(',');
  w->add_option("--min-box", waymo->min_box, "skip boxes narrower or lower than this many pixels (object records)")->capture_default_str();
  w->add_flag("--skip-bad", waymo->skip_bad, "list a corrupt or truncated record as a problem and go on, instead of failing");
  w->add_flag("--strict", waymo->strict, "fail on any problem and write nothing");
  w->callback([waymo] { run_waymo_import(*waymo); });
}

void run_check(const CheckArgs& a) {
  ManifestLoadOptions options;
  options.check_images = !a.no_check_images;
  if (!a.tasks.empty()) {
    const std::vector<std::filesystem::path> paths(a.tasks.begin(), a.tasks.end());
    options.known_labels = known_labels(load_tasks(paths));
  }
  const Manifest m = load_manifest(a.manifest, options);
  report_problems(m);
  std::printf("%s", fmt::format("{}: {} from {}, {}{}\n", a.manifest, count(m.records.size(), "record"),
                                count(static_cast<size_t>(m.lines_read), "line"), count(m.problems.size(), "problem"),
                                a.tasks.empty() ? "" : " (tasks and labels checked)")
                        .c_str());
  std::printf("%s", summary_table(m.records).c_str());
  if (a.strict && !m.problems.empty()) {
    fail("{}: {} (--strict)", a.manifest, count(m.problems.size(), "problem"));
  }
}

}  // namespace

void register_dataset(CLI::App& app) {
  auto* dataset = app.add_subcommand("dataset", "labelled datasets for profiling: import and check manifests");
  dataset->require_subcommand(1);
  register_import(*dataset);

  auto check = std::make_shared<CheckArgs>();
  auto* c = dataset->add_subcommand("check", "validate a manifest and count its records per task, label and split");
  c->add_option("manifest", check->manifest, "manifest (JSONL)")->required()->check(CLI::ExistingFile);
  c->add_option("--tasks", check->tasks, "task definitions (YAML file or folder) to check task ids and labels against");
  c->add_flag("--strict", check->strict, "fail when there is any problem");
  c->add_flag("--no-check-images", check->no_check_images, "do not require the image files to exist");
  c->callback([check] { run_check(*check); });
}

}  // namespace navee::cli
