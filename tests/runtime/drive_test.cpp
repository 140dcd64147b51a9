// Scripted drives on the Autoware sample map (data/ ships with the repository) with the tiny LLaVA
// fixtures: the context sequence follows the map, the exit layer of every task equals the exit table's,
// each fallback fires when it should and only then, the realtime queue never grows, and the output is
// reproducible across runs and thread counts.

#include "support/profiling_fixture.hpp"
#include "support/source_tree.hpp"

#include <navee/ee/model_identity.hpp>
#include <navee/nav/osm_loader.hpp>
#include <navee/nav/route_io.hpp>
#include <navee/runtime/drive.hpp>

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <set>

namespace navee::runtime {
namespace {


constexpr const char* kTasksYaml = R"(tasks:
  - id: traffic_light_state
    question: "What colour is the traffic light? Answer with one word: red, yellow, green or off."
    labels:
      - {name: red, answers: [Red]}
      - {name: yellow, answers: [Yellow]}
      - {name: green, answers: [Green]}
      - {name: "off", answers: ["Off"]}
    crop: {mode: box, margin: 0.5, min_size: 64}
  - id: pedestrian
    question: "Is this a pedestrian? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes"]}
      - {name: "no", answers: ["No"]}
    crop: {mode: box, margin: 0.25, min_size: 64}
  - id: person_in_view
    question: "Is there a person in the image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes"]}
      - {name: "no", answers: ["No"]}
)";

// Exits per task, and the contexts map (open_road is left out on purpose: the missing-context fallback).
const std::map<std::string, int> kExits = {{"traffic_light_state", 2}, {"pedestrian", 3}, {"person_in_view", 5}};
const std::map<std::string, std::vector<std::string>> kContexts = {
    {"traffic_light_zone", {"traffic_light_state", "person_in_view"}},
    {"crosswalk", {"pedestrian", "person_in_view"}},
    {"intersection", {"person_in_view"}}};

class Drive : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* f : {test::kTextModel, test::kMmproj15, "fixtures/images/tile336.png"})
      if (!std::filesystem::exists(test::shared_path(f)))
        GTEST_SKIP() << "shared data not found: " << test::shared_path(f) << " (clone ../shared beside the project)";
    map_ = std::make_unique<nav::LaneletMap>(nav::load_file(test::source_dir() / "data/maps/autoware_sample_map.osm"));
    input_.route = nav::load_route_json(test::source_dir() / "data/nav/autoware_sample_route.json").lanelets;
    input_.poses = nav::load_trajectory_csv(test::source_dir() / "data/nav/autoware_sample_drive.csv");
    test::write_text(dir_ / "tasks.yaml", kTasksYaml);
    tasks_ = load_tasks(dir_ / "tasks.yaml");
    model_ = LlamaModel::load(test::shared_path(test::kTextModel));
    clip_ = ClipVisionModel::load(test::shared_path(test::kMmproj15));
    table_.model = identify_model_files(test::shared_path(test::kTextModel), *model_, test::shared_path(test::kMmproj15));
    for (const auto& [task, exit] : kExits) table_.tasks.push_back({task, exit, "paper"});
    table_.contexts = kContexts;
    fallbacks_.default_tasks = {"person_in_view"};
    input_.frames = frames(0.0, 22.0, 1.0);
  }

  // A frame every `step` s over the fixture image, with a light and a pedestrian ROI.
  std::vector<CameraFrame> frames(double from, double to, double step) const {
    std::vector<CameraFrame> out;
    for (double t = from; t <= to + 1e-9; t += step) {
      CameraFrame f;
      f.t_s = t;
      f.index = static_cast<int64_t>(out.size());
      f.image = test::shared_path("fixtures/images/tile336.png");
      f.rois = {{"traffic_light_state", {150, 40, 20, 50}}, {"pedestrian", {60, 150, 40, 100}}};
      out.push_back(std::move(f));
    }
    return out;
  }

  struct Rig {
    std::unique_ptr<NavigationTracker> nav;
    std::unique_ptr<NavEeRuntime> rt;
  };
  Rig rig(const FallbackConfig& fb, int threads = 2) const {
    Rig r;
    r.nav = std::make_unique<NavigationTracker>(*map_, nav::default_scene_context_rules());
    MultiTaskOptions mo;
    mo.n_threads = threads;
    mo.confidence_tau = fb.confidence_tau;
    auto runner = std::make_unique<MultiTaskRunner>(model_, clip_, tasks_, mo);
    std::vector<std::string> known;
    for (const auto& t : tasks_) known.push_back(t.id);
    r.rt = std::make_unique<NavEeRuntime>(std::move(runner), ExitPlanner(table_, fb, model_->n_layer(), known), *r.nav);
    return r;
  }
  DriveOutput drive(const FallbackConfig& fb, const DriveInput& in, DriveOptions o = {}, int threads = 2) const {
    o.full_depth_baseline = false;
    Rig r = rig(fb, threads);
    return replay_drive(*r.rt, in, o);
  }

  // The context nav replay gives at time t: that of the last pose at or before it.
  std::string replay_context_at(const nav::ReplayResult& replay, double t) const {
    std::string c = "open_road";
    for (const auto& s : replay.samples)
      if (s.pose.t_s <= t + 1e-9) c = s.context;
    return c;
  }

  test::TempDir dir_;
  std::unique_ptr<nav::LaneletMap> map_;
  DriveInput input_;
  std::vector<TaskDefinition> tasks_;
  std::shared_ptr<const LlamaModel> model_;
  std::shared_ptr<const ClipVisionModel> clip_;
  ExitTable table_;
  FallbackConfig fallbacks_;
};

