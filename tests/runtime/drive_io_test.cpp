// The files of `navee drive`: the frames CSV in (header variants, ROIs, every error naming file:line and
// column, image paths against the CSV's folder) and frames.jsonl out (exact round trip, strict types).

#include <navee/runtime/drive_io.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <functional>

#include "support/error_text.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace navee::runtime;
using navee::test::error_of;

std::vector<CameraFrame> parse_frames(const std::string& text, const std::filesystem::path& base = "/drive") {
  return parse_frames_csv(text, "frames.csv", base);
}

std::string frames_error(const std::string& text) {
  return error_of([&] { parse_frames(text); });
}

TEST(FramesCsv, TwoColumnsDefaultTheCamera) {
  const auto frames = parse_frames("t,image\n0.0,img/0.png\n0.1,img/1.png\n");
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_DOUBLE_EQ(frames[0].t_s, 0.0);
  EXPECT_DOUBLE_EQ(frames[1].t_s, 0.1);
  EXPECT_EQ(frames[0].camera, "front");
  EXPECT_TRUE(frames[0].rois.empty());
  EXPECT_EQ(frames[0].index, 0);
  EXPECT_EQ(frames[1].index, 1);
}

TEST(FramesCsv, HeaderIsCaseInsensitiveAndCrlfCommentsAndBlankLinesAreSkipped) {
  const auto frames = parse_frames("\xEF\xBB\xBF# a drive\r\nT, Image ,CAMERA\r\n\r\n0.0,a.png,left\r\n# pause\r\n0.5,b.png,\r\n");
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[0].camera, "left");
  EXPECT_EQ(frames[1].camera, "front") << "an empty camera cell means the default";
  EXPECT_EQ(frames[1].image, std::filesystem::path("/drive/b.png"));
  EXPECT_EQ(frames[1].index, 1) << "the index counts data rows, not lines";
}

TEST(FramesCsv, RoisParseIntoBoxes) {
  const auto frames = parse_frames(
      "t,image,camera,rois\n"
      "0,a.png,front,traffic_light_state=412 88 18 44;pedestrian=100 150 30 80\n"
      "1,b.png,front,\n"
      "2,c.png,front, traffic_light_state = -3  2.5\t18 44 ; traffic_light_state=1 2 3 4;\n");
  ASSERT_EQ(frames.size(), 3U);
  ASSERT_EQ(frames[0].rois.size(), 2U);
  EXPECT_EQ(frames[0].rois[0].task, "traffic_light_state");
  EXPECT_DOUBLE_EQ(frames[0].rois[0].box.x, 412);
  EXPECT_DOUBLE_EQ(frames[0].rois[0].box.y, 88);
  EXPECT_DOUBLE_EQ(frames[0].rois[0].box.width, 18);
  EXPECT_DOUBLE_EQ(frames[0].rois[0].box.height, 44);
  EXPECT_EQ(frames[0].rois[1].task, "pedestrian");
  EXPECT_DOUBLE_EQ(frames[0].rois[1].box.height, 80);
  EXPECT_TRUE(frames[1].rois.empty());
  // Spaces and tabs around the parts, a corner off the image (the crop clamps it), one task twice, a
  // trailing ';'.
  ASSERT_EQ(frames[2].rois.size(), 2U);
  EXPECT_EQ(frames[2].rois[0].task, "traffic_light_state");
  EXPECT_DOUBLE_EQ(frames[2].rois[0].box.x, -3);
  EXPECT_DOUBLE_EQ(frames[2].rois[0].box.y, 2.5);
  EXPECT_EQ(frames[2].rois[1].task, "traffic_light_state");
  EXPECT_DOUBLE_EQ(frames[2].rois[1].box.width, 3);
}

TEST(FramesCsv, ImagePathsResolveAgainstTheBaseDir) {
  const auto frames = parse_frames("t,image\n0,img/a.png\n1,/abs/b.png\n2,../c.jpg\n", "/data/drive1");
  EXPECT_EQ(frames[0].image, std::filesystem::path("/data/drive1/img/a.png"));
  EXPECT_EQ(frames[1].image, std::filesystem::path("/abs/b.png"));
  EXPECT_EQ(frames[2].image, std::filesystem::path("/data/drive1/../c.jpg"));
  // Without a base the path stays relative (to the working directory).
  EXPECT_EQ(parse_frames("t,image\n0,img/a.png\n", "")[0].image, std::filesystem::path("img/a.png"));
}

