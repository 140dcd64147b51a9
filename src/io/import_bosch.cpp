// Bosch Small Traffic Lights (train.yaml / test.yaml): a list of {path, boxes: [{label, occluded, x_min,
// x_max, y_min, y_max}]} -> one record per box, id "<path>#<box index>" (the index in the image's list,
// so skipping a box never renumbers the others). Lines come from the YAML marks.
//
// Two quirks of the published labels are repaired the way the dataset's own reader (read_label_file.py)
// does: a box with x_min > x_max (or y_min > y_max) has its corners swapped, and a corner left of or
// above the image is clipped to 0. Corners past the right/bottom edge are left to the consumer (that
// needs the image's size).

#include "io/manifest_support.hpp"

#include <navee/core/error.hpp>
#include <navee/io/dataset_import.hpp>

#include "core/yaml_error.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <system_error>
#include <utility>

namespace navee {
namespace {

using yaml::line_of;

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Red/Yellow/Green with an optional arrow (Left, Right, Straight, StraightLeft, StraightRight) -> the
// colour; off -> off. Case is ignored ("off" and "Off" both occur).
std::optional<std::string> traffic_light_state(std::string_view label) {
  const std::string l = lowercase(label);
  if (l == "off") return "off";
  for (const std::string_view colour : {"red", "yellow", "green"}) {
    if (l.compare(0, colour.size(), colour) != 0) continue;
    const std::string_view arrow = std::string_view(l).substr(colour.size());
    for (const std::string_view a : {"", "left", "right", "straight", "straightleft", "straightright"}) {
      if (arrow == a) return std::string(colour);
    }
  }
  return std::nullopt;
}

std::optional<double> number(const YAML::Node& box, const char* key) {
  const YAML::Node n = box[key];
  if (!n || !n.IsScalar()) return std::nullopt;
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

}  // namespace

Manifest import_bosch(const std::filesystem::path& yaml_path, const BoschImportOptions& options) {
  validate_split_fractions(options.split_fractions);
  if (!std::isfinite(options.min_box_size) || options.min_box_size < 0) {
    fail("bosch import: min_box_size {} must be a number >= 0", options.min_box_size);
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path.string());
  } catch (const YAML::BadFile&) {
    fail("{}: cannot open the Bosch label file", yaml_path.string());
  } catch (const YAML::Exception& e) {
    fail("{}: not valid YAML: {}", yaml_path.string(), e.what());
  }
  if (!root.IsSequence()) fail("{}: expected a list of images with 'path' and 'boxes' (Bosch Small Traffic Lights)", yaml_path.string());

  Manifest manifest;
  manifest.path = yaml_path;
  io_detail::ProblemLog log(manifest, options.strict);
  io_detail::RecordChecks checks(false, nullptr);
  const std::filesystem::path root_dir = options.image_root.empty() ? yaml_path.parent_path() : options.image_root;

  for (const YAML::Node& entry : root) {
    ++manifest.lines_read;
    const int entry_line = line_of(entry);
    if (!entry.IsMap()) {
      log.add(yaml_path, entry_line, {}, "expected a map with 'path' and 'boxes'");
      continue;
    }
    const YAML::Node path_node = entry["path"];
    if (!path_node || !path_node.IsScalar() || path_node.Scalar().empty()) {
      log.add(yaml_path, entry_line, {}, "missing or empty 'path'");
      continue;
    }
    const std::string path = std::filesystem::path(path_node.Scalar()).lexically_normal().generic_string();
    const YAML::Node boxes = entry["boxes"];
    if (!boxes || !(boxes.IsSequence() || boxes.IsNull())) {
      log.add(yaml_path, entry_line, path, "missing 'boxes' (a list, possibly empty)");
      continue;
    }
    const std::filesystem::path image = io_detail::resolve_image(root_dir, path_node.Scalar());
    bool image_checked = false, image_found = true;
    for (size_t index = 0; index < boxes.size(); ++index) {
      const YAML::Node box = boxes[index];
      const std::string id = fmt::format("{}#{}", path, index);
      const int line = line_of(box) > 0 ? line_of(box) : entry_line;
      if (!box.IsMap()) {
        log.add(yaml_path, line, id, "a box must be a map with label, occluded, x_min, x_max, y_min, y_max");
        continue;
      }
      const YAML::Node label_node = box["label"];
      if (!label_node || !label_node.IsScalar()) {
        log.add(yaml_path, line, id, "missing 'label'");
        continue;
      }
      const auto state = traffic_light_state(label_node.Scalar());
      if (!state) {
        log.add(yaml_path, line, id,
                fmt::format("unknown label '{}' (expected Red, Yellow, Green, off or an arrow variant such as RedLeft)",
                            label_node.Scalar()));
        continue;
      }
      auto x_min = number(box, "x_min"), x_max = number(box, "x_max");
      auto y_min = number(box, "y_min"), y_max = number(box, "y_max");
      if (!x_min || !x_max || !y_min || !y_max) {
        log.add(yaml_path, line, id, "x_min, x_max, y_min and y_max must all be numbers");
        continue;
      }
      bool occluded = false;
      if (const YAML::Node o = box["occluded"]) {
        try {
          occluded = o.as<bool>();
        } catch (const YAML::Exception&) {
          log.add(yaml_path, line, id, "'occluded' must be true or false");
          continue;
        }
      }
      if (*x_min > *x_max) std::swap(x_min, x_max);
      if (*y_min > *y_max) std::swap(y_min, y_max);
      const double x0 = std::max(*x_min, 0.0), y0 = std::max(*y_min, 0.0);
      ManifestRecord r;
      r.id = id;
      r.line = line;
      r.image = image;
      r.box = BoundingBox{x0, y0, *x_max - x0, *y_max - y0};
      r.task = options.task;
      r.label = *state;
      if (const auto why = checks.problems(r); !why.empty()) {
        for (const auto& reason : why) log.add(yaml_path, line, id, reason);
        continue;
      }
      if (occluded && !options.include_occluded) {
        ++manifest.skipped["occluded"];
        continue;
      }
      if (r.box->width < options.min_box_size || r.box->height < options.min_box_size) {
        ++manifest.skipped["box smaller than min_box_size"];
        continue;
      }
      if (options.check_images && !image_checked) {
        image_checked = true;
        std::error_code ec;
        image_found = std::filesystem::is_regular_file(image, ec);
        if (!image_found) log.add(yaml_path, entry_line, path, fmt::format("image {} not found", image.string()));
      }
      if (!image_found) continue;
      r.split = split_for_id(r.id, options.split_fractions, options.split_seed);
      checks.keep(r);
      manifest.records.push_back(std::move(r));
    }
  }
  return manifest;
}

}  // namespace navee