TEST_F(Drive, ContextsFollowTheMapAndExitsFollowTheTable) {
  const DriveOutput out = drive(fallbacks_, input_);
  const nav::RouteLookahead la(*map_, input_.route);
  const nav::ReplayResult replay = nav::replay_trajectory(la, input_.poses, nav::default_scene_context_rules());
  ASSERT_EQ(out.frames.size(), input_.frames.size());
  std::vector<std::string> sequence;
  for (const FrameResult& f : out.frames) {
    EXPECT_FALSE(f.dropped);
    EXPECT_EQ(f.context, replay_context_at(replay, f.t_s)) << "t=" << f.t_s;
    if (sequence.empty() || sequence.back() != f.context) sequence.push_back(f.context);
    const auto in_table = kContexts.find(f.context);
    if (in_table == kContexts.end()) {
      // Not in the table: the default task at full depth, flagged, with the context named.
      ASSERT_EQ(f.tasks.size(), 1U) << f.context;
      EXPECT_EQ(f.tasks[0].task, "person_in_view");
      EXPECT_EQ(f.tasks[0].exit_layer, 8);
      EXPECT_EQ(f.tasks[0].fallback, "missing_context");
      EXPECT_NE(f.tasks[0].fallback_reason.find("'" + f.context + "'"), std::string::npos);
      continue;
    }
    std::vector<std::string> ran;
    for (const TaskResult& t : f.tasks) {
      ran.push_back(t.task);
      EXPECT_EQ(t.exit_layer, kExits.at(t.task)) << "t=" << f.t_s << " " << t.task;
      EXPECT_EQ(t.planned_exit, kExits.at(t.task));
      EXPECT_EQ(t.fallback, "") << "t=" << f.t_s << " " << t.task << ": " << t.fallback_reason;
      ASSERT_TRUE(t.roi.has_value() || t.task == "person_in_view");
    }
    EXPECT_EQ(ran, in_table->second) << "t=" << f.t_s;
    int deepest = 0;
    for (const auto& id : in_table->second) deepest = std::max(deepest, kExits.at(id));
    EXPECT_EQ(f.deepest_exit, deepest);
  }
  // The sample drive: the first light, the crosswalks, the junction, the second light, then open road.
  EXPECT_GE(sequence.size(), 4U);
  EXPECT_EQ(sequence.front(), "traffic_light_zone");
  EXPECT_NE(std::find(sequence.begin(), sequence.end(), "crosswalk"), sequence.end());
  EXPECT_EQ(std::count(sequence.begin(), sequence.end(), "traffic_light_zone"), 2);
}

TEST_F(Drive, StalePoseFiresOnlyWhereThePosesStop) {
  DriveInput in = input_;
  std::erase_if(in.poses, [](const nav::TrajectoryPoint& p) { return p.t_s > 8.05 && p.t_s < 10.95; });
  const DriveOutput out = drive(fallbacks_, in);
  std::set<double> stale;
  for (const FrameResult& f : out.frames)
    for (const TaskResult& t : f.tasks) {
      const bool is_stale = t.fallback.find("stale_pose") != std::string::npos;
      if (is_stale) {
        stale.insert(f.t_s);
        EXPECT_EQ(t.exit_layer, 8) << "t=" << f.t_s;
        EXPECT_NE(t.fallback_reason.find("s old (limit 0.50 s)"), std::string::npos) << t.fallback_reason;
      }
    }
  // Frames at 9 and 10 s see the pose of 8.0 s (1 and 2 s old); 11 s has its pose again.
  EXPECT_EQ(stale, (std::set<double>{9.0, 10.0}));
}

TEST_F(Drive, NoRoiRunsTheWholeFrameAtFullDepthOrSkips) {
  DriveInput in = input_;
  for (auto& f : in.frames) f.rois.clear();
  const DriveOutput out = drive(fallbacks_, in);
  bool saw = false;
  for (const FrameResult& f : out.frames)
    for (const TaskResult& t : f.tasks) {
      if (t.task == "person_in_view") {
        EXPECT_EQ(t.fallback.find("no_roi"), std::string::npos);  // a frame task needs no ROI
        continue;
      }
      saw = true;
      EXPECT_EQ(t.fallback, "no_roi") << t.task;
      EXPECT_EQ(t.exit_layer, 8);
      EXPECT_FALSE(t.roi.has_value());
    }
  EXPECT_TRUE(saw);
  FallbackConfig skip = fallbacks_;
  skip.no_roi_skip = true;
  in.frames.resize(3);
  for (const FrameResult& f : drive(skip, in).frames)
    for (const TaskResult& t : f.tasks)
      if (t.task != "person_in_view") {
        EXPECT_EQ(t.exit_layer, 0);
        EXPECT_EQ(t.label, "");
        EXPECT_NE(t.fallback_reason.find("skipped"), std::string::npos);
      }
}

