// The task definitions shipped in config/tasks/: they load, define the paper's tasks with the labels the
// dataset importers produce, and pass the first-token check under the real LLaMA-2 vocabulary.

#include <navee/ee/task.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/tokenizer.hpp>

#include "support/fixture_paths.hpp"
#include "support/shared_data.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace {

using navee::CropPolicy;
using navee::ScoringMode;
using navee::TaskDefinition;

using navee::test::kTextModel;

// This file is tests/ee/<name>.cpp: the project root is two folders up.
std::filesystem::path shipped_tasks_dir() {
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "config" / "tasks";
}

std::vector<std::string> label_names(const TaskDefinition& t) {
  std::vector<std::string> names;
  for (const auto& l : t.labels) names.push_back(l.name);
  return names;
}

TEST(ShippedTasks, TheFolderDefinesThePapersTasks) {
  ASSERT_TRUE(std::filesystem::is_directory(shipped_tasks_dir())) << shipped_tasks_dir();
  const auto tasks = navee::load_tasks(shipped_tasks_dir());
  std::set<std::string> ids;
  for (const auto& t : tasks) ids.insert(t.id);
  EXPECT_EQ(ids, (std::set<std::string>{"pedestrian", "cyclist", "vehicle", "animal", "waymo_person", "waymo_vehicle",
                                        "traffic_light_state"}));
  for (const auto& t : tasks) {
    EXPECT_EQ(t.scoring, ScoringMode::FirstToken) << t.id;
    EXPECT_FALSE(t.description.empty()) << t.id;
  }
}

TEST(ShippedTasks, CodaAsksYesOrNoAboutEachObjectCrop) {
  const auto tasks = navee::load_tasks(shipped_tasks_dir() / "coda.yaml");
  ASSERT_EQ(tasks.size(), 4u);
  for (const auto& t : tasks) {
    EXPECT_EQ(label_names(t), (std::vector<std::string>{"yes", "no"})) << t.id;
    EXPECT_EQ(t.crop.mode, CropPolicy::Mode::Box) << t.id;
    EXPECT_GT(t.crop.margin, 0.0) << t.id;
    EXPECT_NE(t.question.find(t.id), std::string::npos) << t.id << ": the question should name what it asks about";
  }
}

TEST(ShippedTasks, WaymoAsksAboutTheWholeFrame) {
  const auto tasks = navee::load_tasks(shipped_tasks_dir() / "waymo.yaml");
  ASSERT_EQ(tasks.size(), 2u);
  for (const auto& t : tasks) {
    EXPECT_EQ(label_names(t), (std::vector<std::string>{"yes", "no"})) << t.id;
    EXPECT_EQ(t.crop.mode, CropPolicy::Mode::Frame) << t.id;
  }
}

TEST(ShippedTasks, BoschAsksForTheLightStateOnTheGrownBox) {
  const auto tasks = navee::load_tasks(shipped_tasks_dir() / "bosch.yaml");
  ASSERT_EQ(tasks.size(), 1u);
  const TaskDefinition& t = tasks[0];
  EXPECT_EQ(t.id, "traffic_light_state");
  EXPECT_EQ(label_names(t), (std::vector<std::string>{"red", "yellow", "green", "off"}));
  EXPECT_EQ(t.crop.mode, CropPolicy::Mode::Box);
  EXPECT_GT(t.crop.min_size, 0);  // lights are a few pixels wide
}

TEST(ShippedTasks, EveryTaskPassesTheFirstTokenCheckUnderLlama2) {
  NAVEE_REQUIRE_SHARED(kTextModel);
  const auto file = navee::gguf::Reader::open(navee::test::shared_path(kTextModel));
  const navee::Tokenizer tok = navee::Tokenizer::from_gguf(*file);
  for (const auto& t : navee::load_tasks(shipped_tasks_dir())) {
    navee::LabelForms forms;
    ASSERT_NO_THROW(forms = navee::tokenize_labels(t, tok)) << t.id;
    EXPECT_EQ(forms.n_labels, static_cast<int>(t.labels.size())) << t.id;
    // Every label keeps at least one form, and every answer string became one (none share a first token).
    std::set<int> labels(forms.label.begin(), forms.label.end());
    EXPECT_EQ(labels.size(), t.labels.size()) << t.id;
    size_t n_answers = 0;
    for (const auto& l : t.labels) n_answers += l.answers.size();
    EXPECT_EQ(forms.tokens.size(), n_answers) << t.id;
    EXPECT_EQ(std::set<int32_t>(forms.first_tokens.begin(), forms.first_tokens.end()).size(), n_answers) << t.id;
  }
}

}  // namespace
