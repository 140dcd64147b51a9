// navee-demo-drive on the shipped sample drive, through its binary as the demo runs it: frames.csv loads as
// `navee drive`'s camera stream; a light is in view where `navee nav replay` says the drive reaches a
// traffic-light stop line (and grows as it nears), people stand by the crosswalks it reaches; the lights'
// ROIs show their state; every object is a ROI of each object task, "yes" for its own; truth.jsonl has one
// line per frame that agrees with the CSV; the bytes depend only on the seed.

#include <navee/io/image_decode.hpp>
#include <navee/runtime/drive_io.hpp>

#include "support/demo_frames.hpp"
#include "support/run_command.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace navee {
namespace {

namespace fs = std::filesystem;

fs::path repo() { return fs::path(__FILE__).parent_path().parent_path().parent_path(); }
fs::path sample_map() { return repo() / "data" / "maps" / "autoware_sample_map.osm"; }
fs::path sample_route() { return repo() / "data" / "nav" / "autoware_sample_route.json"; }
fs::path sample_drive() { return repo() / "data" / "nav" / "autoware_sample_drive.csv"; }

test::CommandResult run_demo_drive(const std::vector<std::string>& args) {
  return test::run_program(fs::path(NAVEE_BINARY_DIR) / "bin" / "navee-demo-drive", args);
}

std::vector<std::string> drive_args(const fs::path& out, const std::string& seed) {
  return {"--map",   sample_map().string(), "--route", sample_route().string(), "--trajectory", sample_drive().string(),
          "--out",   out.string(),          "--every", "1.0",                   "--seed",       seed};
}
// Daylight and a clear sky, so that the lamps can be measured.
std::vector<std::string> clear_day(std::vector<std::string> args) {
  for (const char* a : {"--lighting", "day", "--weather", "clear"}) args.emplace_back(a);
  return args;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// When the sample drive reaches each event of a kind, as `navee nav replay` reports it (events_passed).
std::vector<double> times_reaching(const nlohmann::json& timeline, const std::string& kind) {
  std::vector<double> times;
  for (const auto& e : timeline.at("events_passed"))
    if (e.at("kind") == kind) times.push_back(e.at("t").get<double>());
  return times;
}

const runtime::TaskRoi* find_roi(const runtime::CameraFrame& f, const std::string& task) {
  for (const runtime::TaskRoi& r : f.rois)
    if (r.task == task) return &r;
  return nullptr;
}

// The last frame at or before t, no more than `within` seconds before it.
const runtime::CameraFrame* frame_before(const std::vector<runtime::CameraFrame>& frames, double t, double within) {
  const runtime::CameraFrame* best = nullptr;
  for (const runtime::CameraFrame& f : frames)
    if (f.t_s <= t + 1e-9 && f.t_s >= t - within - 1e-9) best = &f;
  return best;
}

TEST(DemoDrive, FramesShowTheLightsAndCrosswalksOfTheMap) {
  test::TempDir dir;
  auto r = run_demo_drive(clear_day(drive_args(dir / "drive", "1")));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("with a traffic light"), std::string::npos) << r.out;  // the summary line

  const std::vector<runtime::CameraFrame> frames = runtime::load_frames_csv(dir / "drive" / "frames.csv");
  ASSERT_GE(frames.size(), 20u);  // 22.4 s of drive, one frame a second
  const std::vector<std::string> truth = lines_of(test::read_text_file(dir / "drive" / "truth.jsonl"));
  ASSERT_EQ(truth.size(), frames.size());

  int with_light = 0, with_pedestrian_box = 0, with_vehicle = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const runtime::CameraFrame& f = frames[i];
    SCOPED_TRACE(f.image.string());
    EXPECT_EQ(f.camera, "front");
    const nlohmann::json line = nlohmann::json::parse(truth[i]);
    EXPECT_DOUBLE_EQ(line.at("t").get<double>(), f.t_s);
    EXPECT_EQ(fs::path(line.at("image").get<std::string>()).filename(), f.image.filename());
    EXPECT_TRUE(line.contains("event"));
    const nlohmann::json& labels = line.at("labels");
    const std::string person = labels.at("pedestrian").get<std::string>();

    const ImageRGB8 image = decode_image_file(f.image);
    ASSERT_EQ(image.width, 640);
    ASSERT_EQ(image.height, 360);
    // The truth's ROIs are the CSV's, in its order, each with a label; every object is asked about by each
    // object task, and is a "yes" for its own category's task only (a cone for none).
    const nlohmann::json& truth_rois = line.at("rois");
    ASSERT_EQ(truth_rois.size(), f.rois.size());
    std::map<std::vector<int>, int> yes_per_box, asked_per_box;
    for (size_t k = 0; k < f.rois.size(); ++k) {
      const nlohmann::json& t = truth_rois[k];
      EXPECT_EQ(t.at("task"), f.rois[k].task);
      const std::vector<int> box = t.at("box").get<std::vector<int>>();
      ASSERT_EQ(box.size(), 4u);
      EXPECT_EQ(box[0], static_cast<int>(f.rois[k].box.x));
      EXPECT_EQ(box[2], static_cast<int>(f.rois[k].box.width));
      if (t.at("task") == "traffic_light_state") continue;
      ++asked_per_box[box];
      const bool yes = t.at("label") == "yes";
      yes_per_box[box] += yes ? 1 : 0;
      if (yes) {
        EXPECT_EQ(labels.at(t.at("task").get<std::string>()), "yes") << t.dump();
      }
      const std::string kind = t.at("kind").get<std::string>();
      const std::string own = kind == "car" || kind == "truck" || kind == "bus" ? "vehicle"
                              : kind == "dog" || kind == "deer" || kind == "cow" ? "animal"
                                                                                 : kind;
      EXPECT_EQ(yes, t.at("task") == own) << t.dump();
    }
    for (const auto& [box, n] : asked_per_box) EXPECT_EQ(n, 4) << "each object task asks about each object";
    EXPECT_EQ(labels.at("waymo_person") == "yes", labels.at("pedestrian") == "yes" || labels.at("cyclist") == "yes");
    EXPECT_EQ(labels.at("waymo_vehicle"), labels.at("vehicle"));
    with_vehicle += labels.at("vehicle") == "yes" ? 1 : 0;
    int lights = 0, people = 0;
    for (const runtime::TaskRoi& roi : f.rois) {
      const BoundingBox& b = roi.box;
      EXPECT_TRUE(b.x >= 0 && b.y >= 0 && b.x + b.width <= 640 && b.y + b.height <= 360) << roi.task;
      if (roi.task != "traffic_light_state") {
        people += roi.task == "pedestrian" ? 1 : 0;
        continue;
      }
      ASSERT_EQ(roi.task, "traffic_light_state");
      ++lights;
      ASSERT_TRUE(labels.contains("traffic_light_state"));
      const std::string state = labels.at("traffic_light_state").get<std::string>();
      const std::vector<std::string> order = {"red", "yellow", "green"};
      ASSERT_NE(std::find(order.begin(), order.end(), state), order.end()) << state;
      const uint8_t* corner = image.at(static_cast<int>(b.x) + 1, static_cast<int>(b.y) + 1);
      EXPECT_LT(std::max({corner[0], corner[1], corner[2]}), 70) << "the housing is dark";
      if (std::min(b.width, b.height) < 16) continue;  // far lights: too few pixels in a lamp's ring to measure
      EXPECT_EQ(test::lamps_show(image, b, state), "");
    }
    EXPECT_LE(lights, 1);
    EXPECT_EQ(labels.contains("traffic_light_state"), lights == 1);
    if (person == "yes") {
      EXPECT_GE(people, 1);
    }
    with_light += lights;
    with_pedestrian_box += people;
  }
  EXPECT_GT(with_light, 0);
  EXPECT_GT(with_pedestrian_box, 0);
  EXPECT_GT(with_vehicle, 0);

