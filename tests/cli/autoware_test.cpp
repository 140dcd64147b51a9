// Autoware without ROS, end to end on the Autoware sample map with the tiny LLaVA fixtures: a drive
// recorded as rosbag2 files (.db3 and .mcap, Autoware's topics and types) replays through `navee drive
// --bag` to the same answers as the same drive from files; and `navee autoware` follows the same drive
// played onto DDS by another process (route published before the node starts: transient-local must
// deliver it), publishes an answer per frame and traffic signals, and its answers equal the bag replay's.

#include "support/dds_loopback.hpp"
#include "support/drive_fixture.hpp"
#include "support/run_command.hpp"
#include <navee/runtime/drive_io.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

namespace navee {
namespace {

const std::filesystem::path kBin = std::filesystem::path(NAVEE_BINARY_DIR) / "bin";

class Autoware : public test::DriveFixture {
 protected:
  void SetUp() override {
    // Frames at the first light, the crosswalks, the junction and the second turn (no ROIs: a bag has none).
    prepare("t,image,camera\n0.5,f.png,front\n6,f.png,front\n9,f.png,front\n21,f.png,front\n");
    if (IsSkipped()) return;
    // Autoware's map folder.
    std::filesystem::create_directories(dir_ / "map");
    std::filesystem::copy_file(sample_map(), dir_ / "map/lanelet2_map.osm");
    test::write_text(dir_ / "map/map_projector_info.yaml", "projector_type: MGRS\nvertical_datum: WGS84\nmgrs_grid: 54SVE\n");
  }

  std::vector<std::string> runtime_args(const std::string& out) const {
    return {"--exit-table", (dir_ / "exits.yaml").string(), "--model", model_, "--mmproj", mmproj_, "--out", out,
            "--tasks", (test::source_dir() / "config/tasks").string(), "--fallbacks", (test::source_dir() / "config/fallbacks.yaml").string(),
            "--threads", "2"};
  }
  std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& more) const {
    a.insert(a.end(), more.begin(), more.end());
    return a;
  }
  test::CommandResult record(const std::string& bag, const std::vector<std::string>& extra = {}) const {
    return test::run_program(kBin / "navee-drive-bag",
                             with({"--route", sample_route().string(), "--trajectory",
                                   sample_drive().string(), "--frames",
                                   (dir_ / "frames.csv").string(), "--out", (dir_ / bag).string()},
                                  extra));
  }
  test::CommandResult drive_bag(const std::string& bag, const std::string& out, const std::vector<std::string>& extra = {}) const {
    return test::run_navee(with(with({"drive", "--map", (dir_ / "map/lanelet2_map.osm").string(), "--projector-info",
                                      (dir_ / "map/map_projector_info.yaml").string(), "--bag", (dir_ / bag).string(),
                                      "--no-baseline"},
                                     runtime_args((dir_ / out).string())),
                                extra));
  }

};

// What must agree between two runs of the same frames: time, context, and per task the exit and the label.
void expect_same_answers(const std::vector<runtime::FrameResult>& a, const std::vector<runtime::FrameResult>& b,
                         const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].t_s, b[i].t_s, 1e-6) << what << " frame " << i;
    EXPECT_EQ(a[i].context, b[i].context) << what << " frame " << i;
    ASSERT_EQ(a[i].tasks.size(), b[i].tasks.size()) << what << " frame " << i;
    for (size_t k = 0; k < a[i].tasks.size(); ++k) {
      EXPECT_EQ(a[i].tasks[k].task, b[i].tasks[k].task) << what << " frame " << i;
      EXPECT_EQ(a[i].tasks[k].exit_layer, b[i].tasks[k].exit_layer) << what << " frame " << i << " " << a[i].tasks[k].task;
      EXPECT_EQ(a[i].tasks[k].label, b[i].tasks[k].label) << what << " frame " << i << " " << a[i].tasks[k].task;
      EXPECT_EQ(a[i].tasks[k].fallback, b[i].tasks[k].fallback) << what << " frame " << i;
    }
  }
}

