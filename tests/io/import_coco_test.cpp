// COCO (CODA-style) annotations through a category mapping: object and presence tasks, stable ids,
// skipped small boxes, and every problem named by its annotation or image id.

#include <navee/core/error.hpp>
#include <navee/io/dataset_import.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace navee {
namespace {

using test::write_text;

// Three images (the third has no file on disk), CODA's categories in part, and annotations with one of
// each problem: a bad bbox, an unknown image, an unknown category, a repeated id; plus a small box.
constexpr const char* kCoda = R"({
  "images": [
    {"id": 1, "file_name": "0001.jpg", "width": 1920, "height": 1080},
    {"id": 2, "file_name": "0002.jpg", "width": 1920, "height": 1080},
    {"id": 3, "file_name": "0003.jpg", "width": 1920, "height": 1080}
  ],
  "categories": [
    {"id": 1, "name": "pedestrian"}, {"id": 2, "name": "cyclist"}, {"id": 3, "name": "car"},
    {"id": 4, "name": "dog"}, {"id": 5, "name": "traffic_cone"}
  ],
  "annotations": [
    {"id": 10, "image_id": 1, "category_id": 1, "bbox": [100, 200, 40, 90], "area": 3600, "iscrowd": 0},
    {"id": 11, "image_id": 1, "category_id": 2, "bbox": [300, 210, 50, 80]},
    {"id": 12, "image_id": 2, "category_id": 4, "bbox": [10, 10, 30, 20]},
    {"id": 13, "image_id": 2, "category_id": 1, "bbox": [500, 500, 4, 12]},
    {"id": 14, "image_id": 2, "category_id": 1, "bbox": [500, 500, 0, 12]},
    {"id": 15, "image_id": 9, "category_id": 1, "bbox": [1, 1, 20, 20]},
    {"id": 16, "image_id": 1, "category_id": 7, "bbox": [1, 1, 20, 20]},
    {"id": 10, "image_id": 1, "category_id": 1, "bbox": [1, 1, 20, 20]},
    {"id": 17, "image_id": 2, "category_id": 5, "bbox": [600, 600, 20, 20]},
    {"id": 18, "image_id": 3, "category_id": 3, "bbox": [600, 600, 20, 20]}
  ]
})";

constexpr const char* kMapping = R"(# CODA -> Nav-EE tasks
tasks:
  - task: pedestrian
    mode: object
    categories: {pedestrian: "yes", cyclist: "no", car: "no"}
  - task: animal
    mode: presence
    categories: [dog]
    label_present: "yes"
    label_absent: "no"
min_box_size: 8
)";

struct CodaFiles {
  test::TempDir dir;
  std::filesystem::path annotations = dir / "coda/annotations.json";
  std::filesystem::path mapping = dir / "coda/mapping.yaml";
  CodaFiles() {
    write_text(annotations, kCoda);
    write_text(mapping, kMapping);
    write_text(dir / "coda/images/0001.jpg", "x");
    write_text(dir / "coda/images/0002.jpg", "x");
  }
};

std::string problems_for(const Manifest& m, const std::string& record_id) {
  std::string out;
  for (const auto& p : m.problems) {
    if (p.record_id == record_id) out += p.message + "\n";
  }
  return out;
}

TEST(ImportCoco, ObjectAndPresenceTasksWithStableIds) {
  CodaFiles files;
  const CocoMapping mapping = load_coco_mapping(files.mapping);
  ImportOptions options;
  options.image_root = files.dir / "coda/images";
  const Manifest m = import_coco(files.annotations, mapping, options);

  std::vector<std::string> ids;
  for (const auto& r : m.records) ids.push_back(r.id + "=" + r.label);
  EXPECT_EQ(ids, (std::vector<std::string>{"pedestrian/0001/10=yes", "pedestrian/0001/11=no", "animal/0001=no",
                                           "animal/0002=yes"}));
  const ManifestRecord& ped = m.records[0];
  EXPECT_EQ(ped.task, "pedestrian");
  EXPECT_EQ(ped.image, files.dir / "coda/images/0001.jpg");
  ASSERT_TRUE(ped.box.has_value());
  EXPECT_EQ(ped.box->x, 100);
  EXPECT_EQ(ped.box->y, 200);
  EXPECT_EQ(ped.box->width, 40);
  EXPECT_EQ(ped.box->height, 90);
  EXPECT_EQ(ped.split, split_for_id(ped.id));
  EXPECT_FALSE(m.records[2].box.has_value());  // presence: the whole frame

  // One problem per bad annotation or missing image, named by its id.
  EXPECT_NE(problems_for(m, "annotation 14").find("not positive"), std::string::npos);
  EXPECT_NE(problems_for(m, "annotation 15").find("image_id 9 is not among the images"), std::string::npos);
  EXPECT_NE(problems_for(m, "annotation 16").find("category_id 7 is not among the categories"), std::string::npos);
  EXPECT_NE(problems_for(m, "annotation 10").find("duplicate annotation id"), std::string::npos);
  EXPECT_NE(problems_for(m, "image 3").find("not found"), std::string::npos);
  EXPECT_EQ(m.problems.size(), 5u) << format_problems(m.problems);
  for (const auto& p : m.problems) {
    EXPECT_EQ(p.file, files.annotations);
    EXPECT_EQ(p.line, 0);
  }
  EXPECT_EQ(m.skipped.at("box smaller than min_box_size (pedestrian)"), 1);  // annotation 13: 4 x 12
  EXPECT_EQ(m.skipped.at("category not in the mapping (pedestrian)"), 2);     // the dog, the cone
  EXPECT_EQ(m.lines_read, 10);

  // Importing again gives the same ids (and so the same splits).
  const Manifest again = import_coco(files.annotations, mapping, options);
  ASSERT_EQ(again.records.size(), m.records.size());
  for (size_t i = 0; i < m.records.size(); ++i) EXPECT_EQ(again.records[i].id, m.records[i].id);
}