TEST_F(Drive, ReproducibleAcrossRunsAndThreadCounts) {
  DriveInput in = input_;
  in.frames.resize(8);
  const auto essence = [](const DriveOutput& o) {
    std::vector<std::string> v;
    for (const FrameResult& f : o.frames) {
      std::string s = fmt::format("{} {} {}", f.t_s, f.context, f.deepest_exit);
      for (const TaskResult& t : f.tasks) {
        s += fmt::format(" | {}@{} {} {}", t.task, t.exit_layer, t.label, t.fallback);
        for (const auto& [label, p] : t.probs) s += fmt::format(" {}={}", label, p);  // shortest round trip
      }
      v.push_back(s);
    }
    return v;
  };
  const auto a = essence(drive(fallbacks_, in, {}, 1));
  const auto b = essence(drive(fallbacks_, in, {}, 2));
  const auto c = essence(drive(fallbacks_, in, {}, 2));
  EXPECT_EQ(a, b);
  EXPECT_EQ(b, c);
}

TEST_F(Drive, DeadlineMarksLateFrames) {
  DriveInput in = input_;
  in.frames.resize(3);
  DriveOptions tight;
  tight.deadline_ms = 0.001;
  for (const FrameResult& f : drive(fallbacks_, in, tight).frames) EXPECT_TRUE(f.late);
  DriveOptions loose;
  loose.deadline_ms = 1e9;
  for (const FrameResult& f : drive(fallbacks_, in, loose).frames) EXPECT_FALSE(f.late);
}

TEST_F(Drive, RealtimeQueueNeverGrowsAndTheNewestFrameWins) {
  // 60 frames in 1.2 s, each taking far longer than 20 ms: most must be dropped, none may pile up.
  DriveInput in = input_;
  in.frames = frames(2.0, 3.18, 0.02);
  DriveOptions o;
  o.realtime = true;
  const DriveOutput out = drive(fallbacks_, in, o);
  ASSERT_EQ(out.frames.size(), in.frames.size());
  EXPECT_LE(out.max_queue, 1U);
  size_t dropped = 0;
  for (size_t i = 0; i < out.frames.size(); ++i) {
    EXPECT_EQ(out.frames[i].index, static_cast<int64_t>(i));  // every frame once, processed or dropped
    if (out.frames[i].dropped) {
      ++dropped;
      EXPECT_TRUE(out.frames[i].tasks.empty());
      EXPECT_NE(out.frames[i].drop_reason.find("newer frame"), std::string::npos);
    }
  }
  EXPECT_GT(dropped, 0U);
  EXPECT_LT(dropped, out.frames.size());
  EXPECT_FALSE(out.frames.back().dropped) << "the newest frame is never displaced";
}

TEST_F(Drive, BaselineMeasuresFullDepthOnTheSameFrames) {
  DriveInput in = input_;
  in.frames.resize(4);
  Rig r = rig(fallbacks_);
  DriveOptions o;
  o.full_depth_baseline = true;
  const DriveOutput out = replay_drive(*r.rt, in, o);
  for (const FrameResult& f : out.frames) {
    ASSERT_TRUE(f.full_depth_total_ms.has_value());
    EXPECT_GT(*f.full_depth_total_ms, 0.0);
    EXPECT_EQ(f.full_depth_labels.size(), f.tasks.size());
    for (const TaskResult& t : f.tasks) EXPECT_TRUE(f.full_depth_labels.contains(t.task));
  }
}

TEST_F(Drive, AnUnreadableFrameIsDroppedWithItsReasonAndTheDriveGoesOn) {
  DriveInput in = input_;
  in.frames.resize(3);
  test::write_text(dir_ / "broken.png", "not a png at all");
  in.frames[1].image = dir_ / "broken.png";
  const DriveOutput out = drive(fallbacks_, in);
  ASSERT_EQ(out.frames.size(), 3U);
  EXPECT_FALSE(out.frames[0].dropped);
  EXPECT_TRUE(out.frames[1].dropped);
  EXPECT_NE(out.frames[1].drop_reason.find("broken.png"), std::string::npos) << out.frames[1].drop_reason;
  EXPECT_TRUE(out.frames[1].tasks.empty());
  EXPECT_FALSE(out.frames[2].dropped);
  EXPECT_FALSE(out.frames[2].tasks.empty());
}

}  // namespace
}  // namespace navee::runtime