  // Where the drive reaches the two signalised stop lines and the crosswalks, by the map.
  r = test::run_navee({"nav", "replay", "--map", sample_map().string(), "--trajectory", sample_drive().string(),
                       "--route", sample_route().string(), "--out", (dir / "replay").string()},
                      test::Stderr::Drop);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json timeline = nlohmann::json::parse(test::read_text_file(dir / "replay" / "timeline.json"));
  const std::vector<double> stop_lines = times_reaching(timeline, "traffic_light");
  ASSERT_EQ(stop_lines.size(), 2u);
  for (const double t : stop_lines) {
    SCOPED_TRACE("stop line reached at t=" + std::to_string(t));
    const runtime::CameraFrame* near = frame_before(frames, t, 1.0);
    ASSERT_NE(near, nullptr);
    const runtime::TaskRoi* light = find_roi(*near, "traffic_light_state");
    ASSERT_NE(light, nullptr) << near->image;
    EXPECT_GE(std::max(light->box.width, light->box.height), 30) << "near: a large housing";
    // Seconds earlier, farther off, the same light looks smaller.
    const runtime::CameraFrame* earlier = frame_before(frames, t - 3.0, 1.0);
    ASSERT_NE(earlier, nullptr);
    const runtime::TaskRoi* far = find_roi(*earlier, "traffic_light_state");
    ASSERT_NE(far, nullptr) << earlier->image;
    EXPECT_LT(far->box.width * far->box.height, light->box.width * light->box.height);
  }
  const std::vector<double> crosswalks = times_reaching(timeline, "crosswalk");
  ASSERT_FALSE(crosswalks.empty());
  for (const double t : crosswalks) {
    const runtime::CameraFrame* near = frame_before(frames, t, 1.0);
    ASSERT_NE(near, nullptr) << t;
    EXPECT_NE(find_roi(*near, "pedestrian"), nullptr) << near->image << ": crosswalk reached at t=" << t;
    const size_t i = static_cast<size_t>(near - frames.data());
    EXPECT_EQ(nlohmann::json::parse(truth[i]).at("labels").at("pedestrian"), "yes") << near->image;
  }
}

