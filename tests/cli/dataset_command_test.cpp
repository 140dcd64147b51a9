// `navee dataset import ...` and `navee dataset check` through the built binary: summaries on stdout,
// problems on stderr, --strict failing, and a written manifest that loads back.

#include <navee/io/manifest.hpp>

#include "support/run_command.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace navee {
namespace {

using test::contains;
using test::write_text;

class DatasetCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(test::navee_binary())) << test::navee_binary() << " is not built (target navee_cli)";
  }
  test::TempDir dir;
};

TEST_F(DatasetCommand, ImportCocoWritesAManifestThatChecksClean) {
  write_text(dir / "coda/annotations.json", R"({
    "images": [{"id": 1, "file_name": "0001.jpg"}, {"id": 2, "file_name": "0002.jpg"}],
    "categories": [{"id": 1, "name": "pedestrian"}, {"id": 2, "name": "car"}],
    "annotations": [
      {"id": 5, "image_id": 1, "category_id": 1, "bbox": [10, 10, 40, 80]},
      {"id": 6, "image_id": 2, "category_id": 2, "bbox": [100, 100, 60, 30]},
      {"id": 7, "image_id": 2, "category_id": 2, "bbox": [100, 100, -60, 30]}]})");
  write_text(dir / "coda/map.yaml", "tasks:\n  - task: pedestrian\n    categories: {pedestrian: \"yes\", car: \"no\"}\n");
  write_text(dir / "coda/images/0001.jpg", "x");
  write_text(dir / "coda/images/0002.jpg", "x");
  const auto out = dir / "coda/manifest.jsonl";
  const std::vector<std::string> args = {"dataset", "import", "coco", "--annotations", (dir / "coda/annotations.json").string(),
                                         "--mapping", (dir / "coda/map.yaml").string(), "--images",
                                         (dir / "coda/images").string(), "--out", out.string()};
  const auto stdout_only = test::run_navee(args, test::Stderr::Drop);
  ASSERT_EQ(stdout_only.exit_code, 0) << stdout_only.out;
  EXPECT_TRUE(contains(stdout_only.out, "wrote 2 records")) << stdout_only.out;
  EXPECT_TRUE(contains(stdout_only.out, "pedestrian")) << stdout_only.out;
  EXPECT_FALSE(contains(stdout_only.out, "annotation 7")) << "problems belong on stderr: " << stdout_only.out;
  const auto merged = test::run_navee(args);
  EXPECT_TRUE(contains(merged.out, "annotations.json (annotation 7): box size -60 x 30 is not positive")) << merged.out;

  const Manifest m = load_manifest(out);
  EXPECT_TRUE(m.problems.empty()) << format_problems(m.problems);
  ASSERT_EQ(m.records.size(), 2u);
  EXPECT_EQ(m.records[0].id, "pedestrian/0001/5");
  EXPECT_EQ(m.records[1].label, "no");

  const auto check = test::run_navee({"dataset", "check", out.string()});
  EXPECT_EQ(check.exit_code, 0) << check.out;
  EXPECT_TRUE(contains(check.out, "2 records from 2 lines, 0 problems")) << check.out;

  // --strict: the bad annotation fails the import and nothing is written.
  std::filesystem::remove(out);
  auto strict = args;
  strict.push_back("--strict");
  const auto failed = test::run_navee(strict);
  EXPECT_NE(failed.exit_code, 0) << failed.out;
  EXPECT_TRUE(contains(failed.out, "(--strict)")) << failed.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(DatasetCommand, ImportBoschAndCsv) {
  write_text(dir / "b/train.yaml",
             "- boxes:\n"
             "  - {label: RedLeft, occluded: false, x_max: 20, x_min: 10, y_max: 40, y_min: 20}\n"
             "  - {label: Green, occluded: true, x_max: 20, x_min: 10, y_max: 40, y_min: 20}\n"
             "  path: ./rgb/train/1.png\n");
  write_text(dir / "b/rgb/train/1.png", "x");
  const auto bosch = test::run_navee({"dataset", "import", "bosch", "--yaml", (dir / "b/train.yaml").string(), "--out",
                                      (dir / "b/m.jsonl").string()});
  ASSERT_EQ(bosch.exit_code, 0) << bosch.out;
  EXPECT_TRUE(contains(bosch.out, "wrote 1 record ")) << bosch.out;
  EXPECT_TRUE(contains(bosch.out, "skipped occluded: 1")) << bosch.out;
  const Manifest b = load_manifest(dir / "b/m.jsonl");
  ASSERT_EQ(b.records.size(), 1u);
  EXPECT_EQ(b.records[0].label, "red");
  EXPECT_EQ(b.records[0].task, "traffic_light_state");
  EXPECT_EQ(b.records[0].id, "rgb/train/1.png#0");

  write_text(dir / "c/l.csv", "image,task,label,split\nnowhere.png,vehicle,yes,test\n");
  const auto csv = test::run_navee({"dataset", "import", "csv", "--csv", (dir / "c/l.csv").string(), "--out",
                                    (dir / "c/m.jsonl").string(), "--no-check-images"});
  ASSERT_EQ(csv.exit_code, 0) << csv.out;
  EXPECT_TRUE(contains(csv.out, "vehicle")) << csv.out;
  const auto check = test::run_navee({"dataset", "check", (dir / "c/m.jsonl").string(), "--strict"});
  EXPECT_NE(check.exit_code, 0) << check.out;  // the image is missing
  EXPECT_TRUE(contains(check.out, "nowhere.png not found")) << check.out;
  EXPECT_EQ(test::run_navee({"dataset", "check", (dir / "c/m.jsonl").string(), "--no-check-images", "--strict"}).exit_code, 0);
}

