// Task YAML loader: the full schema and its defaults, files and folders, and every class of error, each of
// which must name the file, the line and the key.

#include <navee/core/error.hpp>
#include <navee/ee/task.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using navee::CropPolicy;
using navee::ScoringMode;
using navee::TaskDefinition;

using navee::test::write_text;

// The error message of loading `path`, or a test failure when it loads.
std::string load_error(const std::filesystem::path& path) {
  try {
    const auto tasks = navee::load_tasks(path);
    ADD_FAILURE() << path << " loaded " << tasks.size() << " tasks, expected an error";
  } catch (const navee::Error& e) {
    return e.what();
  }
  return {};
}

// A valid two-label task; tests replace one line of it to make one mistake at a known line.
// Line numbers: 1 tasks:, 2 - id, 3 question, 4 labels:, 5 first label, 6 second label.
std::string minimal_task(const std::string& id = "light") {
  return "tasks:\n"
         "  - id: " + id + "\n"
         "    question: \"Is the light on? Answer yes or no.\"\n"
         "    labels:\n"
         "      - {name: \"on\", answers: [\"Yes\", \"yes\"]}\n"
         "      - {name: \"off\", answers: [\"No\"]}\n";
}

class TaskYaml : public ::testing::Test {
 protected:
  navee::test::TempDir dir;

  // Writes `text` as tasks.yaml and expects loading to fail with a message naming the file, `line` and
  // every one of `fragments`.
  void expect_error(const std::string& text, int line, const std::vector<std::string>& fragments) {
    const auto path = write_text(dir / "tasks.yaml", text);
    const std::string message = load_error(path);
    const std::string where = line > 0 ? path.string() + ":" + std::to_string(line) + ":" : path.string();
    EXPECT_NE(message.find(where), std::string::npos) << "expected '" << where << "' in: " << message;
    for (const auto& f : fragments) EXPECT_NE(message.find(f), std::string::npos) << "expected '" << f << "' in: " << message;
  }
};

// ---- what loads ---------------------------------------------------------------------------------------

TEST_F(TaskYaml, EveryKeyIsRead) {
  const auto path = write_text(dir / "tl.yaml",
                               "# a comment\n"
                               "tasks:\n"
                               "  - id: traffic_light_state\n"
                               "    description: Bosch lights\n"
                               "    question: \"What colour is the traffic light?\"\n"
                               "    labels:\n"
                               "      - {name: red, answers: [Red, red]}\n"
                               "      - {name: yellow, answers: [Yellow, yellow, Amber]}\n"
                               "      - {name: green, answers: [Green]}\n"
                               "      - {name: \"off\", answers: [\"Off\"]}\n"
                               "    scoring: generate\n"
                               "    crop: {mode: box, margin: 0.25, min_size: 32}\n"
                               "    max_answer_tokens: 5\n");
  const auto tasks = navee::load_tasks(path);
  ASSERT_EQ(tasks.size(), 1u);
  const TaskDefinition& t = tasks[0];
  EXPECT_EQ(t.id, "traffic_light_state");
  EXPECT_EQ(t.description, "Bosch lights");
  EXPECT_EQ(t.question, "What colour is the traffic light?");
  ASSERT_EQ(t.labels.size(), 4u);
  EXPECT_EQ(t.labels[1].name, "yellow");
  EXPECT_EQ(t.labels[1].answers, (std::vector<std::string>{"Yellow", "yellow", "Amber"}));
  EXPECT_EQ(t.labels[3].name, "off");  // quoted: YAML 1.1 would read a bare off as a boolean elsewhere
  EXPECT_EQ(t.scoring, ScoringMode::Generate);
  EXPECT_EQ(t.crop.mode, CropPolicy::Mode::Box);
  EXPECT_DOUBLE_EQ(t.crop.margin, 0.25);
  EXPECT_EQ(t.crop.min_size, 32);
  EXPECT_EQ(t.max_answer_tokens, 5);
  EXPECT_EQ(t.source, path.string() + ":3");
  EXPECT_EQ(t.label_index("green"), 2);
  EXPECT_EQ(t.label_index("blue"), -1);
}

