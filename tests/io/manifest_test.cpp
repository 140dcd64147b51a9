// The JSONL manifest: what a good line becomes, every kind of bad line reported with its line number,
// strict mode, and write -> load round trips.

#include <navee/core/error.hpp>
#include <navee/io/manifest.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

namespace navee {
namespace {

using namespace std::string_view_literals;

using test::write_text;

void touch(const std::filesystem::path& path) { write_text(path, "not really an image"); }

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The problem reported for `line`, or a failure naming what was reported instead.
const ManifestProblem* problem_at(const Manifest& m, int line) {
  for (const auto& p : m.problems) {
    if (p.line == line) return &p;
  }
  ADD_FAILURE() << "no problem at line " << line << "; reported:\n" << format_problems(m.problems, 100);
  return nullptr;
}

void expect_problem(const Manifest& m, int line, const std::string& fragment) {
  const ManifestProblem* p = problem_at(m, line);
  if (p == nullptr) return;
  EXPECT_NE(p->message.find(fragment), std::string::npos) << "line " << line << ": " << p->message;
  EXPECT_EQ(p->file, m.path);
}

TEST(Manifest, LoadsRecordsWithTheirLinesAndResolvedImages) {
  test::TempDir dir;
  touch(dir / "images/a.jpg");
  touch(dir / "images/b.jpg");
  const auto absolute_image = dir / "elsewhere/c.png";
  touch(absolute_image);
  write_text(dir / "m.jsonl",
             "# a comment line\n"
             "{\"id\": \"a/1\", \"image\": \"images/a.jpg\", \"box\": [10, 20, 30.5, 40], \"task\": \"pedestrian\", "
             "\"label\": \"yes\", \"split\": \"test\"}\n"
             "\n"
             "   \n"
             "{\"id\": \"b\", \"image\": \"images/b.jpg\", \"task\": \"pedestrian\", \"label\": \"no\"}\r\n"
             "{\"id\": \"c\", \"image\": \"" + absolute_image.string() + "\", \"task\": \"t\", \"label\": \"x\", \"split\": \"val\", \"box\": null}");
  const Manifest m = load_manifest(dir / "m.jsonl");
  EXPECT_TRUE(m.problems.empty()) << format_problems(m.problems);
  EXPECT_EQ(m.lines_read, 6);
  ASSERT_EQ(m.records.size(), 3u);

  const ManifestRecord& a = m.records[0];
  EXPECT_EQ(a.id, "a/1");
  EXPECT_EQ(a.line, 2);
  EXPECT_EQ(a.image, dir / "images/a.jpg");
  ASSERT_TRUE(a.box.has_value());
  EXPECT_EQ(a.box->x, 10);
  EXPECT_EQ(a.box->y, 20);
  EXPECT_EQ(a.box->width, 30.5);
  EXPECT_EQ(a.box->height, 40);
  EXPECT_EQ(a.task, "pedestrian");
  EXPECT_EQ(a.label, "yes");
  EXPECT_EQ(a.split, Split::Test);
  EXPECT_TRUE(a.split_given);

  const ManifestRecord& b = m.records[1];
  EXPECT_EQ(b.line, 5);
  EXPECT_FALSE(b.box.has_value());
  EXPECT_FALSE(b.split_given);
  EXPECT_EQ(b.split, split_for_id("b"));

  const ManifestRecord& c = m.records[2];
  EXPECT_EQ(c.image, absolute_image);
  EXPECT_EQ(c.split, Split::Calibration);
  EXPECT_FALSE(c.box.has_value());
}

TEST(Manifest, ReportsEveryKindOfBadLineWithItsLineNumber) {
  test::TempDir dir;
  touch(dir / "ok.jpg");
  const std::vector<std::pair<std::string, std::string>> lines = {
      {R"({"id": "ok", "image": "ok.jpg", "task": "t", "label": "yes"})", ""},                    // 1
      {R"({"id": "x1", "image": "ok.jpg", "task": "t", "label": )", "not valid JSON"},            // 2
      {R"(["an", "array"])", "expected a JSON object"},                                           // 3
      {R"({"image": "ok.jpg", "task": "t", "label": "yes"})", "missing \"id\""},                  // 4
      {R"({"id": "x5", "task": "t", "label": "yes"})", "missing \"image\""},                      // 5
      {R"({"id": "x6", "image": "ok.jpg", "label": "yes"})", "missing \"task\""},                 // 6
      {R"({"id": "x7", "image": "ok.jpg", "task": "t"})", "missing \"label\""},                   // 7
      {R"({"id": "", "image": "ok.jpg", "task": "t", "label": "yes"})", "\"id\" is empty"},       // 8
      {R"({"id": 9, "image": "ok.jpg", "task": "t", "label": "yes"})", "\"id\" must be a string"},  // 9
      {R"({"id": "x10", "image": "ok.jpg", "task": "t", "label": "yes", "box": [1, 2, 3]})", "\"box\" must be [x, y, w, h]"},
      {R"({"id": "x11", "image": "ok.jpg", "task": "t", "label": "yes", "box": [1, "2", 3, 4]})", "\"box\"[1] must be a number"},
      {R"({"id": "x12", "image": "ok.jpg", "task": "t", "label": "yes", "box": [1, 2, 0, 4]})", "is not positive"},
      {R"({"id": "x13", "image": "ok.jpg", "task": "t", "label": "yes", "box": [1, 2, 3, -4]})", "is not positive"},
      {R"({"id": "x14", "image": "ok.jpg", "task": "t", "label": "yes", "box": [-1, 2, 3, 4]})", "left of or above"},
      {R"({"id": "x15", "image": "ok.jpg", "task": "t", "label": "yes", "split": "dev"})", "unknown split 'dev'"},
      {R"({"id": "x16", "image": "ok.jpg", "task": "t", "label": "yes", "split": 2})", "\"split\" must be a string"},
      {R"({"id": "ok", "image": "ok.jpg", "task": "t", "label": "no"})", "duplicate id 'ok'"},   // 17
      {R"({"id": "x18", "image": "missing.jpg", "task": "t", "label": "yes"})", "not found"},     // 18
      {R"({"id": "x19", "image": "ok.jpg", "task": "t", "label": "yes", "spilt": "test"})", "unknown key \"spilt\""},
      {R"({"id": "x20", "image": "ok.jpg", "task": "t", "label": "yes", "box": "1,2,3,4"})", "\"box\" must be [x, y, w, h]"},
      {R"({"id": "x21", "image": ["ok.jpg"], "task": "t", "label": "yes"})", "\"image\" must be a string"},
  };
  std::string text;
  for (const auto& [line, expected] : lines) text += line + "\n";
  write_text(dir / "bad.jsonl", text);
  const Manifest m = load_manifest(dir / "bad.jsonl");
  ASSERT_EQ(m.records.size(), 1u);
  EXPECT_EQ(m.records[0].id, "ok");
  EXPECT_EQ(m.records[0].label, "yes");  // the first of the duplicates stays
  EXPECT_EQ(m.problems.size(), lines.size() - 1);
  for (size_t i = 1; i < lines.size(); ++i) expect_problem(m, static_cast<int>(i + 1), lines[i].second);
  // The record's id is named when the line has one.
  EXPECT_EQ(problem_at(m, 18)->record_id, "id x18");
  EXPECT_EQ(problem_at(m, 3)->record_id, "");
}

TEST(Manifest, UnknownTasksAndLabelsAreProblemsWhenTheyAreKnown) {
  test::TempDir dir;
  write_text(dir / "m.jsonl",
             "{\"id\": \"1\", \"image\": \"a.jpg\", \"task\": \"traffic_light\", \"label\": \"red\"}\n"
             "{\"id\": \"2\", \"image\": \"a.jpg\", \"task\": \"traffic_light\", \"label\": \"blue\"}\n"
             "{\"id\": \"3\", \"image\": \"a.jpg\", \"task\": \"giraffe\", \"label\": \"yes\"}\n");
  ManifestLoadOptions options;
  options.check_images = false;
  options.known_labels = {{"traffic_light", {"red", "yellow", "green", "off"}}, {"pedestrian", {"yes", "no"}}};
  const Manifest m = load_manifest(dir / "m.jsonl", options);
  ASSERT_EQ(m.records.size(), 1u);
  ASSERT_EQ(m.problems.size(), 2u);
  expect_problem(m, 2, "has no label 'blue'");
  expect_problem(m, 3, "unknown task 'giraffe' (known: traffic_light, pedestrian)");

  options.known_labels.clear();  // nothing known: nothing checked
  EXPECT_EQ(load_manifest(dir / "m.jsonl", options).records.size(), 3u);
}

TEST(Manifest, MissingImagesAreAcceptedWhenNotChecked) {
  test::TempDir dir;
  write_text(dir / "m.jsonl", "{\"id\": \"1\", \"image\": \"nowhere.jpg\", \"task\": \"t\", \"label\": \"l\"}\n");
  EXPECT_EQ(load_manifest(dir / "m.jsonl").problems.size(), 1u);
  ManifestLoadOptions options;
  options.check_images = false;
  const Manifest m = load_manifest(dir / "m.jsonl", options);
  EXPECT_TRUE(m.problems.empty());
  ASSERT_EQ(m.records.size(), 1u);
  EXPECT_EQ(m.records[0].image, dir / "nowhere.jpg");
}

TEST(Manifest, StrictModeMakesTheFirstProblemFatalNamingFileAndLine) {
  test::TempDir dir;
  touch(dir / "a.jpg");
  write_text(dir / "m.jsonl",
             "{\"id\": \"1\", \"image\": \"a.jpg\", \"task\": \"t\", \"label\": \"l\"}\n"
             "{\"id\": \"2\", \"image\": \"a.jpg\", \"task\": \"t\", \"label\": \"l\", \"box\": [0, 0, 0, 5]}\n"
             "not json\n");
  ManifestLoadOptions options;
  options.strict = true;
  try {
    (void)load_manifest(dir / "m.jsonl", options);
    FAIL() << "expected navee::Error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find((dir / "m.jsonl").string() + ":2 (id 2)"), std::string::npos) << message;
    EXPECT_NE(message.find("not positive"), std::string::npos) << message;
  }
  options.strict = false;
  EXPECT_EQ(load_manifest(dir / "m.jsonl", options).problems.size(), 2u);
}

TEST(Manifest, UnreadableFileIsAnErrorNamingIt) {
  test::TempDir dir;
  try {
    (void)load_manifest(dir / "absent.jsonl");
    FAIL() << "expected navee::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("absent.jsonl"), std::string::npos) << e.what();
  }
}

TEST(Manifest, GarbageNeverCrashes) {
  const std::vector<std::string> inputs = {
      std::string(100000, '['),
      std::string("{\"id\": \"\xff\xfe\", \"image\": \"a\", \"task\": \"t\", \"label\": \"l\"}"),
      std::string("\0\0\0\n{}\n{\"id\": {}}"sv),
      "{\"id\": \"1\", \"image\": \"a\", \"task\": \"t\", \"label\": \"l\", \"box\": [1e308, 1e308, 1e308, 1e308]}",
      "\xEF\xBB\xBF{\"id\": \"bom\", \"image\": \"a\", \"task\": \"t\", \"label\": \"l\"}",
  };
  ManifestLoadOptions options;
  options.check_images = false;
  for (const auto& text : inputs) {
    const Manifest m = parse_manifest(text, "fuzz.jsonl", options);
    // Each line is a record, a problem or skipped (blank), never more than one of them.
    EXPECT_LE(m.records.size() + m.problems.size(), static_cast<size_t>(m.lines_read)) << text.substr(0, 40);
  }
  // A byte-order mark is not part of the first line.
  EXPECT_EQ(parse_manifest(inputs.back(), "bom.jsonl", options).records.at(0).id, "bom");
}

TEST(Manifest, WriteThenLoadGivesTheSameRecords) {
  test::TempDir dir;
  touch(dir / "data/images/x.jpg");
  touch(dir / "data/images/sub/y.png");
  touch(dir / "outside/z.jpg");
  std::vector<ManifestRecord> records(3);
  records[0].id = "x/1";
  records[0].image = dir / "data/images/x.jpg";
  records[0].box = BoundingBox{0.1, 2.0 / 3.0, 1e-3, 123456.789};
  records[0].task = "pedestrian";
  records[0].label = "yes";
  records[1].id = "y \"quoted\" ünïcode";
  records[1].image = dir / "data/images/sub/y.png";
  records[1].task = "traffic_light";
  records[1].label = "off";
  records[1].split = Split::Calibration;
  records[1].split_given = true;
  records[2].id = "z";
  records[2].image = dir / "outside/z.jpg";
  records[2].task = "t";
  records[2].label = "l";

  const auto path = dir / "data/manifest.jsonl";
  write_manifest(path, records);
  const std::string text = read_text(path);
  EXPECT_NE(text.find("\"image\":\"images/x.jpg\""), std::string::npos) << text;  // relative under the folder
  EXPECT_NE(text.find((dir / "outside/z.jpg").generic_string()), std::string::npos) << text;  // absolute outside
  EXPECT_EQ(text.find("\"split\":\"train\""), std::string::npos) << "derived splits are not written: " << text;

  const Manifest m = load_manifest(path);
  ASSERT_TRUE(m.problems.empty()) << format_problems(m.problems);
  ASSERT_EQ(m.records.size(), records.size());
  for (size_t i = 0; i < records.size(); ++i) {
    SCOPED_TRACE(records[i].id);
    EXPECT_EQ(m.records[i].id, records[i].id);
    EXPECT_EQ(std::filesystem::weakly_canonical(m.records[i].image), std::filesystem::weakly_canonical(records[i].image));
    EXPECT_EQ(m.records[i].box.has_value(), records[i].box.has_value());
    if (records[i].box) {
      EXPECT_EQ(m.records[i].box->x, records[i].box->x);  // exact: written with round-trip precision
      EXPECT_EQ(m.records[i].box->y, records[i].box->y);
      EXPECT_EQ(m.records[i].box->width, records[i].box->width);
      EXPECT_EQ(m.records[i].box->height, records[i].box->height);
    }
    EXPECT_EQ(m.records[i].task, records[i].task);
    EXPECT_EQ(m.records[i].label, records[i].label);
    EXPECT_EQ(m.records[i].split_given, records[i].split_given);
    EXPECT_EQ(m.records[i].line, static_cast<int>(i + 1));
  }
  EXPECT_EQ(m.records[1].split, Split::Calibration);

  // Written atomically: nothing but the manifest is left in its folder.
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "data")) entries += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(entries, 1);
}