TEST(FramesCsv, LoadResolvesAgainstTheCsvFolder) {
  navee::test::TempDir dir;
  std::filesystem::create_directories(dir / "drive");
  std::ofstream(dir / "drive" / "frames.csv") << "t,image,camera\n0,cam/0.png,front\n";
  const auto frames = load_frames_csv(dir / "drive" / "frames.csv");
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].image, dir.path() / "drive" / "cam/0.png");
  const std::string missing = error_of([&] { load_frames_csv(dir / "nope.csv"); });
  EXPECT_NE(missing.find("nope.csv: cannot open"), std::string::npos) << missing;
}

TEST(FramesCsv, HeaderErrors) {
  std::string e = frames_error("# c\nt,x,y,yaw\n0,1,2,3\n");
  EXPECT_NE(e.find("frames.csv:2: expected the header row 't,image'"), std::string::npos) << e;
  EXPECT_NE(e.find("got 't,x,y,yaw'"), std::string::npos) << e;
  e = frames_error("image,t\n");
  EXPECT_NE(e.find("frames.csv:1: expected the header row"), std::string::npos) << e;
  e = frames_error("t,image,camera,rois,extra\n");
  EXPECT_NE(e.find("frames.csv:1: expected the header row"), std::string::npos) << e;
  e = frames_error("");
  EXPECT_NE(e.find("frames.csv: empty frames CSV"), std::string::npos) << e;
  e = frames_error("# only a comment\n\n");
  EXPECT_NE(e.find("frames.csv: empty frames CSV"), std::string::npos) << e;
  e = frames_error("t,image\n");
  EXPECT_NE(e.find("frames.csv: the frames CSV has a header but no frames"), std::string::npos) << e;
}

TEST(FramesCsv, RowErrorsNameLineAndColumn) {
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {"t,image\n0,a.png\n1,b.png,front\n", "frames.csv:3: expected 2 comma-separated values (t,image), got 3"},
      {"t,image,camera,rois\n0,a.png,front\n", "frames.csv:2: expected 4 comma-separated values (t,image,camera,rois), got 3"},
      {"t,image\nsoon,a.png\n", "frames.csv:2: column 't': expected a finite number, got 'soon'"},
      {"t,image\n0,a.png\n\ninf,b.png\n", "frames.csv:4: column 't': expected a finite number, got 'inf'"},
      {"t,image\nnan,a.png\n", "frames.csv:2: column 't': expected a finite number, got 'nan'"},
      {"t,image\n,a.png\n", "frames.csv:2: column 't': expected a finite number, got ''"},
      {"t,image\n1.5x,a.png\n", "frames.csv:2: column 't': expected a finite number, got '1.5x'"},
      {"t,image\n1,a.png\n0.5,b.png\n", "frames.csv:3: column 't': t=0.5 is before the previous row's t=1"},
      {"t,image\n0, \n", "frames.csv:2: column 'image': expected an image path, got ''"},
      {"t,image,camera,rois\n0,a.png,front,traffic_light_state 1 2 3 4\n",
       "frames.csv:2: column 'rois': entry 1 'traffic_light_state 1 2 3 4': expected TASK=X Y W H, got no '='"},
      {"t,image,camera,rois\n0,a.png,front,p=1 2 3 4; =1 2 3 4\n",
       "frames.csv:2: column 'rois': entry 2 '=1 2 3 4': expected a task id before '='"},
      {"t,image,camera,rois\n0,a.png,front,p=1 2 3\n",
       "frames.csv:2: column 'rois': entry 1 (p): expected 4 numbers X Y W H after '=', got 3 in 'p=1 2 3'"},
      {"t,image,camera,rois\n0,a.png,front,p=1 2 3 4 5\n", "entry 1 (p): expected 4 numbers X Y W H after '=', got 5"},
      {"t,image,camera,rois\n0,a.png,front,p=1 two 3 4\n",
       "frames.csv:2: column 'rois': entry 1 (p): Y: expected a finite number, got 'two'"},
      {"t,image,camera,rois\n0,a.png,front,p=1 2 3 inf\n",
       "frames.csv:2: column 'rois': entry 1 (p): H: expected a finite number, got 'inf'"},
      {"t,image,camera,rois\n0,a.png,front,p=1 2 0 4\n",
       "frames.csv:2: column 'rois': entry 1 (p): expected width and height > 0 pixels, got 0 x 4"},
      {"t,image,camera,rois\n0,a.png,front,p=1 2 3 4;q=1 2 3 -4\n",
       "frames.csv:2: column 'rois': entry 2 (q): expected width and height > 0 pixels, got 3 x -4"},
  };
  for (const Case& c : cases) {
    const std::string e = frames_error(c.text);
    EXPECT_NE(e.find(c.expected), std::string::npos) << "input:\n" << c.text << "\nerror: " << e;
  }
}

