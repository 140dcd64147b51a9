// Waymo Open Dataset frames and their import: the shared fixture's frames, images and boxes equal its
// truth JSON; the importer writes each used camera image once with the record's bytes, makes the
// frame-level and per-object records of the shipped tasks with top-left boxes, and reports bad records
// (with their byte offsets) as errors, or with skip_bad as counted problems. Edge cases use frames
// encoded here by hand in protobuf's wire format, which also checks the vendored field numbers
// independently of the generated code.

#include <navee/core/error.hpp>
#include <navee/io/dataset_import.hpp>
#include <navee/io/file_hash.hpp>
#include <navee/io/manifest.hpp>
#include <navee/io/tfrecord.hpp>
#include <navee/io/waymo.hpp>

#include "support/error_text.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

// A namespace of this file's own: its helpers cannot clash with other files' in a unity build.
namespace navee::waymo_import_test {

using nlohmann::json;
using test::error_of;
using waymo::ObjectType;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

constexpr const char* kFixture = "fixtures/waymo/sample.tfrecord";
constexpr const char* kTruth = "fixtures/waymo/sample_truth.json";

std::vector<waymo::Frame> fixture_frames() {
  TfRecordReader reader(test::shared_path(kFixture));
  std::vector<waymo::Frame> frames;
  std::string data;
  while (reader.next(data)) frames.push_back(waymo::decode_frame(data, reader.where(reader.record_index(), reader.record_offset())));
  return frames;
}

json truth() { return json::parse(test::read_text_file(test::shared_path(kTruth))); }

std::string type_name_upper(ObjectType t) {
  std::string s = "TYPE_" + std::string(waymo::object_type_name(t));
  for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

TEST(WaymoFrame, FixtureFramesEqualTheirTruth) {
  NAVEE_REQUIRE_SHARED(kFixture);
  NAVEE_REQUIRE_SHARED(kTruth);
  const json t = truth();
  const std::vector<waymo::Frame> frames = fixture_frames();
  ASSERT_EQ(frames.size(), t["frames"].size());
  ASSERT_EQ(frames.size(), t["num_records"].get<size_t>());
  size_t n_boxes = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    const waymo::Frame& frame = frames[f];
    const json& tf = t["frames"][f];
    EXPECT_EQ(frame.context_name, tf["context_name"].get<std::string>());
    EXPECT_EQ(frame.timestamp_micros, tf["timestamp_micros"].get<int64_t>());
    EXPECT_EQ(frame.time_of_day, tf["time_of_day"].get<std::string>());
    EXPECT_EQ(frame.weather, tf["weather"].get<std::string>());
    EXPECT_EQ(frame.location, tf["location"].get<std::string>());
    ASSERT_EQ(frame.images.size(), tf["cameras"].size());
    ASSERT_EQ(frame.camera_labels.size(), tf["cameras"].size());
    for (size_t c = 0; c < frame.images.size(); ++c) {
      const json& tc = tf["cameras"][c];
      SCOPED_TRACE(tc["name"].get<std::string>());
      const waymo::CameraImage& image = frame.images[c];
      EXPECT_EQ(image.camera, tc["name_id"].get<int>());
      EXPECT_EQ(waymo::camera_name(image.camera), tc["name"].get<std::string>());
      EXPECT_EQ(waymo::camera_from_name(tc["name"].get<std::string>()), image.camera);
      EXPECT_EQ(image.jpeg.size(), tc["jpeg_bytes"].get<size_t>());
      EXPECT_EQ(sha256_hex(image.jpeg), tc["jpeg_sha256"].get<std::string>());
      const waymo::CameraCalibration* calibration = frame.calibration(image.camera);
      ASSERT_NE(calibration, nullptr);
      EXPECT_EQ(calibration->width, tc["width"].get<int>());
      EXPECT_EQ(calibration->height, tc["height"].get<int>());

      const waymo::CameraLabels* labels = frame.labels(image.camera);
      ASSERT_NE(labels, nullptr);
      EXPECT_EQ(labels, &frame.camera_labels[c]) << "labels in the same order as the images";
      ASSERT_EQ(labels->boxes.size(), tc["boxes"].size());
      for (size_t b = 0; b < labels->boxes.size(); ++b) {
        const waymo::CameraBox& box = labels->boxes[b];
        const json& tb = tc["boxes"][b];
        EXPECT_EQ(box.id, tb["id"].get<std::string>());
        EXPECT_EQ(box.type_id, tb["type_id"].get<int>());
        EXPECT_EQ(type_name_upper(box.type), tb["type"].get<std::string>());
        EXPECT_EQ(box.center_x, tb["center_x"].get<double>());
        EXPECT_EQ(box.center_y, tb["center_y"].get<double>());
        EXPECT_EQ(box.length, tb["length"].get<double>());
        EXPECT_EQ(box.width, tb["width"].get<double>());
        const BoundingBox top_left = box.top_left();
        EXPECT_EQ(top_left.x, tb["x"].get<double>());
        EXPECT_EQ(top_left.y, tb["y"].get<double>());
        EXPECT_EQ(top_left.width, tb["w"].get<double>());
        EXPECT_EQ(top_left.height, tb["h"].get<double>());
        ++n_boxes;
      }
    }
  }
  EXPECT_EQ(n_boxes, 18u);
}

TEST(WaymoFrame, NamesOfCamerasAndTypes) {
  EXPECT_EQ(waymo::camera_name(3), "FRONT_RIGHT");
  EXPECT_EQ(waymo::camera_name(42), "CAMERA_42");
  EXPECT_EQ(waymo::camera_from_name("side_left"), 4);
  EXPECT_EQ(waymo::camera_from_name("UNKNOWN"), std::nullopt);
  EXPECT_EQ(waymo::camera_from_name("TOP"), std::nullopt);
  EXPECT_EQ(waymo::object_type_from_name("cyclist"), ObjectType::Cyclist);
  EXPECT_EQ(waymo::object_type_from_name("TYPE_SIGN"), ObjectType::Sign);
  EXPECT_EQ(waymo::object_type_from_name("car"), std::nullopt);
}

TEST(WaymoFrame, BytesThatAreNotAFrameAreAnError) {
  const std::string e = error_of([] { waymo::decode_frame("\xff\xff\xff", "seg.tfrecord: record 4 at byte offset 99"); });
  EXPECT_TRUE(contains(e, "seg.tfrecord: record 4 at byte offset 99: not a waymo.open_dataset.Frame protobuf message")) << e;
  const std::string empty = error_of([] { waymo::decode_frame("", "seg.tfrecord: record 0 at byte offset 0"); });
  EXPECT_TRUE(contains(empty, "neither a context name nor a camera image")) << empty;
}

// --- protobuf wire format, by hand (field numbers from the upstream dataset.proto / label.proto) ---

class Wire {
 public:
  Wire& varint(uint32_t field, uint64_t v) {
    key(field, 0);
    put(v);
    return *this;
  }
  Wire& bytes(uint32_t field, std::string_view b) {
    key(field, 2);
    put(b.size());
    s_.append(b);
    return *this;
  }
  Wire& message(uint32_t field, const Wire& m) { return bytes(field, m.s_); }
  Wire& f64(uint32_t field, double d) {
    key(field, 1);
    uint64_t v = 0;
    std::memcpy(&v, &d, 8);
    for (int i = 0; i < 8; ++i) s_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
    return *this;
  }
  const std::string& str() const { return s_; }

