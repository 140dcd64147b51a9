// Shared multi-task inference on the tiny LLaVA fixtures: one vision pass per view and one prefill of the
// system text and image rows give each task exactly the label probabilities of a separate run at its exit
// (bit for bit: the same blocks on the same inputs), across frames and thread counts; confidence
// escalation continues deeper to what a run at the deeper exit gives.

#include "support/profiling_fixture.hpp"

#include <navee/core/error.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/model/multimodal.hpp>
#include <navee/runtime/multi_task.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace navee::runtime {
namespace {

constexpr const char* kMmproj16 = "fixtures/models/tiny-llava16-mmproj-f16.gguf";

// The profiler's three tasks (one per scoring mode; `light` crops to a box) and a second frame question.
std::string tasks_yaml() {
  return std::string(test::kProfilerTasksYaml) + R"(  - id: vehicle_ahead
    question: "Is there a vehicle ahead? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes"]}
      - {name: "no", answers: ["No"]}
)";
}

class MultiTask : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* f : {test::kTextModel, kMmproj16, "fixtures/images/road1280x720.png", "fixtures/images/tile336.png"})
      if (!std::filesystem::exists(test::shared_path(f)))
        GTEST_SKIP() << "shared data not found: " << test::shared_path(f) << " (clone ../shared beside the project)";
    test::write_text(dir_ / "tasks.yaml", tasks_yaml());
    tasks_ = load_tasks(dir_ / "tasks.yaml");
    model_ = LlamaModel::load(test::shared_path(test::kTextModel));
    clip_ = ClipVisionModel::load(test::shared_path(kMmproj16));
    road_ = decode_image_file(test::shared_path("fixtures/images/road1280x720.png"));
    tile_ = decode_image_file(test::shared_path("fixtures/images/tile336.png"));
  }
  std::unique_ptr<MultiTaskRunner> runner(double tau = 0, int step = 0, int threads = 2) {
    MultiTaskOptions o;
    o.n_threads = threads;
    o.confidence_tau = tau;
    o.escalation_step = step;
    return std::make_unique<MultiTaskRunner>(model_, clip_, tasks_, o);
  }
  // Five requests over three views: the frame (two first-token tasks and a generate task) and two boxes.
  std::vector<TaskRequest> requests() const {
    return {{"pedestrian", 3, std::nullopt, "", ""},
            {"light", 2, BoundingBox{400, 100, 40, 90}, "", ""},
            {"vehicle_ahead", 6, std::nullopt, "", ""},
            {"colour", 4, std::nullopt, "", ""},
            {"light", 5, BoundingBox{900, 60, 30, 80}, "", ""}};
  }
  static void expect_same(const MultiTaskOutput& a, const MultiTaskOutput& b, const std::string& what) {
    ASSERT_EQ(a.tasks.size(), b.tasks.size()) << what;
    for (size_t i = 0; i < a.tasks.size(); ++i) {
      EXPECT_EQ(a.tasks[i].task, b.tasks[i].task) << what;
      EXPECT_EQ(a.tasks[i].exit_layer, b.tasks[i].exit_layer) << what << " " << a.tasks[i].task;
      EXPECT_EQ(a.tasks[i].label, b.tasks[i].label) << what << " " << a.tasks[i].task;
      EXPECT_EQ(a.tasks[i].probs, b.tasks[i].probs) << what << " " << a.tasks[i].task << " (bit for bit)";
    }
  }
  test::TempDir dir_;
  std::vector<TaskDefinition> tasks_;
  std::shared_ptr<const LlamaModel> model_;
  std::shared_ptr<const ClipVisionModel> clip_;
  ImageRGB8 road_, tile_;
};

