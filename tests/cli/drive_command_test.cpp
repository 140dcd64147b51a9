// `navee drive` end to end on the Autoware sample map, with the tiny LLaVA fixtures and a handful of
// frames: its flags, frames.jsonl (every frame, in time order, with the keys the project's checks use),
// report.html, the terminal summary, and the refusal of an exit table made for other files.

#include "support/drive_fixture.hpp"
#include "support/run_command.hpp"

#include <navee/ee/exit_table.hpp>
#include <navee/ee/model_identity.hpp>
#include <navee/runtime/drive_io.hpp>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>

namespace navee {
namespace {


class DriveCommand : public test::DriveFixture {
 protected:
  // Frames at 0, 6, 9 and 21 s: the first light, the crosswalks, the junction, the second turn.
  void SetUp() override {
    prepare("t,image,camera,rois\n0,f.png,front,traffic_light_state=150 40 20 50\n6,f.png,front,\n"
            "9,f.png,front,\n21,f.png,front,\n");
  }
  std::vector<std::string> args(const std::string& table) const {
    return {"drive", "--map", (test::source_dir() / "data/maps/autoware_sample_map.osm").string(), "--route",
            (test::source_dir() / "data/nav/autoware_sample_route.json").string(), "--trajectory",
            (test::source_dir() / "data/nav/autoware_sample_drive.csv").string(), "--frames", (dir_ / "frames.csv").string(),
            "--exit-table", table, "--model", model_, "--mmproj", mmproj_, "--out", (dir_ / "out").string(),
            "--tasks", (test::source_dir() / "config/tasks").string(), "--fallbacks", (test::source_dir() / "config/fallbacks.yaml").string(),
            "--threads", "2"};
  }
};

TEST_F(DriveCommand, WritesFramesReportAndSummary) {
  const auto r = test::run_navee(args((dir_ / "exits.yaml").string()));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("context switches"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("traffic_light_zone"), std::string::npos);
  EXPECT_NE(r.out.find("traffic_light_state@2 waymo_person@4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("saving"), std::string::npos);
  EXPECT_NE(r.out.find("missing_context"), std::string::npos) << "the intersection is not in the table";

  std::ifstream in(dir_ / "out" / "frames.jsonl");
  std::string line;
  std::vector<nlohmann::json> frames;
  while (std::getline(in, line)) frames.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(frames.size(), 4U);
  double last_t = -1;
  for (const auto& f : frames) {
    for (const char* key : {"t", "image", "context", "tasks", "latency_ms"}) EXPECT_TRUE(f.contains(key)) << key;
    EXPECT_GE(f["t"].get<double>(), last_t);
    last_t = f["t"].get<double>();
    for (const char* stage : {"decode", "preprocess", "vision", "prefill", "total"})
      EXPECT_TRUE(f["latency_ms"].contains(stage)) << stage;
    for (const auto& t : f["tasks"])
      for (const char* key : {"task", "exit_layer", "label", "probs", "fallback"}) EXPECT_TRUE(t.contains(key)) << key;
    EXPECT_TRUE(f["full_depth_total_ms"].is_number()) << "the baseline ran";
  }
  EXPECT_EQ(frames[0]["context"], "traffic_light_zone");
  EXPECT_EQ(frames[0]["tasks"][0]["task"], "traffic_light_state");
  EXPECT_EQ(frames[0]["tasks"][0]["exit_layer"], 2);
  EXPECT_EQ(frames[0]["tasks"][0]["fallback"], "");
  EXPECT_EQ(frames[0]["tasks"][1]["exit_layer"], 4);
  EXPECT_EQ(frames[3]["context"], "intersection");  // the second turn, which the table has no tasks for
  // Its default tasks (config/context_tasks.yaml: vehicle, cyclist, pedestrian) crop to boxes; no ROI came.
  EXPECT_EQ(frames[3]["tasks"][0]["task"], "vehicle");
  EXPECT_EQ(frames[3]["tasks"][0]["fallback"], "missing_context+no_roi");
  EXPECT_EQ(frames[3]["tasks"][0]["exit_layer"], 8);
  // The JSON lines are what the library reads back.
  EXPECT_EQ(runtime::load_frames_jsonl(dir_ / "out" / "frames.jsonl").size(), 4U);
  const std::string html = test::read_text_file(dir_ / "out" / "report.html");
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("traffic_light_zone"), std::string::npos);
}

TEST_F(DriveCommand, RefusesATableMadeForOtherFiles) {
  ExitTable t = load_exit_table(dir_ / "exits.yaml");
  t.model.model_sha256 = std::string(64, 'a');
  save_exit_table(dir_ / "other.yaml", t);
  const auto r = test::run_navee(args((dir_ / "other.yaml").string()));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("aaaaaaaa"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out" / "frames.jsonl")) << "no partial output";
}

TEST_F(DriveCommand, BadFramesFileIsANamedError) {
  test::write_text(dir_ / "frames.csv", "t,image\n0,f.png\nsoon,f.png\n");
  const auto r = test::run_navee(args((dir_ / "exits.yaml").string()));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("frames.csv:3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("column 't'"), std::string::npos) << r.out;
}

TEST_F(DriveCommand, AMissingImageIsNamedBeforeTheDriveStarts) {
  test::write_text(dir_ / "frames.csv", "t,image\n0,f.png\n1,gone.png\n");
  const auto r = test::run_navee(args((dir_ / "exits.yaml").string()));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("frame 1 (t=1 s): image"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gone.png not found"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace navee

namespace navee {
namespace {

// The online runtime on a DeepSeek-VL2 model as `navee convert` writes it (MHA, 4 blocks): the same drive,
// exits from the table, the deepseek-vl2 template and tiling from the files.
class DriveDeepseekVl2 : public test::DriveFixture {
 protected:
  void SetUp() override {
    NAVEE_REQUIRE_SHARED("fixtures/models/deepseek-vl2/tiny-dsvl2-mha/model.safetensors");
    NAVEE_REQUIRE_BINARY();
    const std::string model = (dir_ / "ds.gguf").string(), mmproj = (dir_ / "ds-mmproj.gguf").string();
    const auto conv = test::run_navee({"convert", test::shared_path("fixtures/models/deepseek-vl2/tiny-dsvl2-mha").string(),
                                       "--out", model, "--mmproj-out", mmproj});
    ASSERT_EQ(conv.exit_code, 0) << conv.out;
    prepare("t,image,camera,rois\n0,f.png,front,traffic_light_state=150 40 20 50\n6,f.png,front,\n", model, mmproj);
  }
};

TEST_F(DriveDeepseekVl2, RunsTheTasksAtTheTablesExits) {
  const auto r = test::run_navee({"drive", "--map", sample_map().string(), "--route", sample_route().string(),
                                  "--trajectory", sample_drive().string(), "--frames", (dir_ / "frames.csv").string(),
                                  "--exit-table", (dir_ / "exits.yaml").string(), "--model", model_, "--mmproj", mmproj_,
                                  "--out", (dir_ / "out").string(), "--tasks", (test::source_dir() / "config/tasks").string(),
                                  "--fallbacks", (test::source_dir() / "config/fallbacks.yaml").string(), "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("traffic_light_state@2 waymo_person@4"), std::string::npos) << r.out;
  const auto frames = runtime::load_frames_jsonl(dir_ / "out" / "frames.jsonl");
  ASSERT_EQ(frames.size(), 2U);
  std::ifstream in(dir_ / "out" / "frames.jsonl");
  std::string line;
  std::getline(in, line);
  const auto first = nlohmann::json::parse(line);
  EXPECT_EQ(first["context"], "traffic_light_zone");
  EXPECT_EQ(first["tasks"][0]["task"], "traffic_light_state");
  EXPECT_EQ(first["tasks"][0]["exit_layer"], 2);
  EXPECT_EQ(first["tasks"][1]["exit_layer"], 4);
  EXPECT_TRUE(first["full_depth_total_ms"].is_number()) << "the baseline ran";
}

}  // namespace
}  // namespace navee