 private:
  void key(uint32_t field, uint32_t wire_type) { put(uint64_t{field} << 3 | wire_type); }
  void put(uint64_t v) {
    while (v >= 0x80) {
      s_.push_back(static_cast<char>((v & 0x7F) | 0x80));
      v >>= 7;
    }
    s_.push_back(static_cast<char>(v));
  }
  std::string s_;
};

const std::string kJpeg = std::string("\xff\xd8\xff\xe0", 4) + "not really a picture, but it starts like one";

struct Box {
  int type;
  double cx, cy, length, width;
  std::string id;
};

Wire label(const Box& b) {
  Wire box;
  box.f64(1, b.cx).f64(2, b.cy).f64(5, b.length).f64(4, b.width);
  Wire l;
  l.message(1, box).varint(3, static_cast<uint64_t>(b.type));
  if (!b.id.empty()) l.bytes(4, b.id);
  return l;
}

struct Camera {
  int name;
  std::string image = kJpeg;
  bool labelled = true;
  std::vector<Box> boxes;
};

std::string frame_bytes(const std::string& context, int64_t timestamp, const std::vector<Camera>& cameras) {
  Wire ctx;
  ctx.bytes(1, context);
  for (const Camera& c : cameras) ctx.message(2, Wire().varint(1, static_cast<uint64_t>(c.name)).varint(4, 640).varint(5, 480));
  ctx.message(4, Wire().bytes(2, "Night").bytes(3, "location_phx").bytes(4, "sunny"));
  Wire frame;
  frame.message(1, ctx).varint(2, static_cast<uint64_t>(timestamp));
  frame.message(3, Wire().f64(1, 1.0));  // Frame.pose, not declared in the vendored proto: skipped
  for (const Camera& c : cameras) frame.message(4, Wire().varint(1, static_cast<uint64_t>(c.name)).bytes(2, c.image));
  for (const Camera& c : cameras) {
    if (!c.labelled) continue;
    Wire labels;
    labels.varint(1, static_cast<uint64_t>(c.name));
    for (const Box& b : c.boxes) labels.message(2, label(b));
    frame.message(8, labels);
  }
  return frame.str();
}

void write_bytes(const std::filesystem::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

std::map<std::string, const ManifestRecord*> by_id(const Manifest& m) {
  std::map<std::string, const ManifestRecord*> out;
  for (const auto& r : m.records) out[r.id] = &r;
  return out;
}

TEST(WaymoFrame, HandEncodedFrameDecodes) {
  const std::string bytes = frame_bytes("seg_1", 77, {{1, kJpeg, true, {{2, 10.5, 20, 9, 8, "p1"}, {9, 1, 1, 1, 1, "odd"}}}});
  const waymo::Frame f = waymo::decode_frame(bytes, "hand");
  EXPECT_EQ(f.context_name, "seg_1");
  EXPECT_EQ(f.timestamp_micros, 77);
  EXPECT_EQ(f.time_of_day, "Night");
  EXPECT_EQ(f.weather, "sunny");
  EXPECT_EQ(f.location, "location_phx");
  ASSERT_EQ(f.images.size(), 1u);
  EXPECT_EQ(f.images[0].jpeg, kJpeg);
  ASSERT_EQ(f.camera_labels.size(), 1u);
  ASSERT_EQ(f.camera_labels[0].boxes.size(), 2u);
  const waymo::CameraBox& b = f.camera_labels[0].boxes[0];
  EXPECT_EQ(b.type, ObjectType::Pedestrian);
  EXPECT_EQ(b.id, "p1");
  EXPECT_EQ(b.top_left().x, 6.0);
  EXPECT_EQ(b.top_left().y, 16.0);
  EXPECT_EQ(b.top_left().width, 9.0);
  EXPECT_EQ(b.top_left().height, 8.0);
  // A Label.Type value this proto does not know is not a type navee uses (proto2 keeps it as unknown).
  EXPECT_EQ(f.camera_labels[0].boxes[1].type, ObjectType::Unknown);
}

TEST(ImportWaymo, FixtureImportMatchesTheTruth) {
  NAVEE_REQUIRE_SHARED(kFixture);
  NAVEE_REQUIRE_SHARED(kTruth);
  test::TempDir dir;
  WaymoImportOptions options;
  options.images_dir = dir / "images";
  const std::vector<std::filesystem::path> segments = {test::shared_path(kFixture)};
  const Manifest m = import_waymo(segments, options);
  EXPECT_TRUE(m.problems.empty()) << format_problems(m.problems);
  EXPECT_EQ(m.lines_read, 3);
  EXPECT_TRUE(m.skipped.empty());

  const json t = truth();
  const auto records = by_id(m);
  size_t expected = 0;
  std::set<std::filesystem::path> images;
  for (const json& tf : t["frames"]) {
    const std::string segment = tf["context_name"].get<std::string>();
    const int64_t ts = tf["timestamp_micros"].get<int64_t>();
    for (const json& tc : tf["cameras"]) {
      const std::string camera = tc["name"].get<std::string>();
      const std::string base = segment + "/" + std::to_string(ts) + "/" + camera;
      const std::filesystem::path image = dir / "images" / segment / (std::to_string(ts) + "_" + camera + ".jpg");
      EXPECT_EQ(sha256_file(image), tc["jpeg_sha256"].get<std::string>()) << image;
      images.insert(image);
      bool person = false, vehicle = false;
      for (const json& tb : tc["boxes"]) {
        const std::string type = tb["type"].get<std::string>();
        person = person || type == "TYPE_PEDESTRIAN" || type == "TYPE_CYCLIST";
        vehicle = vehicle || type == "TYPE_VEHICLE";
        for (const auto& [task, own] : std::map<std::string, std::string>{
                 {"pedestrian", "TYPE_PEDESTRIAN"}, {"cyclist", "TYPE_CYCLIST"}, {"vehicle", "TYPE_VEHICLE"}}) {
          const std::string id = task + "/" + base + "/" + tb["id"].get<std::string>();
          const auto it = records.find(id);
          ASSERT_NE(it, records.end()) << id;
          const ManifestRecord& r = *it->second;
          EXPECT_EQ(r.task, task);
          EXPECT_EQ(r.label, type == own ? "yes" : "no") << id;
          EXPECT_EQ(r.image, image);
          ASSERT_TRUE(r.box.has_value());
          EXPECT_EQ(r.box->x, tb["x"].get<double>()) << id;
          EXPECT_EQ(r.box->y, tb["y"].get<double>()) << id;
          EXPECT_EQ(r.box->width, tb["w"].get<double>()) << id;
          EXPECT_EQ(r.box->height, tb["h"].get<double>()) << id;
          ++expected;
        }
      }
      for (const auto& [task, present] : std::map<std::string, bool>{{"waymo_person", person}, {"waymo_vehicle", vehicle}}) {
        const auto it = records.find(task + "/" + base);
        ASSERT_NE(it, records.end()) << task << "/" << base;
        EXPECT_EQ(it->second->label, present ? "yes" : "no");
        EXPECT_FALSE(it->second->box.has_value());
        EXPECT_EQ(it->second->image, image);
        ++expected;
      }
    }
  }
  EXPECT_EQ(m.records.size(), expected);
  EXPECT_EQ(expected, 18u * 3 + 8u * 2);
  size_t files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir / "images")) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, images.size());
  EXPECT_EQ(files, 8u);

  // The written manifest loads back clean, with the shipped tasks' labels.
  const auto out = dir / "waymo.jsonl";
  write_manifest(out, m.records);
  ManifestLoadOptions load;
  load.known_labels = {{"waymo_person", {"yes", "no"}}, {"waymo_vehicle", {"yes", "no"}}, {"pedestrian", {"yes", "no"}},
                       {"cyclist", {"yes", "no"}},      {"vehicle", {"yes", "no"}}};
  const Manifest back = load_manifest(out, load);
  EXPECT_TRUE(back.problems.empty()) << format_problems(back.problems);
  EXPECT_EQ(back.records.size(), m.records.size());
}