TEST_F(TaskYaml, OmittedKeysTakeTheDocumentedDefaults) {
  const auto tasks = navee::load_tasks(write_text(dir / "a.yaml", minimal_task()));
  ASSERT_EQ(tasks.size(), 1u);
  const TaskDefinition& t = tasks[0];
  EXPECT_EQ(t.description, "");
  EXPECT_EQ(t.scoring, ScoringMode::FirstToken);
  EXPECT_EQ(t.crop.mode, CropPolicy::Mode::Frame);
  EXPECT_DOUBLE_EQ(t.crop.margin, 0.2);
  EXPECT_EQ(t.crop.min_size, 0);
  EXPECT_EQ(t.max_answer_tokens, 8);
  EXPECT_EQ(t.labels[0].name, "on");
  EXPECT_EQ(t.labels[0].answers, (std::vector<std::string>{"Yes", "yes"}));
}

TEST_F(TaskYaml, CropShorthandAndBoxDefaults) {
  const auto tasks = navee::load_tasks(write_text(dir / "a.yaml", minimal_task("a") + "    crop: box\n" +
                                                                      minimal_task("b").substr(7) + "    crop: frame\n" +
                                                                      minimal_task("c").substr(7) + "    crop: {mode: box}\n"));
  ASSERT_EQ(tasks.size(), 3u);
  EXPECT_EQ(tasks[0].crop.mode, CropPolicy::Mode::Box);
  EXPECT_DOUBLE_EQ(tasks[0].crop.margin, 0.2);
  EXPECT_EQ(tasks[1].crop.mode, CropPolicy::Mode::Frame);
  EXPECT_EQ(tasks[2].crop.mode, CropPolicy::Mode::Box);
  EXPECT_EQ(tasks[2].crop.min_size, 0);
  EXPECT_EQ(tasks[1].source, (dir / "a.yaml").string() + ":8");
}

TEST_F(TaskYaml, AFolderReadsItsYamlFilesInNameOrder) {
  std::filesystem::create_directories(dir / "tasks");
  write_text(dir / "tasks" / "b.yaml", minimal_task("from_b"));
  write_text(dir / "tasks" / "a.yaml", minimal_task("from_a"));
  write_text(dir / "tasks" / "notes.txt", "not a task file");
  write_text(dir / "tasks" / "c.yaml.bak", "tasks: [broken");
  const auto tasks = navee::load_tasks(dir / "tasks");
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks[0].id, "from_a");
  EXPECT_EQ(tasks[1].id, "from_b");
}

TEST_F(TaskYaml, FilesAndFoldersTogether) {
  std::filesystem::create_directories(dir / "more");
  write_text(dir / "more" / "x.yaml", minimal_task("x"));
  const std::vector<std::filesystem::path> paths{write_text(dir / "first.yaml", minimal_task("first")), dir / "more"};
  const auto tasks = navee::load_tasks(paths);
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks[0].id, "first");
  EXPECT_EQ(tasks[1].id, "x");
  EXPECT_EQ(&navee::find_task(tasks, "x"), &tasks[1]);
}

TEST_F(TaskYaml, FindTaskNamesTheKnownIds) {
  const auto tasks = navee::load_tasks(write_text(dir / "a.yaml", minimal_task("alpha") + minimal_task("beta").substr(7)));
  try {
    navee::find_task(tasks, "gamma");
    FAIL() << "expected an error";
  } catch (const navee::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("gamma"), std::string::npos) << m;
    EXPECT_NE(m.find("alpha, beta"), std::string::npos) << m;
  }
}

// ---- errors: structure and keys ----------------------------------------------------------------------