// Every field set to something other than its default, so that a key lost on either side shows.
FrameResult full_frame() {
  FrameResult f;
  f.t_s = 12.2;
  f.index = 61;
  f.image = "/drive/cam/0061.png";
  f.camera = "front";
  f.context = "traffic_light_zone";
  f.next_context = "crosswalk";
  f.next_distance_m = 17.25;
  f.pose_age_s = 0.1 + 0.2;  // 0.30000000000000004: not a short decimal
  f.arc_position_m = 33.123456789;
  f.x = 3780.032;
  f.y = 73711.72;
  TaskResult light;
  light.task = "traffic_light_state";
  light.planned_exit = 3;
  light.exit_layer = 5;
  light.label = "red";
  light.probs = {{"red", 0.7123456789012345}, {"green", 1.0 / 3.0}, {"yellow", 1e-17}};
  light.confidence = 0.7123456789012345;
  light.fallback = "stale_pose+low_confidence";
  light.fallback_reason = "pose 0.4 s old > 0.3 s; p=0.61 < tau=0.7 at 3";
  light.roi = navee::BoundingBox{412.5, 88, 18, 44};
  light.escalation_path = {3, 5};
  light.ms = 4.125;
  light.escalation_ms = 1.5;
  TaskResult ped;
  ped.task = "pedestrian";
  ped.planned_exit = 4;
  ped.exit_layer = 4;
  ped.label = "no";
  ped.probs = {{"yes", 0.1}, {"no", 0.9}};
  ped.confidence = 0.9;
  ped.ms = 2.0;
  f.tasks = {light, ped};
  f.latency = StageLatency{1.25, 0.5, 8.75, 3.125, 6.125, 20.5};
  f.deepest_exit = 5;
  f.late = true;
  f.dropped = false;
  f.drop_reason = "replaced by frame 62";
  f.queue_wait_ms = 0.75;
  f.prefetched_for_next = true;
  f.full_depth_total_ms = 55.5;
  f.full_depth_labels = {{"traffic_light_state", "red"}, {"pedestrian", "no"}, {"pedestrian#1", "yes"}};
  return f;
}

void expect_same(const FrameResult& a, const FrameResult& b) {
  EXPECT_EQ(a.t_s, b.t_s);
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.image, b.image);
  EXPECT_EQ(a.camera, b.camera);
  EXPECT_EQ(a.context, b.context);
  EXPECT_EQ(a.next_context, b.next_context);
  EXPECT_EQ(a.next_distance_m, b.next_distance_m);
  EXPECT_EQ(a.pose_age_s, b.pose_age_s);
  EXPECT_EQ(a.arc_position_m, b.arc_position_m);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  ASSERT_EQ(a.tasks.size(), b.tasks.size());
  for (size_t i = 0; i < a.tasks.size(); ++i) {
    const TaskResult& s = a.tasks[i];
    const TaskResult& t = b.tasks[i];
    EXPECT_EQ(s.task, t.task);
    EXPECT_EQ(s.planned_exit, t.planned_exit);
    EXPECT_EQ(s.exit_layer, t.exit_layer);
    EXPECT_EQ(s.label, t.label);
    EXPECT_EQ(s.probs, t.probs) << "probabilities must round-trip bit for bit";
    EXPECT_EQ(s.confidence, t.confidence);
    EXPECT_EQ(s.fallback, t.fallback);
    EXPECT_EQ(s.fallback_reason, t.fallback_reason);
    ASSERT_EQ(s.roi.has_value(), t.roi.has_value());
    if (s.roi) {
      EXPECT_EQ(s.roi->x, t.roi->x);
      EXPECT_EQ(s.roi->y, t.roi->y);
      EXPECT_EQ(s.roi->width, t.roi->width);
      EXPECT_EQ(s.roi->height, t.roi->height);
    }
    EXPECT_EQ(s.escalation_path, t.escalation_path);
    EXPECT_EQ(s.ms, t.ms);
    EXPECT_EQ(s.escalation_ms, t.escalation_ms);
  }
  EXPECT_EQ(a.latency.decode_ms, b.latency.decode_ms);
  EXPECT_EQ(a.latency.preprocess_ms, b.latency.preprocess_ms);
  EXPECT_EQ(a.latency.vision_ms, b.latency.vision_ms);
  EXPECT_EQ(a.latency.prefill_ms, b.latency.prefill_ms);
  EXPECT_EQ(a.latency.tasks_ms, b.latency.tasks_ms);
  EXPECT_EQ(a.latency.total_ms, b.latency.total_ms);
  EXPECT_EQ(a.deepest_exit, b.deepest_exit);
  EXPECT_EQ(a.late, b.late);
  EXPECT_EQ(a.dropped, b.dropped);
  EXPECT_EQ(a.drop_reason, b.drop_reason);
  EXPECT_EQ(a.queue_wait_ms, b.queue_wait_ms);
  EXPECT_EQ(a.prefetched_for_next, b.prefetched_for_next);
  EXPECT_EQ(a.full_depth_total_ms, b.full_depth_total_ms);
  EXPECT_EQ(a.full_depth_labels, b.full_depth_labels);
}