TEST(ImportWaymo, CamerasTypesAndMinBoxSelect) {
  NAVEE_REQUIRE_SHARED(kFixture);
  test::TempDir dir;
  WaymoImportOptions options;
  options.images_dir = dir / "images";
  options.cameras = {1};  // FRONT
  options.types = {ObjectType::Pedestrian, ObjectType::Sign};
  options.min_box_size = 60;
  const std::vector<std::filesystem::path> segments = {test::shared_path(kFixture)};
  const Manifest m = import_waymo(segments, options);
  EXPECT_TRUE(m.problems.empty()) << format_problems(m.problems);
  EXPECT_EQ(m.skipped.at("camera not selected (--cameras)"), 5);
  std::set<std::string> tasks;
  for (const auto& r : m.records) {
    tasks.insert(r.task);
    EXPECT_TRUE(contains(r.id, "/FRONT")) << r.id;
    if (r.box) {
      EXPECT_TRUE(r.box->width >= 60 && r.box->height >= 60) << r.id;
    }
  }
  EXPECT_EQ(tasks, (std::set<std::string>{"waymo_person", "pedestrian"}));
  EXPECT_GT(m.skipped.at("box type not selected (--types)"), 0);
  size_t files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir / "images")) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 3u);  // the FRONT image of each frame
}