TEST_F(DatasetCommand, CheckAgainstTaskDefinitions) {
  write_text(dir / "tasks/lights.yaml",
             "tasks:\n"
             "  - id: traffic_light_state\n"
             "    question: \"What colour is the light?\"\n"
             "    labels:\n"
             "      - {name: red, answers: [Red]}\n"
             "      - {name: green, answers: [Green]}\n");
  write_text(dir / "m.jsonl",
             "{\"id\": \"1\", \"image\": \"a.png\", \"task\": \"traffic_light_state\", \"label\": \"red\"}\n"
             "{\"id\": \"2\", \"image\": \"a.png\", \"task\": \"traffic_light_state\", \"label\": \"purple\"}\n"
             "{\"id\": \"3\", \"image\": \"a.png\", \"task\": \"pedestrian\", \"label\": \"yes\"}\n");
  const std::vector<std::string> args = {"dataset", "check", (dir / "m.jsonl").string(), "--no-check-images", "--tasks",
                                         (dir / "tasks").string()};
  const auto lax = test::run_navee(args);
  EXPECT_EQ(lax.exit_code, 0) << lax.out;
  EXPECT_TRUE(contains(lax.out, "m.jsonl:2 (id 2): task 'traffic_light_state' has no label 'purple'")) << lax.out;
  EXPECT_TRUE(contains(lax.out, "m.jsonl:3 (id 3): unknown task 'pedestrian'")) << lax.out;
  EXPECT_TRUE(contains(lax.out, "1 record from 3 lines, 2 problems")) << lax.out;
  auto strict = args;
  strict.push_back("--strict");
  EXPECT_NE(test::run_navee(strict).exit_code, 0);
}

TEST_F(DatasetCommand, BadInvocationsFail) {
  EXPECT_NE(test::run_navee({"dataset"}).exit_code, 0);
  EXPECT_NE(test::run_navee({"dataset", "import", "coco", "--out", (dir / "m.jsonl").string()}).exit_code, 0);
  EXPECT_NE(test::run_navee({"dataset", "check", (dir / "absent.jsonl").string()}).exit_code, 0);
}

}  // namespace
}  // namespace navee