TEST_F(MultiTask, SharedRunGivesEveryTaskItsSeparateRunBitForBit) {
  auto r = runner();
  const auto req = requests();
  const MultiTaskOutput shared = r->run(road_, req);
  const MultiTaskOutput separate = r->run_separately(road_, req);
  expect_same(shared, separate, "shared vs separate");
  for (const auto& t : shared.tasks) {
    if (t.task != "colour") {  // generate scoring: random weights name no label
      EXPECT_FALSE(t.label.empty()) << t.task;
      double sum = 0;
      for (const auto& [label, p] : t.probs) sum += p;
      EXPECT_NEAR(sum, 1.0, 1e-5) << t.task;
    }
  }
  EXPECT_EQ(shared.deepest_exit, 6);
  // Vision once per view (3) instead of once per task (5): the separate runs must cost more vision.
  EXPECT_GT(separate.vision_ms, shared.vision_ms);
}

TEST_F(MultiTask, TheSystemTextKeptAcrossFramesChangesNothing) {
  auto r = runner();
  const auto req = requests();
  // A shallow frame first, then a deeper one on another image: the kept system text is deepened.
  const std::vector<TaskRequest> shallow = {{"pedestrian", 1, std::nullopt, "", ""}};
  r->run(tile_, shallow);
  const MultiTaskOutput second = r->run(road_, req);
  const MultiTaskOutput again = r->run(road_, req);
  const MultiTaskOutput separate = r->run_separately(road_, req);
  expect_same(second, separate, "after a shallow frame");
  expect_same(again, separate, "the same frame twice");
}

TEST_F(MultiTask, AgreesWithTheOnePromptPathAtTheExit) {
  // The independent path navee run takes: the whole prompt at exit K, full-vocabulary logits.
  auto r = runner();
  const std::vector<TaskRequest> req = {{"pedestrian", 4, std::nullopt, "", ""}};
  const MultiTaskOutput out = r->run(road_, req);
  const Tokenizer tok = Tokenizer::from_gguf(model_->file());
  const TaskDefinition& task = find_task(tasks_, "pedestrian");
  const auto chunks = tokenize_prompt(tok, apply_prompt_template(PromptTemplate::Vicuna, task.question, true));
  ThreadPool pool(2);
  const ImageEmbedding e = embed_image(*clip_, road_, {}, pool);
  const ImageEmbedding* images[] = {&e};
  SessionOptions so;
  so.n_ctx = 4096;
  so.max_depth = 4;
  DecoderSession s(model_, so);
  const auto logits = eval_prompt(s, chunks, images);
  const LabelForms forms = tokenize_labels(task, tok);
  std::vector<float> scores;
  for (int32_t t : forms.first_tokens) scores.push_back(logits[static_cast<size_t>(t)]);
  const auto p = label_probabilities(forms, scores);
  for (size_t l = 0; l < p.size(); ++l)
    EXPECT_NEAR(out.tasks[0].probs.at(task.labels[l].name), p[l], 1e-6) << task.labels[l].name;
}

TEST_F(MultiTask, ThreadCountChangesNoBit) {
  const auto req = requests();
  const MultiTaskOutput one = runner(0, 0, 1)->run(road_, req);
  const MultiTaskOutput three = runner(0, 0, 3)->run(road_, req);
  expect_same(one, three, "1 vs 3 threads");
}