TEST(ImportWaymo, CorruptRecordIsAnErrorOrWithSkipBadACountedProblem) {
  NAVEE_REQUIRE_SHARED(kFixture);
  test::TempDir dir;
  std::string bytes = test::read_text_file(test::shared_path(kFixture));
  bytes[128257 + 5000] ^= 0x10;  // inside frame 1's data
  const auto seg = dir / "corrupt.tfrecord";
  write_bytes(seg, bytes);
  WaymoImportOptions options;
  options.images_dir = dir / "images";
  const std::vector<std::filesystem::path> segments = {seg};
  const std::string e = error_of([&] { import_waymo(segments, options); });
  EXPECT_TRUE(contains(e, seg.string() + ": record 1 at byte offset 128257: data CRC mismatch")) << e;

  options.skip_bad = true;
  const Manifest m = import_waymo(segments, options);
  ASSERT_EQ(m.problems.size(), 1u) << format_problems(m.problems);
  EXPECT_EQ(m.problems[0].record_id, "record 1 at byte offset 128257");
  EXPECT_TRUE(contains(m.problems[0].message, "data CRC mismatch")) << m.problems[0].message;
  EXPECT_EQ(m.lines_read, 2);
  EXPECT_EQ(m.records.size(), 70u - 6u * 3u - 2u * 2u);  // frame 1's 6 boxes x 3 tasks and 2 images x 2 tasks are gone
  options.strict = true;
  EXPECT_TRUE(contains(error_of([&] { import_waymo(segments, options); }), "strict")) << "strict makes the skipped record fatal";

  // Cut inside the last record's data.
  const auto cut = dir / "cut.tfrecord";
  const std::string original = test::read_text_file(test::shared_path(kFixture));
  write_bytes(cut, original.substr(0, original.size() - 1000));
  const std::vector<std::filesystem::path> cut_segments = {cut};
  WaymoImportOptions plain;
  plain.images_dir = dir / "images2";
  const std::string t = error_of([&] { import_waymo(cut_segments, plain); });
  EXPECT_TRUE(contains(t, cut.string() + ": record 2 at byte offset 214149: truncated record")) << t;
}