TEST_F(Autoware, RecordedBagsReplayToTheAnswersOfTheFileDrive) {
  NAVEE_REQUIRE_BINARY();
  const auto files = test::run_navee(with(
      {"drive", "--map", (dir_ / "map/lanelet2_map.osm").string(), "--projector-info", (dir_ / "map/map_projector_info.yaml").string(),
       "--route", sample_route().string(), "--trajectory",
       sample_drive().string(), "--frames", (dir_ / "frames.csv").string(), "--no-baseline"},
      runtime_args((dir_ / "files").string())));
  ASSERT_EQ(files.exit_code, 0) << files.out;
  const auto reference = runtime::load_frames_jsonl(dir_ / "files/frames.jsonl");
  ASSERT_EQ(reference.size(), 4u);
  EXPECT_EQ(reference[0].context, "traffic_light_zone");
  // No ROI reaches navee from a bag (Autoware's ROIs are a separate topic): the light task runs on the whole
  // frame at full depth, flagged; the frame task keeps its exit.
  ASSERT_EQ(reference[0].tasks.size(), 2u);
  EXPECT_EQ(reference[0].tasks[0].task, "traffic_light_state");
  EXPECT_EQ(reference[0].tasks[0].fallback, "no_roi");
  EXPECT_EQ(reference[0].tasks[1].task, "waymo_person");
  EXPECT_EQ(reference[0].tasks[1].exit_layer, 4);

  for (const auto& [bag, extra] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"drive.db3", {}}, {"drive.mcap", {"--compression", "zstd"}}, {"drive-lz4.mcap", {"--compression", "lz4"}}}) {
    const auto rec = record(bag, extra);
    ASSERT_EQ(rec.exit_code, 0) << rec.out;
    const auto r = drive_bag(bag, bag + ".out");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    EXPECT_TRUE(test::contains(r.out, "context switches")) << r.out;
    expect_same_answers(reference, runtime::load_frames_jsonl(dir_ / (bag + ".out") / "frames.jsonl"), bag);
  }
  // JPEG/PNG bytes as sensor_msgs/CompressedImage on <camera>/compressed decode to the same pixels.
  ASSERT_EQ(record("compressed.mcap", {"--compressed"}).exit_code, 0);
  const auto r = drive_bag("compressed.mcap", "compressed.out", {"--compressed"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  expect_same_answers(reference, runtime::load_frames_jsonl(dir_ / "compressed.out/frames.jsonl"), "compressed");
}

TEST_F(Autoware, BagErrorsNameWhatIsMissing) {
  NAVEE_REQUIRE_BINARY();
  ASSERT_EQ(record("drive.mcap").exit_code, 0);
  // The raw camera is recorded; asking for the compressed one names the topic and what the bag has.
  auto r = drive_bag("drive.mcap", "out", {"--compressed"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(test::contains(r.out, "no camera topic /sensing/camera/traffic_light/image_raw/compressed")) << r.out;
  EXPECT_TRUE(test::contains(r.out, "sensor_msgs/msg/Image")) << r.out;
  // A cut-off file: the complete records are read (with a warning), or the error names the file.
  const auto bytes = test::read_text_file(dir_ / "drive.mcap");
  test::write_text(dir_ / "cut.mcap", bytes.substr(0, bytes.size() / 3));
  r = drive_bag("cut.mcap", "cut.out");
  EXPECT_TRUE(test::contains(r.out, "cut.mcap")) << r.out;
  EXPECT_FALSE(test::contains(r.out, "Segmentation")) << r.out;
  // A file that is not a bag.
  test::write_text(dir_ / "junk.db3", "not a bag at all");
  r = drive_bag("junk.db3", "junk.out");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(test::contains(r.out, "junk.db3")) << r.out;
  // --bag replaces the file inputs.
  r = test::run_navee(with({"drive", "--map", (dir_ / "map/lanelet2_map.osm").string(), "--bag", (dir_ / "drive.mcap").string(),
                            "--frames", (dir_ / "frames.csv").string()},
                           runtime_args((dir_ / "x").string())));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(test::contains(r.out, "--bag replaces")) << r.out;
}

TEST_F(Autoware, NodeFollowsThePlayedDriveAndAnswersLikeTheBagReplay) {
  NAVEE_REQUIRE_BINARY();
  if (!std::filesystem::exists(kBin / "navee-ros-play")) GTEST_SKIP() << "built without Cyclone DDS (no navee-ros-play)";
  const int domain = test::use_loopback_domain();
  // With Autoware's map-loaded signal (a LaneletMapBin, latched like the route) in the recording.
  ASSERT_EQ(record("drive.mcap", {"--vector-map"}).exit_code, 0);
  const auto replay = drive_bag("drive.mcap", "replay");
  ASSERT_EQ(replay.exit_code, 0) << replay.out;

  // The player publishes the latched route at once, then waits for the node; each frame waits for its answer.
  auto player = std::async(std::launch::async, [&] {
    return test::run_program(kBin / "navee-ros-play",
                             {(dir_ / "drive.mcap").string(), "--domain", std::to_string(domain), "--lockstep",
                              "--echo-signals", "/perception/traffic_light_recognition/external/traffic_signals",
                              "--wait-s", "120"});
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the route is out before the node exists
  const auto node = test::run_navee(with({"autoware", "--map-dir", (dir_ / "map").string(), "--domain",
                                          std::to_string(domain), "--max-frames", "4"},
                                         runtime_args((dir_ / "live").string())));
  const auto played = player.get();
  ASSERT_EQ(node.exit_code, 0) << node.out;
  ASSERT_EQ(played.exit_code, 0) << played.out << "\n--- node:\n" << node.out;
  EXPECT_TRUE(test::contains(node.out, "route from /planning/mission_planning/route")) << node.out;
  // The map-loaded signal made the node re-read the OSM; navigation went on over it (answers below equal).
  EXPECT_TRUE(test::contains(node.out, "map (re)loaded by Autoware (format 1.1.1, version 1.0.0)")) << node.out;
  EXPECT_TRUE(test::contains(played.out, "4 camera frames")) << played.out;
  // The first frame is at the first light: the node told the arbiter what it saw there.
  EXPECT_TRUE(test::contains(played.out, "traffic_signals t=0.500")) << played.out;
  expect_same_answers(runtime::load_frames_jsonl(dir_ / "replay/frames.jsonl"),
                      runtime::load_frames_jsonl(dir_ / "live/frames.jsonl"), "live vs bag");
}

TEST_F(Autoware, NodeLogsMissingTopicsAndStopsCleanlyOnSigterm) {
  NAVEE_REQUIRE_BINARY();
  if (!std::filesystem::exists(kBin / "navee-ros-play")) GTEST_SKIP() << "built without Cyclone DDS";
  const int domain = test::use_loopback_domain();
  // Nobody publishes: the node says what it waits for; SIGTERM after 4 s ends it with its outputs written.
  const auto r = test::run_program(
      "timeout", with({"--preserve-status", "-s", "TERM", "4", test::navee_binary().string(), "autoware", "--map-dir",
                       (dir_ / "map").string(), "--domain", std::to_string(domain), "--stale-s", "1"},
                      runtime_args((dir_ / "idle").string())));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(test::contains(r.out, "no sample yet on /localization/kinematic_state")) << r.out;
  EXPECT_TRUE(test::contains(r.out, "0 publisher(s) matched")) << r.out;
  EXPECT_TRUE(test::contains(r.out, "no sample yet on /sensing/camera/traffic_light/image_raw")) << r.out;
  EXPECT_TRUE(test::contains(r.out, "stopping: 0 frames answered")) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "idle/report.html")) << r.out;
}

TEST_F(Autoware, NodeRefusesAMapFolderWithoutItsFiles) {
  NAVEE_REQUIRE_BINARY();
  std::filesystem::remove(dir_ / "map/map_projector_info.yaml");
  const auto r = test::run_navee(with({"autoware", "--map-dir", (dir_ / "map").string()}, runtime_args((dir_ / "o").string())));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(test::contains(r.out, "map_projector_info.yaml not found")) << r.out;
}

}  // namespace
}  // namespace navee
