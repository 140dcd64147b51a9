// The embedded driving VLM (data/models/, docs/model.md) on a fresh held-out set of generated scenes, run
// through navee exactly as `make demo` runs it: its full-depth accuracy per task stays above the floors
// measured when it was committed (a regression in the engine, the preprocessing or the files shows here),
// and its layer-wise profile gives task-dependent exits (what Nav-EE is about).

#include "support/run_command.hpp"
#include "support/source_tree.hpp"
#include "support/temp_dir.hpp"

#include <navee/ee/profiler.hpp>
#include <navee/ee/selection.hpp>
#include <navee/ee/task.hpp>
#include <navee/io/manifest.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

namespace navee {
namespace {

namespace fs = std::filesystem;

const fs::path kModel = test::source_dir() / "data/models/navee-drive-vlm.gguf";
const fs::path kMmproj = test::source_dir() / "data/models/navee-drive-vlm-mmproj.gguf";

// Full-depth accuracy floors per task on this (deterministic) set: what the committed model scored on it
// when it was committed (light 44/44, pedestrian 24/24, cyclist 19/20, vehicle 35/36, animal 33/36), less
// about two records' worth, so that a rounding change flipping a near-tie does not fail it while a broken
// engine, crop or preprocessing (chance level: 25% / 50%) does. The frame-level tasks waymo_person and
// waymo_vehicle are not learnt at this model's 112x112 tile (docs/model.md: 51% and 59% held out, a
// person 5-8 pixels tall): they get no floor; the test only checks that the set has records of them.
const std::map<std::string, double> kFloors = {
    {"traffic_light_state", 0.93}, {"pedestrian", 0.90}, {"cyclist", 0.85}, {"vehicle", 0.90}, {"animal", 0.85},
};

class EmbeddedModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    // A seed the trainer never saw (it trains on seed 1 and evaluates on 1000003).
    const auto gen = test::run_program(fs::path(NAVEE_BINARY_DIR) / "bin" / "navee-demo-scenes",
                                       {"--out", dir_->path().string(), "--frames", "24", "--seed", "424242"});
    ASSERT_EQ(gen.exit_code, 0) << gen.out;
    ProfilerSetup setup;
    setup.model_path = kModel;
    setup.mmproj_path = kMmproj;
    setup.tasks = load_tasks(test::source_dir() / "config/tasks");
    setup.n_threads = 2;
    Profiler profiler(setup);
    const Manifest manifest = load_manifest(dir_->path() / "manifest.jsonl");
    profile_ = new Profile(profiler.run(manifest, {}));
  }
  static void TearDownTestSuite() {
    delete profile_;
    delete dir_;
  }
  static test::TempDir* dir_;
  static Profile* profile_;
};
test::TempDir* EmbeddedModel::dir_ = nullptr;
Profile* EmbeddedModel::profile_ = nullptr;

TEST_F(EmbeddedModel, FullDepthAccuracyPerTaskAboveItsFloor) {
  ASSERT_NE(profile_, nullptr);
  std::map<std::string, std::pair<int, int>> tally;  // task -> correct, total
  for (const SampleResult& s : profile_->samples) {
    auto& [correct, total] = tally[s.task];
    correct += s.predicted.back() == s.label;
    ++total;
  }
  for (const char* task : {"waymo_person", "waymo_vehicle"})
    EXPECT_TRUE(tally.count(task)) << "no records of " << task << " in the generated set";
  for (const auto& [task, floor] : kFloors) {
    ASSERT_TRUE(tally.count(task)) << "no records of " << task << " in the generated set";
    const auto [correct, total] = tally[task];
    EXPECT_GE(static_cast<double>(correct) / total, floor) << task << ": " << correct << "/" << total;
  }
}

TEST_F(EmbeddedModel, ProfileGivesTaskDependentExits) {
  ASSERT_NE(profile_, nullptr);
  std::set<int> exits;
  std::string seen;
  for (const ProfileTask& t : profile_->tasks) {
    SelectionOptions o;
    o.policy = SelectionPolicy::Paper;
    const SelectionResult r = select_exit(*profile_, t.id, o);
    exits.insert(r.exit_layer);
    seen += t.id + "@" + std::to_string(r.exit_layer) + " ";
  }
  EXPECT_GE(exits.size(), 2u) << "every task exits at the same layer: " << seen;
}

}  // namespace
}  // namespace navee