TEST(ImportCoco, WithoutImageChecksTheMissingImageIsUsed) {
  CodaFiles files;
  ImportOptions options;
  options.image_root = files.dir / "coda/images";
  options.check_images = false;
  const Manifest m = import_coco(files.annotations, load_coco_mapping(files.mapping), options);
  EXPECT_EQ(problems_for(m, "image 3"), "");
  bool found = false;
  for (const auto& r : m.records) found = found || r.id == "pedestrian/0003/18";
  EXPECT_TRUE(found);
}

TEST(ImportCoco, StrictMakesTheFirstProblemFatal) {
  CodaFiles files;
  ImportOptions options;
  options.image_root = files.dir / "coda/images";
  options.strict = true;
  try {
    (void)import_coco(files.annotations, load_coco_mapping(files.mapping), options);
    FAIL() << "expected navee::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("annotations.json (annotation 14)"), std::string::npos) << e.what();
  }
}

TEST(ImportCoco, MappingCategoriesMissingFromTheFileAreProblems) {
  CodaFiles files;
  write_text(files.mapping, "tasks:\n  - task: animal\n    mode: presence\n    categories: [dog, kangaroo]\n");
  ImportOptions options;
  options.image_root = files.dir / "coda/images";
  const Manifest m = import_coco(files.annotations, load_coco_mapping(files.mapping), options);
  EXPECT_NE(problems_for(m, "task animal").find("category 'kangaroo' is not among"), std::string::npos)
      << format_problems(m.problems);
}

TEST(ImportCoco, MalformedFilesAreErrorsNamingThem) {
  CodaFiles files;
  const CocoMapping mapping = load_coco_mapping(files.mapping);
  write_text(files.annotations, "{\"images\": [");
  EXPECT_THROW((void)import_coco(files.annotations, mapping), Error);
  write_text(files.annotations, "{\"images\": [], \"categories\": []}");
  try {
    (void)import_coco(files.annotations, mapping);
    FAIL() << "expected navee::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"annotations\""), std::string::npos) << e.what();
  }
  // Entries of the wrong shape are problems, not crashes.
  write_text(files.annotations, R"({"images": [7, {"id": 1}], "categories": ["x", {"id": 1, "name": "dog"}],
                                     "annotations": [null, {"id": 3, "image_id": 1, "category_id": 1}]})");
  const Manifest m = import_coco(files.annotations, mapping);
  EXPECT_EQ(m.records.size(), 0u);
  EXPECT_GE(m.problems.size(), 4u) << format_problems(m.problems);
  // Entries without an id are named by their position.
  std::string listed;
  for (const auto& p : m.problems) listed += p.record_id + ";";
  EXPECT_NE(listed.find("images[0];"), std::string::npos) << listed;
  EXPECT_NE(listed.find("categories[0];"), std::string::npos) << listed;
  EXPECT_NE(listed.find("annotations[0];"), std::string::npos) << listed;
}

TEST(CocoMapping, LoadsTasksAndDefaults) {
  CodaFiles files;
  const CocoMapping mapping = load_coco_mapping(files.mapping);
  ASSERT_EQ(mapping.tasks.size(), 2u);
  EXPECT_EQ(mapping.tasks[0].task, "pedestrian");
  EXPECT_EQ(mapping.tasks[0].mode, CocoTaskMapping::Mode::Object);
  EXPECT_EQ(mapping.tasks[0].object_labels.at("cyclist"), "no");
  EXPECT_EQ(mapping.tasks[1].mode, CocoTaskMapping::Mode::Presence);
  EXPECT_EQ(mapping.tasks[1].presence_categories, std::vector<std::string>{"dog"});
  EXPECT_EQ(mapping.min_box_size, 8);
  EXPECT_EQ(mapping.source, files.mapping);
}

TEST(CocoMapping, ErrorsNameFileLineAndKey) {
  test::TempDir dir;
  const auto path = dir / "map.yaml";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"tasks:\n  - task: a\n    mode: object\n    categories: {x: \"yes\"}\n    colour: red\n", ":5: tasks[0]: unknown key 'colour'"},
      {"tasks:\n  - task: a\n    mode: maybe\n    categories: [x]\n", ":3: tasks[0] (a).mode: unknown mode 'maybe'"},
      {"tasks:\n  - task: a\n    categories: []\n", "object mode needs a non-empty map"},
      {"tasks:\n  - task: a\n    mode: presence\n    categories: {}\n", "presence mode needs a non-empty list"},
      {"tasks:\n  - task: a\n    categories: {x: y}\n  - task: a\n    categories: {x: y}\n", "task 'a' is mapped twice"},
      {"tasks: []\n", "tasks: expected a non-empty list"},
      {"tasks:\n  - task: a\n    categories: {x: y}\nmin_box_size: -3\n", ":4: min_box_size"},
      {"tasks:\n  - {task: a, categories: {x: y}\n", "not valid YAML"},
      {"tasks:\n  - task: a\n    mode: presence\n    categories: [x]\n    label_present: yes\n    label_absent: yes\n", "both 'yes'"},
  };
  for (const auto& [text, expected] : cases) {
    write_text(path, text);
    try {
      (void)load_coco_mapping(path);
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what() << "\nexpected: " << expected;
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace navee
