// Waymo Open Dataset perception segments -> manifest records (the mapping: include/navee/io/dataset_import.hpp
// and docs/datasets.md). Streams: one TFRecord record, i.e. one decoded frame, is held at a time, and
// each camera image is written out as soon as its records are known.

#include "io/manifest_support.hpp"

#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/io/dataset_import.hpp>
#include <navee/io/tfrecord.hpp>
#include <navee/io/waymo.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <system_error>

namespace navee {
namespace {

using waymo::ObjectType;

// The frame-level tasks of config/tasks/waymo.yaml and the types whose presence makes them "yes".
struct FrameTask {
  const char* task;
  std::vector<ObjectType> types;
};
const std::vector<FrameTask>& frame_tasks() {
  static const std::vector<FrameTask> tasks = {{"waymo_person", {ObjectType::Pedestrian, ObjectType::Cyclist}},
                                               {"waymo_vehicle", {ObjectType::Vehicle}}};
  return tasks;
}

// The object tasks of config/tasks/coda.yaml (crop: box) and the type that makes a box "yes".
struct ObjectTask {
  const char* task;
  ObjectType type;
};
constexpr ObjectTask kObjectTasks[] = {
    {"pedestrian", ObjectType::Pedestrian}, {"cyclist", ObjectType::Cyclist}, {"vehicle", ObjectType::Vehicle}};

bool contains(const std::vector<ObjectType>& types, ObjectType t) { return std::find(types.begin(), types.end(), t) != types.end(); }

// A file-name-safe segment key: what a context name holds (digits and '_') passes unchanged.
std::string segment_key(std::string_view context_name, const std::filesystem::path& file) {
  std::string key(context_name.empty() ? file.stem().string() : std::string(context_name));
  for (auto& c : key) {
    const auto u = static_cast<unsigned char>(c);
    if (!(std::isalnum(u) != 0 || c == '-' || c == '_' || c == '.')) c = '_';
  }
  if (key.empty() || key == "." || key == "..") key = "segment";
  return key;
}

bool looks_like_jpeg(std::string_view bytes) {
  return bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF && static_cast<unsigned char>(bytes[1]) == 0xD8 &&
         static_cast<unsigned char>(bytes[2]) == 0xFF;
}

void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) fail("{}: cannot create the folder: {}", path.parent_path().string(), ec.message());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) fail("{}: cannot write the camera image", path.string());
}