TEST_F(TaskYaml, UnknownKeysAreNamedWithTheirLine) {
  expect_error(minimal_task() + "    colour: red\n", 7, {"tasks[0] (light)", "unknown key 'colour'", "question"});
  expect_error("version: 1\n" + minimal_task(), 1, {"unknown key 'version'"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels:\n      - {name: a, answers: [A], weight: 2}\n"
               "      - {name: b, answers: [B]}\n",
               5, {"tasks[0] (t).labels[0]", "unknown key 'weight'"});
  expect_error(minimal_task() + "    crop: {mode: box, padding: 3}\n", 7, {"crop", "unknown key 'padding'"});
}

TEST_F(TaskYaml, AKeyGivenTwiceIsAnError) {
  expect_error(minimal_task() + "    question: \"again?\"\n", 7, {"key 'question' is given twice"});
}

TEST_F(TaskYaml, MissingRequiredKeys) {
  expect_error("tasks:\n  - question: q\n    labels: [{name: a, answers: [A]}, {name: b, answers: [B]}]\n", 2,
               {"tasks[0]", "missing required key 'id'"});
  expect_error("tasks:\n  - id: t\n    labels: [{name: a, answers: [A]}, {name: b, answers: [B]}]\n", 2,
               {"tasks[0] (t)", "missing required key 'question'"});
  expect_error("tasks:\n  - id: t\n    question: q\n", 2, {"tasks[0] (t)", "missing required key 'labels'"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels: [{name: a}, {name: b, answers: [B]}]\n", 4,
               {"labels[0] (a)", "missing required key 'answers'"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels: [{answers: [A]}, {name: b, answers: [B]}]\n", 4,
               {"labels[0]", "missing required key 'name'"});
  expect_error("other: 1\n", 1, {"unknown key 'other'"});
  expect_error("- id: t\n", 1, {"<top level>", "expected a map with the key tasks"});
  expect_error("tasks: []\n", 1, {"tasks", "non-empty list of tasks"});
}

TEST_F(TaskYaml, EmptyStringsAndEmptyAnswerLists) {
  expect_error("tasks:\n  - id: t\n    question: \"  \"\n    labels: [{name: a, answers: [A]}, {name: b, answers: [B]}]\n",
               3, {"question", "expected a non-empty string"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels:\n      - {name: a, answers: []}\n"
               "      - {name: b, answers: [B]}\n",
               5, {"labels[0] (a).answers", "non-empty list of answer strings"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels:\n      - {name: a, answers: [A]}\n"
               "      - {name: b, answers: [B, \"\"]}\n",
               6, {"labels[1] (b).answers[1]", "expected a non-empty string"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels:\n      - {name: a, answers: [~]}\n"
               "      - {name: b, answers: [B]}\n",
               5, {"answers[0]", "expected a non-empty string"});
  expect_error("tasks:\n  - id: \"\"\n    question: q\n    labels: [{name: a, answers: [A]}, {name: b, answers: [B]}]\n",
               2, {"id", "expected a non-empty name"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels:\n      - {name: a, answers: [\" A\"]}\n"
               "      - {name: b, answers: [B]}\n",
               5, {"answers[0]", "leading or trailing whitespace"});
}

TEST_F(TaskYaml, NamesMustBeSnakeCase) {
  expect_error("tasks:\n  - id: Traffic Light\n    question: q\n    labels: [{name: a, answers: [A]}, {name: b, answers: [B]}]\n",
               2, {"id", "snake_case", "Traffic Light"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels:\n      - {name: a, answers: [A]}\n"
               "      - {name: B-2, answers: [B]}\n",
               6, {"labels[1].name", "snake_case"});
}

TEST_F(TaskYaml, DuplicateTaskIdsInOneFile) {
  expect_error(minimal_task("same") + minimal_task("same").substr(7), 7, {"id", "task 'same' is defined twice", ":2)"});
}

TEST_F(TaskYaml, DuplicateTaskIdsAcrossFilesNameBothFiles) {
  const auto a = write_text(dir / "a.yaml", minimal_task("same"));
  const auto b = write_text(dir / "b.yaml", "# another file\n" + minimal_task("same"));
  const std::vector<std::filesystem::path> paths{a, b};
  try {
    navee::load_tasks(paths);
    FAIL() << "expected an error";
  } catch (const navee::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(b.string() + ":3"), std::string::npos) << m;
    EXPECT_NE(m.find(a.string() + ":2"), std::string::npos) << m;
    EXPECT_NE(m.find("'same' is defined twice"), std::string::npos) << m;
  }
  // The same for a folder holding both.
  const std::string m = load_error(dir.path());
  EXPECT_NE(m.find("'same' is defined twice"), std::string::npos) << m;
}

TEST_F(TaskYaml, DuplicateLabelsAndAnswers) {
  expect_error("tasks:\n  - id: t\n    question: q\n    labels:\n      - {name: a, answers: [A]}\n"
               "      - {name: a, answers: [B]}\n",
               6, {"labels[1]", "label 'a' is defined twice"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels:\n      - {name: a, answers: [A, A]}\n"
               "      - {name: b, answers: [B]}\n",
               5, {"answers[1]", "answer 'A' is listed twice"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels:\n      - {name: a, answers: [Yes]}\n"
               "      - {name: b, answers: [No, yes]}\n",
               6, {"labels[1] (b).answers[1]", "answer 'yes' of label 'b' is also an answer of label 'a'"});
}

TEST_F(TaskYaml, FewerThanTwoLabels) {
  expect_error("tasks:\n  - id: t\n    question: q\n    labels:\n      - {name: a, answers: [A]}\n", 5,
               {"labels", "at least 2 labels, got 1"});
  expect_error("tasks:\n  - id: t\n    question: q\n    labels: {name: a, answers: [A]}\n", 4,
               {"labels", "expected a list of labels"});
}

// ---- errors: values ------------------------------------------------------------------------------------

TEST_F(TaskYaml, UnknownScoringMode) {
  expect_error(minimal_task() + "    scoring: first_token\n", 7,
               {"scoring", "unknown scoring mode 'first_token'", "first-token, sequence or generate"});
}

TEST_F(TaskYaml, UnknownCropMode) {
  expect_error(minimal_task() + "    crop: {mode: object}\n", 7, {"crop.mode", "unknown crop mode 'object'"});
  expect_error(minimal_task() + "    crop: whole\n", 7, {"crop", "unknown crop mode 'whole'"});
  expect_error(minimal_task() + "    crop: {margin: 0.1}\n", 7, {"crop", "missing required key 'mode'"});
}

TEST_F(TaskYaml, NegativeOrNonNumericMargin) {
  expect_error(minimal_task() + "    crop: {mode: box, margin: -0.1}\n", 7, {"crop.margin", "expected a number >= 0"});
  expect_error(minimal_task() + "    crop: {mode: box, margin: wide}\n", 7, {"crop.margin", "'wide'"});
  expect_error(minimal_task() + "    crop: {mode: box, margin: .nan}\n", 7, {"crop.margin", "expected a number >= 0"});
}

TEST_F(TaskYaml, NegativeMinSize) {
  expect_error(minimal_task() + "    crop: {mode: box, min_size: -1}\n", 7, {"crop.min_size", "got -1"});
  expect_error(minimal_task() + "    crop: {mode: box, min_size: 2.5}\n", 7, {"crop.min_size", "expected an integer"});
}

TEST_F(TaskYaml, BoxSettingsOnAFrameCrop) {
  expect_error(minimal_task() + "    crop: {mode: frame, margin: 0.3}\n", 7, {"crop.margin", "only to mode: box"});
}

TEST_F(TaskYaml, MaxAnswerTokensOutOfRange) {
  expect_error(minimal_task() + "    max_answer_tokens: 0\n", 7, {"max_answer_tokens", "got 0"});
  expect_error(minimal_task() + "    max_answer_tokens: 100000\n", 7, {"max_answer_tokens", "got 100000"});
  expect_error(minimal_task() + "    max_answer_tokens: many\n", 7, {"max_answer_tokens", "expected an integer"});
}

TEST_F(TaskYaml, InvalidYamlNamesTheLine) {
  expect_error("tasks:\n  - id: t\n    question: q: r\n", 3, {"invalid YAML"});
  expect_error("tasks:\n  - id: t\n    question: \"a\" b\n", 3, {"invalid YAML"});
  expect_error("tasks:\n  - id: [t\n", 0, {"invalid YAML"});
}

TEST_F(TaskYaml, MissingFilesAndEmptyFolders) {
  EXPECT_NE(load_error(dir / "nope.yaml").find("no such task file or folder"), std::string::npos);
  std::filesystem::create_directories(dir / "empty");
  EXPECT_NE(load_error(dir / "empty").find("holds no *.yaml task files"), std::string::npos);
  EXPECT_THROW(navee::load_tasks(std::span<const std::filesystem::path>{}), navee::Error);
}

TEST_F(TaskYaml, GarbageNeverCrashes) {
  // Binary noise, deep nesting and odd node kinds must all end in navee::Error, nothing else.
  const std::vector<std::string> inputs{
      std::string("\x00\xff\xfe tasks", 9), "tasks: 3\n", "tasks: [1, 2]\n", "tasks:\n  - [a, b]\n",
      "tasks:\n  - {id: t, question: [q], labels: []}\n", std::string(200, '[') + std::string(200, ']'),
      "tasks:\n  - id: t\n    question: q\n    labels: [{name: a, answers: A}, {name: b, answers: [B]}]\n",
      "tasks:\n  - id: t\n    question: q\n    labels: [a, b]\n", "? [complex, key]\n: 1\n", ""};
  for (size_t i = 0; i < inputs.size(); ++i) {
    write_text(dir / "g.yaml", inputs[i]);
    EXPECT_THROW(navee::load_tasks(dir / "g.yaml"), navee::Error) << "input " << i;
  }
}

}  // namespace
