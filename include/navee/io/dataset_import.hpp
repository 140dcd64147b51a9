#pragma once
// Importers from the datasets the Nav-EE paper uses into navee's JSONL manifest (io/manifest.hpp).
//
// COCO-format annotations (CODA ships them): a mapping file says which categories feed which task and
// label. Bosch Small Traffic Lights: its YAML list of images with boxes labelled Red/Yellow/Green/off and
// arrow variants (RedLeft, GreenStraightRight, ...), with an `occluded` flag. A plain CSV
// (header: image,task,label[,x,y,w,h][,split][,id]). Waymo Open Dataset perception TFRecord segments:
// camera images written out as JPEG files, frame-level presence and per-object records from the 2D
// camera labels. Every problem names the file and line (or the annotation id, or the record and its byte
// offset) and is counted; `strict` makes it fatal.

#include <navee/io/manifest.hpp>
#include <navee/io/waymo.hpp>

#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace navee {

struct ImportOptions {
  bool strict = false;
  bool check_images = true;
  std::filesystem::path image_root;  // images are looked up under it (default: the annotation file's folder)
  SplitFractions split_fractions;
  uint64_t split_seed = 0;
};

// COCO: mapping YAML, e.g.
//   tasks:
//     - task: pedestrian           # one record per annotation of these categories, cropped to its box
//       mode: object               # object | presence
//       categories: {pedestrian: "yes", cyclist: "no", car: "no"}
//     - task: animal
//       mode: presence             # one record per image: label_present if any listed category occurs
//       categories: [dog, cat, animal]
//       label_present: "yes"
//       label_absent: "no"
//   min_box_size: 8                # object mode: smaller boxes are skipped (counted)
struct CocoMapping;
CocoMapping load_coco_mapping(const std::filesystem::path& path);
Manifest import_coco(const std::filesystem::path& annotations_json, const CocoMapping& mapping,
                     const ImportOptions& options = {});

// Bosch Small Traffic Lights (train.yaml / test.yaml): one record per box, task `traffic_light_state`, label
// red/yellow/green/off (arrow variants map to their colour); occluded boxes are skipped unless
// include_occluded; boxes below min_box_size pixels (width or height) are skipped and counted.
struct BoschImportOptions : ImportOptions {
  std::string task = "traffic_light_state";  // config/tasks/bosch.yaml
  bool include_occluded = false;
  double min_box_size = 0;
};
Manifest import_bosch(const std::filesystem::path& yaml_path, const BoschImportOptions& options = {});

Manifest import_csv(const std::filesystem::path& csv_path, const ImportOptions& options = {});

class Progress;

// Waymo Open Dataset perception (v1) segments (TFRecord files of waymo.open_dataset.Frame). Per camera
// image of a selected camera that has camera labels, the JPEG is written once as
// <images_dir>/<segment>/<timestamp_micros>_<CAMERA>.jpg (the record's bytes as they are) and it gets:
//   - one record per frame-level task of config/tasks/waymo.yaml whose types are selected, no box:
//     waymo_person (pedestrian, cyclist), waymo_vehicle (vehicle): "yes" when the camera's labels hold a
//     box of the task's types, else "no"; id "<task>/<segment>/<timestamp>/<CAMERA>";
//   - per box of a selected type, at least min_box_size wide and high, one record per object task of
//     config/tasks/coda.yaml whose type is selected: pedestrian, cyclist, vehicle, cropped to the box
//     (top-left [x, y, w, h] from centre and length/width), "yes" for the task's own type and "no" for
//     the others (signs are negatives only); id "<task>/<segment>/<timestamp>/<CAMERA>/<label id>".
// The segment is the frame's context name (characters other than letters, digits, '.', '-', '_' become
// '_'). A bad or truncated TFRecord record, or one that is not a Frame, throws navee::Error naming the
// file, the record and its byte offset; with skip_bad it is a problem instead and reading goes on.
struct WaymoImportOptions : ImportOptions {
  std::filesystem::path images_dir;  // required
  std::vector<int> cameras;          // waymo camera names (waymo::camera_from_name); empty: all
  std::vector<waymo::ObjectType> types = {waymo::ObjectType::Pedestrian, waymo::ObjectType::Cyclist,
                                          waymo::ObjectType::Vehicle, waymo::ObjectType::Sign};
  double min_box_size = 0;       // object records: smaller boxes are skipped (counted)
  bool skip_bad = false;
  Progress* progress = nullptr;  // advanced once per frame when given
};
Manifest import_waymo(std::span<const std::filesystem::path> segments, const WaymoImportOptions& options);

// --- definition of the COCO mapping (kept in the header so callers can build one in code) ---
struct CocoTaskMapping {
  enum class Mode { Object, Presence } mode = Mode::Object;
  std::string task;
  std::map<std::string, std::string> object_labels;  // object mode: category name -> label
  std::vector<std::string> presence_categories;      // presence mode
  std::string label_present = "yes", label_absent = "no";
};
struct CocoMapping {
  std::vector<CocoTaskMapping> tasks;
  double min_box_size = 0;
  std::filesystem::path source;
};

}  // namespace navee