TEST_F(MultiTask, EscalationContinuesDeeperToWhatTheDeeperExitGives) {
  // tau 1: no answer is ever confident enough, so every scored task escalates to L = 8.
  auto r = runner(1.0, 0);
  const auto req = requests();
  const MultiTaskOutput out = r->run(road_, req);
  std::vector<TaskRequest> at_full = req;
  for (auto& q : at_full) q.exit_layer = 8;
  const MultiTaskOutput full = runner()->run_separately(road_, at_full);
  ASSERT_EQ(out.tasks.size(), full.tasks.size());
  for (size_t i = 0; i < out.tasks.size(); ++i) {
    const TaskResult& t = out.tasks[i];
    if (t.task == "colour") {  // generate scoring has no probability to escalate on
      EXPECT_EQ(t.exit_layer, 4);
      EXPECT_TRUE(t.escalation_path.empty());
      EXPECT_EQ(t.fallback, "");
      continue;
    }
    EXPECT_EQ(t.planned_exit, req[i].exit_layer);
    EXPECT_EQ(t.exit_layer, 8) << t.task;
    EXPECT_EQ(t.escalation_path, (std::vector<int>{req[i].exit_layer, 8})) << t.task;
    EXPECT_EQ(t.fallback, "low_confidence");
    EXPECT_NE(t.fallback_reason.find("under tau 1.000"), std::string::npos) << t.fallback_reason;
    EXPECT_GT(t.escalation_ms, 0.0);
    EXPECT_EQ(t.probs, full.tasks[i].probs) << t.task << ": escalated vs a run at exit 8";
  }
  EXPECT_EQ(out.deepest_exit, 8);
}

TEST_F(MultiTask, EscalationInStepsStopsAtL) {
  auto r = runner(1.0, 2);
  const std::vector<TaskRequest> req = {{"pedestrian", 3, std::nullopt, "", ""}, {"vehicle_ahead", 2, std::nullopt, "", ""}};
  const MultiTaskOutput out = r->run(road_, req);
  EXPECT_EQ(out.tasks[0].escalation_path, (std::vector<int>{3, 5, 7, 8}));
  EXPECT_EQ(out.tasks[1].escalation_path, (std::vector<int>{2, 4, 6, 8}));
  std::vector<TaskRequest> at_full = req;
  for (auto& q : at_full) q.exit_layer = 8;
  const MultiTaskOutput full = runner()->run_separately(road_, at_full);
  EXPECT_EQ(out.tasks[0].probs, full.tasks[0].probs);
  EXPECT_EQ(out.tasks[1].probs, full.tasks[1].probs);
}

TEST_F(MultiTask, ConfidentAnswersDoNotEscalate) {
  // tau 0.01: every first-token answer over two labels has a top probability >= 0.5.
  auto r = runner(0.01, 0);
  const MultiTaskOutput out = r->run(road_, requests());
  for (const auto& t : out.tasks) {
    EXPECT_EQ(t.exit_layer, t.planned_exit) << t.task;
    EXPECT_TRUE(t.escalation_path.empty()) << t.task;
    EXPECT_EQ(t.fallback, "") << t.task;
  }
}

TEST_F(MultiTask, BadRequestsAreNamedErrors) {
  auto r = runner();
  const std::vector<TaskRequest> unknown = {{"nope", 2, std::nullopt, "", ""}};
  EXPECT_THROW(r->run(road_, unknown), Error);
  const std::vector<TaskRequest> too_deep = {{"pedestrian", 9, std::nullopt, "", ""}};
  try {
    r->run(road_, too_deep);
    FAIL() << "exit 9 of 8 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exit layer 9 is outside 1 .. 8"), std::string::npos) << e.what();
  }
  // The runner is still usable after an error.
  const MultiTaskOutput out = r->run(road_, requests());
  expect_same(out, r->run_separately(road_, requests()), "after errors");
}

}  // namespace
}  // namespace navee::runtime

namespace navee::runtime {
namespace {

TEST_F(MultiTask, SystemTextPreparedAheadIsUsedAndChangesNothing) {
  auto r = runner();
  r->run(tile_, std::vector<TaskRequest>{{"pedestrian", 1, std::nullopt, "", ""}});
  EXPECT_GT(r->prepare_system_text(8), 0.0);   // deepened from 1 to 8 between frames
  EXPECT_EQ(r->prepare_system_text(8), 0.0);   // already that deep
  EXPECT_EQ(r->prepare_system_text(3), 0.0);
  EXPECT_EQ(r->touched_depth(), 8);
  const auto req = requests();
  expect_same(r->run(road_, req), r->run_separately(road_, req), "after preparing the system text");
}

}  // namespace
}  // namespace navee::runtime
