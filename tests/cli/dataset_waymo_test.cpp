// `navee dataset import waymo` through the built binary on the shared Waymo fixture: the manifest it
// writes passes `navee dataset check --tasks config/tasks --strict`, a corrupt record fails the import
// with its byte offset unless --skip-bad (then it is a listed, counted problem), the selection options
// are parsed, and the progress line appears on a terminal (NAVEE_PROGRESS=1 stands in for one) but not
// in a pipe.

#include <navee/io/manifest.hpp>

#include "support/run_command.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

// A namespace of this file's own: its helpers cannot clash with other files' in a unity build.
namespace navee::waymo_cli_test {

bool mentions(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

class DatasetWaymo : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(test::navee_binary())) << test::navee_binary() << " is not built (target navee_cli)";
  }
  const std::filesystem::path fixture = test::shared_path("fixtures/waymo/sample.tfrecord");
  test::TempDir dir;
};

TEST_F(DatasetWaymo, ImportWritesAManifestThatChecksCleanAgainstTheShippedTasks) {
  NAVEE_REQUIRE_SHARED("fixtures/waymo/sample.tfrecord");
  const auto out = dir / "waymo/manifest.jsonl";
  const std::vector<std::string> args = {"dataset", "import", "waymo", fixture.string(), "--out", out.string(), "--images-dir",
                                         (dir / "waymo/images").string()};
  const auto run = test::run_navee(args);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_TRUE(mentions(run.out, "wrote 70 records to " + out.string() + " (Waymo from " + fixture.string() +
                                    ": 3 frames read, 0 problems)"))
      << run.out;
  for (const char* task : {"waymo_person", "waymo_vehicle", "pedestrian", "cyclist", "vehicle"}) {
    EXPECT_TRUE(mentions(run.out, task)) << run.out;
  }
  EXPECT_FALSE(mentions(run.out, "frames/s")) << "no progress line in a pipe: " << run.out;

  const auto check = test::run_navee({"dataset", "check", out.string(), "--tasks", std::string(NAVEE_SOURCE_DIR) + "/config/tasks",
                                      "--strict"});
  EXPECT_EQ(check.exit_code, 0) << check.out;
  EXPECT_TRUE(mentions(check.out, "70 records from 70 lines, 0 problems (tasks and labels checked)")) << check.out;
  const Manifest m = load_manifest(out);
  ASSERT_EQ(m.records.size(), 70u);
  EXPECT_EQ(m.records.front().image.parent_path().parent_path(), (dir / "waymo/images").lexically_normal());

  // On a terminal (forced here), the progress line counts the frames and their rate.
  const auto shown = test::run_program("env", {"NAVEE_PROGRESS=1", test::navee_binary().string(), "dataset", "import", "waymo",
                                               fixture.string(), "--out", (dir / "again.jsonl").string(), "--images-dir",
                                               (dir / "again").string()});
  EXPECT_EQ(shown.exit_code, 0) << shown.out;
  EXPECT_TRUE(mentions(shown.out, "waymo import: 3 frames")) << shown.out;
  EXPECT_TRUE(mentions(shown.out, "frames/s")) << shown.out;
}

TEST_F(DatasetWaymo, CorruptRecordFailsUnlessSkipBad) {
  NAVEE_REQUIRE_SHARED("fixtures/waymo/sample.tfrecord");
  std::string bytes = test::read_text_file(fixture);
  bytes[128257 + 9] ^= 0x01;  // the second record's length CRC
  const auto seg = dir / "bad.tfrecord";
  std::ofstream(seg, std::ios::binary) << bytes;
  std::vector<std::string> args = {"dataset", "import", "waymo", seg.string(), "--out", (dir / "m.jsonl").string(), "--images-dir",
                                   (dir / "images").string()};
  const auto failed = test::run_navee(args);
  EXPECT_NE(failed.exit_code, 0) << failed.out;
  EXPECT_TRUE(mentions(failed.out, "navee: error: " + seg.string() + ": record 1 at byte offset 128257: length CRC mismatch"))
      << failed.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "m.jsonl"));

  args.push_back("--skip-bad");
  const auto skipped = test::run_navee(args);
  ASSERT_EQ(skipped.exit_code, 0) << skipped.out;
  EXPECT_TRUE(mentions(skipped.out, seg.string() + " (record 1 at byte offset 128257): length CRC mismatch")) << skipped.out;
  EXPECT_TRUE(mentions(skipped.out, "skipped 85892 bytes to the next good record at byte offset 214149")) << skipped.out;
  EXPECT_TRUE(mentions(skipped.out, "2 frames read, 1 problem)")) << skipped.out;

  args.push_back("--strict");
  const auto strict = test::run_navee(args);
  EXPECT_NE(strict.exit_code, 0) << strict.out;
  EXPECT_TRUE(mentions(strict.out, "1 problem (--strict)")) << strict.out;
}

TEST_F(DatasetWaymo, SelectionOptions) {
  NAVEE_REQUIRE_SHARED("fixtures/waymo/sample.tfrecord");
  const auto out = dir / "front.jsonl";
  const auto run = test::run_navee({"dataset", "import", "waymo", fixture.string(), "--out", out.string(), "--images-dir",
                                    (dir / "images").string(), "--cameras", "FRONT,front_left", "--types", "pedestrian,cyclist",
                                    "--min-box", "30"});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_TRUE(mentions(run.out, "skipped camera not selected (--cameras): 2")) << run.out;
  EXPECT_FALSE(mentions(run.out, "waymo_vehicle")) << run.out;
  for (const ManifestRecord& r : load_manifest(out).records) {
    EXPECT_TRUE(r.task == "waymo_person" || r.task == "pedestrian" || r.task == "cyclist") << r.id;
    EXPECT_FALSE(mentions(r.id, "FRONT_RIGHT")) << r.id;
  }

  const auto bad_camera = test::run_navee({"dataset", "import", "waymo", fixture.string(), "--out", out.string(), "--images-dir",
                                           (dir / "images").string(), "--cameras", "TOP"});
  EXPECT_NE(bad_camera.exit_code, 0);
  EXPECT_TRUE(mentions(bad_camera.out, "--cameras: unknown camera 'TOP'")) << bad_camera.out;
  const auto bad_type = test::run_navee({"dataset", "import", "waymo", fixture.string(), "--out", out.string(), "--images-dir",
                                         (dir / "images").string(), "--types", "animal"});
  EXPECT_NE(bad_type.exit_code, 0);
  EXPECT_TRUE(mentions(bad_type.out, "--types: unknown object type 'animal'")) << bad_type.out;
  EXPECT_NE(test::run_navee({"dataset", "import", "waymo", fixture.string(), "--out", out.string()}).exit_code, 0)
      << "--images-dir is required";
}

}  // namespace navee::waymo_cli_test