TEST(FrameResultJson, RoundTripKeepsEveryField) {
  const FrameResult f = full_frame();
  const std::string line = frame_result_json(f);
  EXPECT_EQ(line.find('\n'), std::string::npos) << "one frame, one line";
  expect_same(frame_result_from_json(line, "frames.jsonl:1"), f);
  // Defaults (nothing optional set, no tasks) round-trip too.
  expect_same(frame_result_from_json(frame_result_json(FrameResult{}), "x"), FrameResult{});
}

TEST(FrameResultJson, KeysInOrderNullsForAbsentAndMillisecondsRounded) {
  FrameResult f = full_frame();
  f.next_context.reset();
  f.next_distance_m.reset();
  f.pose_age_s.reset();
  f.arc_position_m.reset();
  f.x.reset();
  f.y.reset();
  f.full_depth_total_ms.reset();
  f.tasks[0].roi.reset();
  f.latency.total_ms = 20.123456;
  f.tasks[1].ms = 1.0 / 3.0;
  const auto j = nlohmann::ordered_json::parse(frame_result_json(f));
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  const std::vector<std::string> documented{
      "t", "index", "image", "camera", "context", "next_context", "next_distance_m", "pose_age_s", "arc_position_m",
      "x", "y", "tasks", "latency_ms", "deepest_exit", "late", "dropped", "drop_reason", "queue_wait_ms",
      "prefetched_for_next", "full_depth_total_ms", "full_depth_labels"};
  EXPECT_EQ(keys, documented);
  for (const char* k : {"next_context", "next_distance_m", "pose_age_s", "arc_position_m", "x", "y", "full_depth_total_ms"}) {
    EXPECT_TRUE(j[k].is_null()) << k;
  }
  EXPECT_TRUE(j["tasks"][0]["roi"].is_null());
  EXPECT_EQ(j["tasks"][0]["escalation_path"], nlohmann::ordered_json::array({3, 5}));
  EXPECT_TRUE(j["tasks"][1]["escalation_path"].is_array());
  EXPECT_EQ(j["tasks"][1]["roi"].is_null(), true);
  EXPECT_EQ(j["latency_ms"]["total"].get<double>(), 20.123);
  EXPECT_EQ(j["tasks"][1]["ms"].get<double>(), 0.333);
  EXPECT_EQ(j["pose_age_s"].is_null(), true);
  EXPECT_EQ(j["tasks"][0]["probs"]["green"].get<double>(), 1.0 / 3.0) << "probabilities are not rounded";
  // Read back: absent stays absent.
  const FrameResult back = frame_result_from_json(j.dump(), "x");
  EXPECT_FALSE(back.next_context.has_value());
  EXPECT_FALSE(back.x.has_value());
  EXPECT_FALSE(back.tasks[0].roi.has_value());
  EXPECT_FALSE(back.full_depth_total_ms.has_value());
}

