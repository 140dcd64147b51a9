// Bosch Small Traffic Lights YAML: colours from every label variant, occluded and small boxes skipped and
// counted, the dataset's own quirks repaired, and problems at the line of their box.

#include <navee/core/error.hpp>
#include <navee/io/dataset_import.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace navee {
namespace {

using test::write_text;

// Laid out as the dataset's train.yaml (flow maps for the boxes, keys sorted).
constexpr const char* kBosch =
    "- boxes:\n"                                                                                          // 1
    "  - {label: Red, occluded: false, x_max: 752.25, x_min: 749.0, y_max: 355.125, y_min: 345.125}\n"   // 2
    "  - {label: GreenLeft, occluded: false, x_max: 700.0, x_min: 690.0, y_max: 330.0, y_min: 300.0}\n"  // 3
    "  - {label: 'off', occluded: false, x_max: 451.625, x_min: 447.625, y_max: 437.875, y_min: 425.625}\n"
    "  path: ./rgb/train/2017-02-03-11-44-56/207368.png\n"                                                // 5
    "- boxes:\n"                                                                                          // 6
    "  - {label: RedStraightLeft, occluded: false, x_max: 20, x_min: 10, y_max: 40, y_min: 20}\n"        // 7
    "  - {label: Yellow, occluded: true, x_max: 120, x_min: 110, y_max: 140, y_min: 120}\n"              // 8
    "  - {label: GreenStraightRight, occluded: false, x_max: 201, x_min: 200, y_max: 230, y_min: 200}\n"  // 9
    "  - {label: Blue, occluded: false, x_max: 20, x_min: 10, y_max: 40, y_min: 20}\n"                   // 10
    "  - {label: Green, occluded: false, x_min: 10, y_max: 40, y_min: 20}\n"                             // 11
    "  - {label: Off, occluded: false, x_max: 300, x_min: 310, y_max: 40, y_min: 20}\n"                  // 12
    "  - {label: Red, occluded: false, x_max: 20, x_min: 20, y_max: 40, y_min: 20}\n"                    // 13
    "  - {label: Red, occluded: maybe, x_max: 20, x_min: 10, y_max: 40, y_min: 20}\n"                    // 14
    "  path: ./rgb/train/2017-02-03-11-44-56/207370.png\n"                                                // 15
    "- boxes:\n"                                                                                          // 16
    "  - {label: Green, occluded: false, x_max: 20, x_min: 10, y_max: 40, y_min: 20}\n"                  // 17
    "  path: ./rgb/train/2017-02-03-11-44-56/missing.png\n"                                               // 18
    "- boxes: []\n"                                                                                       // 19
    "  path: ./rgb/train/2017-02-03-11-44-56/207372.png\n"                                                // 20
    "- path: ./rgb/train/no_boxes_key.png\n";                                                             // 21

struct BoschFiles {
  test::TempDir dir;
  std::filesystem::path yaml = dir / "bstld/train.yaml";
  BoschFiles() {
    write_text(yaml, kBosch);
    write_text(dir / "bstld/rgb/train/2017-02-03-11-44-56/207368.png", "x");
    write_text(dir / "bstld/rgb/train/2017-02-03-11-44-56/207370.png", "x");
  }
};

const ManifestProblem* problem_at(const Manifest& m, int line) {
  for (const auto& p : m.problems) {
    if (p.line == line) return &p;
  }
  ADD_FAILURE() << "no problem at line " << line << ":\n" << format_problems(m.problems, 100);
  return nullptr;
}

void expect_problem(const Manifest& m, int line, const std::string& id, const std::string& fragment) {
  const ManifestProblem* p = problem_at(m, line);
  if (p == nullptr) return;
  EXPECT_EQ(p->record_id, id);
  EXPECT_NE(p->message.find(fragment), std::string::npos) << p->message;
}

TEST(ImportBosch, LabelsMapToTheirColourWithStableIds) {
  BoschFiles files;
  BoschImportOptions options;
  options.min_box_size = 2;
  const Manifest m = import_bosch(files.yaml, options);
  std::vector<std::string> got;
  for (const auto& r : m.records) got.push_back(r.id + "=" + r.label);
  const std::string a = "rgb/train/2017-02-03-11-44-56/207368.png", b = "rgb/train/2017-02-03-11-44-56/207370.png";
  EXPECT_EQ(got, (std::vector<std::string>{a + "#0=red", a + "#1=green", a + "#2=off", b + "#0=red", b + "#5=off"}));

  const ManifestRecord& red = m.records[0];
  EXPECT_EQ(red.task, "traffic_light_state");
  EXPECT_EQ(red.line, 2);
  EXPECT_EQ(red.image, files.dir / "bstld" / a);
  ASSERT_TRUE(red.box.has_value());
  EXPECT_EQ(red.box->x, 749.0);
  EXPECT_EQ(red.box->y, 345.125);
  EXPECT_EQ(red.box->width, 3.25);
  EXPECT_EQ(red.box->height, 10.0);
  EXPECT_EQ(red.split, split_for_id(red.id));
  // x_min > x_max in the source: the corners are swapped, as the dataset's reader does.
  const ManifestRecord& swapped = m.records[4];
  EXPECT_EQ(swapped.box->x, 300);
  EXPECT_EQ(swapped.box->width, 10);

  EXPECT_EQ(m.skipped.at("occluded"), 1);                       // line 8
  EXPECT_EQ(m.skipped.at("box smaller than min_box_size"), 1);  // line 9: 1 px wide
  expect_problem(m, 10, b + "#3", "unknown label 'Blue'");
  expect_problem(m, 11, b + "#4", "must all be numbers");
  expect_problem(m, 13, b + "#6", "not positive");
  expect_problem(m, 14, b + "#7", "'occluded' must be true or false");
  expect_problem(m, 16, "rgb/train/2017-02-03-11-44-56/missing.png", "not found");
  expect_problem(m, 21, "rgb/train/no_boxes_key.png", "missing 'boxes'");
  EXPECT_EQ(m.problems.size(), 6u) << format_problems(m.problems);
  EXPECT_EQ(m.lines_read, 5);  // image entries
}

TEST(ImportBosch, OccludedBoxesOnRequestAndTaskName) {
  BoschFiles files;
  BoschImportOptions options;
  options.include_occluded = true;
  options.task = "traffic_light_state";
  options.check_images = false;
  const Manifest m = import_bosch(files.yaml, options);
  EXPECT_EQ(m.skipped.count("occluded"), 0u);
  bool yellow = false, missing_image = false;
  for (const auto& r : m.records) {
    EXPECT_EQ(r.task, "traffic_light_state");
    yellow = yellow || (r.label == "yellow" && r.line == 8);
    missing_image = missing_image || r.line == 17;
  }
  EXPECT_TRUE(yellow);
  EXPECT_TRUE(missing_image);  // not checked
}

TEST(ImportBosch, ImageRootOverridesTheYamlFolder) {
  BoschFiles files;
  BoschImportOptions options;
  options.image_root = files.dir / "elsewhere";
  const Manifest m = import_bosch(files.yaml, options);
  EXPECT_TRUE(m.records.empty());
  ASSERT_FALSE(m.problems.empty());
  EXPECT_NE(format_problems(m.problems, 100).find((files.dir / "elsewhere").string()), std::string::npos);
}

TEST(ImportBosch, StrictStopsAtTheFirstProblem) {
  BoschFiles files;
  BoschImportOptions options;
  options.strict = true;
  try {
    (void)import_bosch(files.yaml, options);
    FAIL() << "expected navee::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("train.yaml:10"), std::string::npos) << e.what();
  }
}

TEST(ImportBosch, MalformedFilesAreErrors) {
  test::TempDir dir;
  const auto path = dir / "t.yaml";
  write_text(path, "path: a.png\nboxes: []\n");
  EXPECT_THROW((void)import_bosch(path), Error);  // a map, not a list
  write_text(path, "- boxes: [\n");
  EXPECT_THROW((void)import_bosch(path), Error);
  EXPECT_THROW((void)import_bosch(dir / "absent.yaml"), Error);
  BoschImportOptions options;
  options.min_box_size = -1;
  write_text(path, "[]\n");
  EXPECT_THROW((void)import_bosch(path, options), Error);
  EXPECT_TRUE(import_bosch(path).records.empty());
  // Odd shapes inside the list are problems, not crashes.
  write_text(path, "- 7\n- {path: [a], boxes: []}\n- {path: a.png, boxes: [3, {label: [Red]}]}\n- {path: b.png, boxes: 5}\n");
  BoschImportOptions lax;
  lax.check_images = false;
  const Manifest m = import_bosch(path, lax);
  EXPECT_TRUE(m.records.empty());
  EXPECT_EQ(m.problems.size(), 5u) << format_problems(m.problems);
}

}  // namespace
}  // namespace navee