TEST(DemoDrive, SameSeedSameBytes) {
  test::TempDir dir;
  for (const char* name : {"a", "b"}) {
    const auto r = run_demo_drive(drive_args(dir / name, "7"));
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  const std::string csv = test::read_text_file(dir / "a" / "frames.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv, test::read_text_file(dir / "b" / "frames.csv"));
  EXPECT_EQ(test::read_text_file(dir / "a" / "truth.jsonl"), test::read_text_file(dir / "b" / "truth.jsonl"));
  int images = 0;
  for (const auto& entry : fs::directory_iterator(dir / "a" / "frames")) {
    const fs::path other = dir / "b" / "frames" / entry.path().filename().string();
    EXPECT_EQ(test::read_text_file(entry.path()), test::read_text_file(other)) << entry.path().filename();
    ++images;
  }
  EXPECT_EQ(images, static_cast<int>(lines_of(csv).size()) - 1);  // one PNG per row under the header
}

TEST(DemoDrive, BadArgumentsAreRefused) {
  test::TempDir dir;
  std::vector<std::string> args = drive_args(dir / "x", "1");
  args[9] = "0";  // --every 0
  auto r = run_demo_drive(args);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("--every"), std::string::npos) << r.out;
  EXPECT_NE(run_demo_drive({"--map", sample_map().string(), "--out", (dir / "y").string()}).exit_code, 0);  // no drive
  args = drive_args(dir / "w", "1");
  args.insert(args.end(), {"--lighting", "noon"});
  r = run_demo_drive(args);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("--lighting 'noon'"), std::string::npos) << r.out;
  // A route that is not in the map: the error names it.
  const fs::path route = dir / "route.json";
  {
    std::ofstream(route) << R"({"lanelets": [999999999]})";
  }
  args = drive_args(dir / "z", "1");
  args[3] = route.string();
  r = run_demo_drive(args);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("999999999"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace navee