TEST(FrameResultJson, WrongTypesNameTheSourceAndKey) {
  const auto good = nlohmann::json::parse(frame_result_json(full_frame()));
  struct Case {
    std::function<void(nlohmann::json&)> change;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](auto& j) { j["t"] = "noon"; }, "src:7: key 't': expected a number, got \"noon\""},
      {[](auto& j) { j["index"] = 1.5; }, "src:7: key 'index': expected an integer, got 1.5"},
      {[](auto& j) { j["image"] = 3; }, "src:7: key 'image': expected a string, got 3"},
      {[](auto& j) { j["next_context"] = 5; }, "src:7: key 'next_context': expected a string or null, got 5"},
      {[](auto& j) { j["x"] = "east"; }, "src:7: key 'x': expected a number or null, got \"east\""},
      {[](auto& j) { j["tasks"] = nlohmann::json::object(); }, "src:7: key 'tasks': expected an array"},
      {[](auto& j) { j["tasks"][1] = 4; }, "src:7: key 'tasks[1]': expected an object (one task result), got 4"},
      {[](auto& j) { j["tasks"][0]["exit_layer"] = "5"; }, "src:7: key 'tasks[0].exit_layer': expected a layer (an integer >= 0), got \"5\""},
      {[](auto& j) { j["tasks"][0]["planned_exit"] = -1; }, "src:7: key 'tasks[0].planned_exit': expected a layer"},
      {[](auto& j) { j["tasks"][1]["probs"]["yes"] = "high"; }, "src:7: key 'tasks[1].probs.yes': expected a number, got \"high\""},
      {[](auto& j) { j["tasks"][1]["probs"] = nlohmann::json::array(); }, "src:7: key 'tasks[1].probs': expected an object"},
      {[](auto& j) { j["tasks"][0]["roi"] = {1, 2, 3}; }, "src:7: key 'tasks[0].roi': expected [x, y, width, height] or null"},
      {[](auto& j) { j["tasks"][0]["roi"] = {1, 2, "3", 4}; }, "src:7: key 'tasks[0].roi': expected [x, y, width, height] (numbers)"},
      {[](auto& j) { j["tasks"][0]["escalation_path"] = {3, "5"}; }, "src:7: key 'tasks[0].escalation_path[1]': expected a layer"},
      {[](auto& j) { j["tasks"][0]["fallback"] = nullptr; }, "src:7: key 'tasks[0].fallback': expected a string, got null"},
      {[](auto& j) { j["tasks"][0].erase("label"); }, "src:7: key 'tasks[0].label' is missing"},
      {[](auto& j) { j["latency_ms"]["total"] = nullptr; }, "src:7: key 'latency_ms.total': expected a number, got null"},
      {[](auto& j) { j["latency_ms"] = 20; }, "src:7: key 'latency_ms': expected an object, got 20"},
      {[](auto& j) { j["late"] = 1; }, "src:7: key 'late': expected true or false, got 1"},
      {[](auto& j) { j["full_depth_total_ms"] = "55"; }, "src:7: key 'full_depth_total_ms': expected a number or null"},
      {[](auto& j) { j["full_depth_labels"]["pedestrian"] = 1; }, "src:7: key 'full_depth_labels.pedestrian': expected a string, got 1"},
      {[](auto& j) { j.erase("context"); }, "src:7: key 'context' is missing"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    c.change(j);
    const std::string e = error_of([&] { frame_result_from_json(j.dump(), "src:7"); });
    EXPECT_NE(e.find(c.expected), std::string::npos) << j.dump() << "\nerror: " << e;
  }
  EXPECT_NE(error_of([] { frame_result_from_json("[1, 2]", "src:7"); }).find("src:7: expected a JSON object (one frame), got array"),
            std::string::npos);
  const std::string e = error_of([] { frame_result_from_json("{\"t\": ", "src:7"); });
  EXPECT_NE(e.find("src:7: invalid JSON at byte"), std::string::npos) << e;
  // A key of another version is ignored, not an error.
  nlohmann::json extra = good;
  extra["gpu_temperature_c"] = 61;
  EXPECT_EQ(error_of([&] { frame_result_from_json(extra.dump(), "src:7"); }), "");
}

TEST(FrameResultJson, LoadJsonlNamesTheLine) {
  navee::test::TempDir dir;
  FrameResult a = full_frame();
  FrameResult b = full_frame();
  b.index = 62;
  b.t_s = 12.4;
  b.tasks.clear();
  b.dropped = true;
  {
    std::ofstream out(dir / "frames.jsonl", std::ios::binary);
    out << frame_result_json(a) << "\r\n\n" << frame_result_json(b) << "\n";
  }
  const auto frames = load_frames_jsonl(dir / "frames.jsonl");
  ASSERT_EQ(frames.size(), 2U);
  expect_same(frames[0], a);
  expect_same(frames[1], b);

  {
    std::ofstream out(dir / "bad.jsonl", std::ios::binary);
    out << frame_result_json(a) << "\n\n" << R"({"t": "late"})" << "\n";
  }
  const std::string e = error_of([&] { load_frames_jsonl(dir / "bad.jsonl"); });
  EXPECT_NE(e.find((dir / "bad.jsonl").string() + ":3: key 't': expected a number"), std::string::npos) << e;
  std::ofstream(dir / "empty.jsonl") << "\n";
  const std::string empty = error_of([&] { load_frames_jsonl(dir / "empty.jsonl"); });
  EXPECT_NE(empty.find("empty.jsonl: no frames"), std::string::npos) << empty;
  const std::string missing = error_of([&] { load_frames_jsonl(dir / "nope.jsonl"); });
  EXPECT_NE(missing.find("nope.jsonl: cannot open"), std::string::npos) << missing;
}

}  // namespace