TEST(Manifest, WriterRefusesRecordsItCouldNotLoadBack) {
  test::TempDir dir;
  ManifestRecord r;
  r.id = "a";
  r.image = dir / "a.jpg";
  r.task = "t";
  r.label = "l";
  r.box = BoundingBox{0, 0, std::nan(""), 4};
  EXPECT_THROW(write_manifest(dir / "m.jsonl", std::vector<ManifestRecord>{r}), Error);
  r.box.reset();
  EXPECT_THROW(write_manifest(dir / "m.jsonl", std::vector<ManifestRecord>{r, r}), Error);  // duplicate id
  r.label.clear();
  EXPECT_THROW(write_manifest(dir / "m.jsonl", std::vector<ManifestRecord>{r}), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "m.jsonl"));
}

TEST(Manifest, FormatProblemsListsAtMostMaxLinesThenACount) {
  std::vector<ManifestProblem> problems;
  for (int i = 1; i <= 5; ++i) problems.push_back({"m.jsonl", i * 10, i == 1 ? "id a" : "", "bad " + std::to_string(i)});
  problems.push_back({"coco.json", 0, "annotation 7", "no image"});
  const std::string all = format_problems(problems, 20);
  EXPECT_EQ(all,
            "6 problems in m.jsonl:\n"
            "  m.jsonl:10 (id a): bad 1\n"
            "  m.jsonl:20: bad 2\n"
            "  m.jsonl:30: bad 3\n"
            "  m.jsonl:40: bad 4\n"
            "  m.jsonl:50: bad 5\n"
            "  coco.json (annotation 7): no image\n");
  const std::string two = format_problems(problems, 2);
  EXPECT_EQ(two, "6 problems in m.jsonl:\n  m.jsonl:10 (id a): bad 1\n  m.jsonl:20: bad 2\n  ... and 4 more\n");
  EXPECT_EQ(format_problems(std::span(problems).first(1)), "1 problem in m.jsonl:\n  m.jsonl:10 (id a): bad 1\n");
  EXPECT_EQ(format_problems({}), "");
}

TEST(Manifest, BoxProblemNamesTheField) {
  EXPECT_EQ(box_problem({0, 0, 1, 1}), "");
  EXPECT_NE(box_problem({std::nan(""), 0, 1, 1}).find("x is not a finite"), std::string::npos);
  EXPECT_NE(box_problem({0, 0, 1, HUGE_VAL}).find("height is not a finite"), std::string::npos);
  EXPECT_NE(box_problem({0, -0.5, 1, 1}).find("left of or above"), std::string::npos);
  EXPECT_NE(box_problem({0, 0, 0, 1}).find("not positive"), std::string::npos);
}

}  // namespace
}  // namespace navee