TEST(ImportWaymo, HandMadeEdgeCases) {
  test::TempDir dir;
  const std::string seg = tfrecord_frame(frame_bytes(
                              "seg/../x", 100,
                              {{1, kJpeg, true, {{2, 5, 5, 20, 30, "edge"}, {0, 50, 50, 10, 10, "unknown"}, {1, 50, 50, 4, 4, "tiny"}}},
                               {2, kJpeg, false, {}},
                               {3, "GIF89a", true, {}},
                               {4, kJpeg, true, {{4, 600, 400, 100, 200, ""}, {3, 50, 50, 0, 10, "flat"}}}})) +
                          tfrecord_frame("\xff\xff") + tfrecord_frame(frame_bytes("seg/../x", 100, {{1, kJpeg, true, {}}}));
  const auto path = dir / "seg.tfrecord";
  write_bytes(path, seg);
  WaymoImportOptions options;
  options.images_dir = dir / "images";
  options.min_box_size = 5;
  options.skip_bad = true;
  const std::vector<std::filesystem::path> segments = {path};
  const Manifest m = import_waymo(segments, options);
  const auto records = by_id(m);
  // Context names become safe file names; the image is written once per camera image with records.
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "images/seg_.._x/100_FRONT.jpg"));
  EXPECT_EQ(test::read_text_file(dir / "images/seg_.._x/100_FRONT.jpg"), kJpeg);
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "images/seg_.._x/100_SIDE_LEFT.jpg"));
  EXPECT_FALSE(std::filesystem::exists(dir / "images/seg_.._x/100_FRONT_LEFT.jpg")) << "not labelled";
  EXPECT_FALSE(std::filesystem::exists(dir / "images/seg_.._x/100_FRONT_RIGHT.jpg")) << "not a JPEG";

  // A box overhanging the top-left corner is clipped to the image; one past the calibrated size too.
  const ManifestRecord* edge = records.at("pedestrian/seg_.._x/100/FRONT/edge");
  EXPECT_EQ(edge->label, "yes");
  EXPECT_EQ(edge->box->x, 0);
  EXPECT_EQ(edge->box->y, 0);
  EXPECT_EQ(edge->box->width, 15);
  EXPECT_EQ(edge->box->height, 20);
  const ManifestRecord* cyclist = records.at("cyclist/seg_.._x/100/SIDE_LEFT/0");  // no id: its index
  EXPECT_EQ(cyclist->label, "yes");
  EXPECT_EQ(cyclist->box->x, 550);
  EXPECT_EQ(cyclist->box->y, 300);
  EXPECT_EQ(cyclist->box->width, 90);   // clipped at 640
  EXPECT_EQ(cyclist->box->height, 180);  // clipped at 480
  EXPECT_EQ(records.at("waymo_person/seg_.._x/100/FRONT")->label, "yes");
  EXPECT_EQ(records.at("waymo_vehicle/seg_.._x/100/FRONT")->label, "yes") << "the tiny vehicle counts for presence";
  EXPECT_EQ(records.count("vehicle/seg_.._x/100/FRONT/tiny"), 0u);
  EXPECT_EQ(m.skipped.at("box smaller than min_box_size"), 1);
  EXPECT_EQ(m.skipped.at("box of unknown type"), 1);
  EXPECT_EQ(m.skipped.at("camera image without camera labels (not labelled)"), 1);

  std::vector<std::string> problems;
  for (const auto& p : m.problems) problems.push_back(format_problem(p));
  const auto has = [&](const std::string& part) {
    return std::any_of(problems.begin(), problems.end(), [&](const std::string& p) { return contains(p, part); });
  };
  EXPECT_TRUE(has("(seg_.._x/100/FRONT_RIGHT): the FRONT_RIGHT camera image (6 bytes) is not JPEG data")) << format_problems(m.problems);
  EXPECT_TRUE(has("(seg_.._x/100/SIDE_LEFT/flat): box size 0 x 10 is not positive")) << format_problems(m.problems);
  EXPECT_TRUE(has("(record 1 at byte offset ")) << format_problems(m.problems);
  EXPECT_TRUE(has("not a waymo.open_dataset.Frame protobuf message")) << format_problems(m.problems);
  EXPECT_TRUE(has("duplicate id 'waymo_person/seg_.._x/100/FRONT'")) << "the repeated frame: " << format_problems(m.problems);
  EXPECT_EQ(m.problems.size(), 5u) << format_problems(m.problems);
}

TEST(ImportWaymo, OptionsAreChecked) {
  WaymoImportOptions options;
  const std::vector<std::filesystem::path> none;
  EXPECT_TRUE(contains(error_of([&] { import_waymo(std::vector<std::filesystem::path>{"x.tfrecord"}, options); }), "images folder"));
  options.images_dir = "images";
  EXPECT_TRUE(contains(error_of([&] { import_waymo(none, options); }), "no segment files"));
  options.min_box_size = -1;
  EXPECT_TRUE(contains(error_of([&] { import_waymo(std::vector<std::filesystem::path>{"x.tfrecord"}, options); }), "min_box_size"));
}

}  // namespace navee::waymo_import_test