// The box in top-left form, clipped to the image (to 0 on the left and top; to the calibrated size on
// the right and bottom when the frame has it): labels that overhang an edge by a fraction of a pixel
// would otherwise be a problem for a box that is in fact usable.
BoundingBox clipped_box(const waymo::CameraBox& b, const waymo::CameraCalibration* calibration) {
  const BoundingBox raw = b.top_left();
  double x0 = std::max(raw.x, 0.0), y0 = std::max(raw.y, 0.0);
  double x1 = raw.x + raw.width, y1 = raw.y + raw.height;
  if (calibration != nullptr && calibration->width > 0 && calibration->height > 0) {
    x1 = std::min(x1, static_cast<double>(calibration->width));
    y1 = std::min(y1, static_cast<double>(calibration->height));
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

class WaymoImporter {
 public:
  WaymoImporter(Manifest& manifest, const WaymoImportOptions& options)
      : manifest_(manifest), options_(options), log_(manifest, options.strict), checks_(false, nullptr),
        images_dir_(std::filesystem::absolute(options.images_dir).lexically_normal()) {}

  void segment(const std::filesystem::path& path) {
    TfRecordReader reader(path, TfRecordOptions{.skip_bad = options_.skip_bad});
    std::string data;
    size_t warnings_seen = 0;
    const auto report_warnings = [&] {
      for (; warnings_seen < reader.warnings().size(); ++warnings_seen) {
        const TfRecordWarning& w = reader.warnings()[warnings_seen];
        log_.add(path, 0, fmt::format("record {} at byte offset {}", w.index, w.offset), w.what + " (skipped: --skip-bad)");
      }
    };
    while (reader.next(data)) {
      report_warnings();
      ++manifest_.lines_read;
      const std::string where = reader.where(reader.record_index(), reader.record_offset());
      waymo::Frame frame;
      try {
        frame = waymo::decode_frame(data, where);
      } catch (const Error& e) {
        if (!options_.skip_bad) throw;
        std::string reason = e.what();
        if (reason.rfind(where + ": ", 0) == 0) reason.erase(0, where.size() + 2);
        log_.add(path, 0, fmt::format("record {} at byte offset {}", reader.record_index(), reader.record_offset()),
                 reason + " (skipped: --skip-bad)");
        continue;
      }
      add_frame(frame, path);
      if (options_.progress != nullptr) options_.progress->advance();
    }
    report_warnings();
  }

 private:
  void add_frame(const waymo::Frame& frame, const std::filesystem::path& file) {
    const std::string segment = segment_key(frame.context_name, file);
    for (const waymo::CameraImage& image : frame.images) {
      const std::string camera = waymo::camera_name(image.camera);
      if (!options_.cameras.empty() &&
          std::find(options_.cameras.begin(), options_.cameras.end(), image.camera) == options_.cameras.end()) {
        ++manifest_.skipped["camera not selected (--cameras)"];
        continue;
      }
      const waymo::CameraLabels* labels = frame.labels(image.camera);
      const std::string base = fmt::format("{}/{}/{}", segment, frame.timestamp_micros, camera);
      if (labels == nullptr) {
        ++manifest_.skipped["camera image without camera labels (not labelled)"];
        continue;
      }
      if (!looks_like_jpeg(image.jpeg)) {
        log_.add(file, 0, base, fmt::format("the {} camera image ({} bytes) is not JPEG data", camera, image.jpeg.size()));
        continue;
      }
      const std::filesystem::path path = images_dir_ / segment / fmt::format("{}_{}.jpg", frame.timestamp_micros, camera);
      std::vector<ManifestRecord> records;
      const auto add = [&](ManifestRecord r) {
        r.image = path;
        const std::vector<std::string> why = checks_.problems(r);
        for (const std::string& reason : why) log_.add(file, 0, r.id, reason);
        if (!why.empty()) return;
        r.split = split_for_id(r.id, options_.split_fractions, options_.split_seed);
        checks_.keep(r);
        records.push_back(std::move(r));
      };

      for (const FrameTask& t : frame_tasks()) {
        if (std::none_of(t.types.begin(), t.types.end(), [&](ObjectType type) { return contains(options_.types, type); })) continue;
        const bool present = std::any_of(labels->boxes.begin(), labels->boxes.end(),
                                         [&](const waymo::CameraBox& b) { return contains(t.types, b.type); });
        ManifestRecord r;
        r.id = fmt::format("{}/{}", t.task, base);
        r.task = t.task;
        r.label = present ? "yes" : "no";
        add(std::move(r));
      }

      const waymo::CameraCalibration* calibration = frame.calibration(image.camera);
      for (size_t index = 0; index < labels->boxes.size(); ++index) {
        const waymo::CameraBox& b = labels->boxes[index];
        if (b.type == ObjectType::Unknown) {
          ++manifest_.skipped["box of unknown type"];
          continue;
        }
        if (!contains(options_.types, b.type)) {
          ++manifest_.skipped["box type not selected (--types)"];
          continue;
        }
        const BoundingBox box = clipped_box(b, calibration);
        const std::string box_id = b.id.empty() ? std::to_string(index) : b.id;
        if (const std::string why = box_problem(box); !why.empty()) {
          log_.add(file, 0, fmt::format("{}/{}", base, box_id),
                   fmt::format("{} (center {}, {}, length {}, width {})", why, b.center_x, b.center_y, b.length, b.width));
          continue;
        }
        if (box.width < options_.min_box_size || box.height < options_.min_box_size) {
          ++manifest_.skipped["box smaller than min_box_size"];
          continue;
        }
        for (const ObjectTask& t : kObjectTasks) {
          if (!contains(options_.types, t.type)) continue;
          ManifestRecord r;
          r.id = fmt::format("{}/{}/{}", t.task, base, box_id);
          r.box = box;
          r.task = t.task;
          r.label = b.type == t.type ? "yes" : "no";
          add(std::move(r));
        }
      }
      if (records.empty()) continue;
      write_file(path, image.jpeg);
      for (ManifestRecord& r : records) manifest_.records.push_back(std::move(r));
    }
  }

  Manifest& manifest_;
  const WaymoImportOptions& options_;
  io_detail::ProblemLog log_;
  io_detail::RecordChecks checks_;
  std::filesystem::path images_dir_;
};

}  // namespace

Manifest import_waymo(std::span<const std::filesystem::path> segments, const WaymoImportOptions& options) {
  validate_split_fractions(options.split_fractions);
  if (!std::isfinite(options.min_box_size) || options.min_box_size < 0) {
    fail("waymo import: min_box_size {} must be a number >= 0", options.min_box_size);
  }
  if (options.images_dir.empty()) fail("waymo import: an images folder is required (the camera images are written there)");
  if (segments.empty()) fail("waymo import: no segment files given");
  Manifest manifest;
  manifest.path = segments.front();
  WaymoImporter importer(manifest, options);
  for (const std::filesystem::path& segment : segments) importer.segment(segment);
  return manifest;
}

}  // namespace navee
