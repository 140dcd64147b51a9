// The profiler against the definition of exit at K: the lens it records after block K-1 must be what the
// model truncated to K blocks predicts, for each scoring mode; and results must not depend on record order,
// prefix reuse, threads, sharding or resuming.

#include "support/error_text.hpp"
#include "support/profiling_fixture.hpp"

#include <navee/ee/crop.hpp>
#include <navee/ee/profiler.hpp>
#include <navee/ee/task.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/multimodal.hpp>
#include <navee/model/tokenizer.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace navee {
namespace {

using test::shared_path;

struct Fixture {
  test::TempDir dir;
  std::vector<TaskDefinition> tasks;
  Manifest manifest;

  explicit Fixture(int n_records) {
    test::write_text(dir / "tasks.yaml", test::kProfilerTasksYaml);
    test::write_text(dir / "manifest.jsonl", test::profiler_manifest_jsonl(n_records));
    tasks = load_tasks(dir / "tasks.yaml");
    manifest = load_manifest(dir / "manifest.jsonl");
  }
  ProfilerSetup setup(int threads = 2) const {
    ProfilerSetup s;
    s.model_path = shared_path(test::kTextModel);
    s.mmproj_path = shared_path(test::kMmproj15);
    s.tasks = tasks;
    s.n_threads = threads;
    return s;
  }
};

#define REQUIRE_FIXTURES()                    \
  NAVEE_REQUIRE_SHARED(test::kTextModel);     \
  NAVEE_REQUIRE_SHARED(test::kMmproj15);      \
  NAVEE_REQUIRE_SHARED("fixtures/images/tile336.png")

// The reference: a session holding only K blocks over the same prompt, full logits at the answer position.
struct Reference {
  std::shared_ptr<const LlamaModel> model = LlamaModel::load(shared_path(test::kTextModel));
  std::shared_ptr<const ClipVisionModel> clip = ClipVisionModel::load(shared_path(test::kMmproj15));
  Tokenizer tokenizer = Tokenizer::from_gguf(model->file());

  std::vector<float> logits_at_exit(const TaskDefinition& t, const ImageRGB8& view, int k,
                                    std::span<const int32_t> continuation = {}) {
    SessionOptions so;
    so.max_depth = k;
    so.n_ctx = 2048;
    DecoderSession s(model, so);
    const ImageEmbedding e = embed_image(*clip, view, {}, s.pool());
    const auto chunks = tokenize_prompt(tokenizer, apply_prompt_template(PromptTemplate::Vicuna, t.question, true));
    const ImageEmbedding* images[] = {&e};
    auto logits = eval_prompt(s, chunks, images);
    for (int32_t tok : continuation) logits = s.eval_tokens(std::span<const int32_t>(&tok, 1));
    return logits;
  }
};

double log_softmax_at(const std::vector<float>& logits, int32_t tok) {
  const float m = *std::max_element(logits.begin(), logits.end());
  double s = 0;
  for (float v : logits) s += std::exp(static_cast<double>(v - m));
  return static_cast<double>(logits[static_cast<size_t>(tok)] - m) - std::log(s);
}

TEST(Profiler, RecordsInShardCountsTheShardsMembersUpToTheLimit) {
  for (int64_t n : {0, 1, 7, 12})
    for (int count : {1, 2, 3, 5})
      for (int index = 0; index < count; ++index)
        for (int64_t limit : {0, 1, 2, 100}) {
          int64_t want = 0;
          for (int64_t i = 0; i < n; ++i) want += i % count == index ? 1 : 0;
          if (limit > 0) want = std::min(want, limit);
          EXPECT_EQ(records_in_shard(n, {index, count}, limit), want) << n << " " << index << "/" << count << " " << limit;
        }
}

TEST(Profiler, FirstTokenLensAtEveryExitIsTheTruncatedModel) {
  REQUIRE_FIXTURES();
  Fixture f(1);
  Profiler profiler(f.setup());
  const auto& rec = f.manifest.records[0];
  ASSERT_EQ(rec.task, "pedestrian");
  const SampleResult s = profiler.profile_record(rec, 0);
  const int L = profiler.n_layers();
  ASSERT_EQ(L, 8);
  ASSERT_EQ(s.predicted.size(), 8u);
  ASSERT_EQ(s.label_probs.size(), 16u);

  Reference ref;
  const TaskDefinition& t = find_task(f.tasks, "pedestrian");
  const LabelForms forms = tokenize_labels(t, ref.tokenizer);
  const ImageRGB8 image = decode_image_file(rec.image);
  for (int k : {1, 4, 8}) {
    const auto logits = ref.logits_at_exit(t, image, k);
    std::vector<float> form_logits;
    for (int32_t tok : forms.first_tokens) form_logits.push_back(logits[static_cast<size_t>(tok)]);
    const auto want = label_probabilities(forms, form_logits);
    for (size_t l = 0; l < want.size(); ++l)
      EXPECT_NEAR(s.label_probs[static_cast<size_t>(k - 1) * 2 + l], want[l], 1e-4) << "exit " << k << " label " << l;
    EXPECT_EQ(s.predicted[static_cast<size_t>(k - 1)], argmax_label(want)) << "exit " << k;
  }
  for (int l = 0; l < L; ++l) EXPECT_NEAR(s.label_probs[static_cast<size_t>(l) * 2] + s.label_probs[static_cast<size_t>(l) * 2 + 1], 1.0, 1e-5);
}

TEST(Profiler, SequenceScoringIsTeacherForcedLogProbabilityAtTheExit) {
  REQUIRE_FIXTURES();
  Fixture f(3);
  Profiler profiler(f.setup());
  const auto& rec = f.manifest.records[2];
  ASSERT_EQ(rec.task, "light");
  const SampleResult s = profiler.profile_record(rec, 2);

  Reference ref;
  const TaskDefinition& t = find_task(f.tasks, "light");
  const LabelForms forms = tokenize_labels(t, ref.tokenizer);
  ASSERT_GT(forms.tokens[1].size(), 1u) << "'red light' should be several tokens";
  const ImageRGB8 view = crop_for_task(t, rec.box, decode_image_file(rec.image));
  for (int k : {2, 8}) {
    std::vector<float> scores;
    for (const auto& toks : forms.tokens) {
      double lp = 0;
      for (size_t j = 0; j < toks.size(); ++j) {
        const auto logits = ref.logits_at_exit(t, view, k, std::span<const int32_t>(toks.data(), j));
        lp += log_softmax_at(logits, toks[j]);
      }
      scores.push_back(static_cast<float>(lp));
    }
    const auto want = label_probabilities(forms, scores);
    for (size_t l = 0; l < want.size(); ++l)
      EXPECT_NEAR(s.label_probs[static_cast<size_t>(k - 1) * 3 + l], want[l], 1e-4) << "exit " << k << " label " << l;
  }
}

TEST(Profiler, GenerateScoringMatchesTheGreedyAnswerOfTheTruncatedModel) {
  REQUIRE_FIXTURES();
  Fixture f(4);
  Profiler profiler(f.setup());
  const auto& rec = f.manifest.records[3];
  ASSERT_EQ(rec.task, "colour");
  const SampleResult s = profiler.profile_record(rec, 3);
  EXPECT_TRUE(s.label_probs.empty());

  Reference ref;
  const TaskDefinition& t = find_task(f.tasks, "colour");
  const ImageRGB8 image = decode_image_file(rec.image);
  for (int k : {3, 8}) {
    std::vector<int32_t> answer;
    for (int i = 0; i < t.max_answer_tokens; ++i) {
      const auto logits = ref.logits_at_exit(t, image, k, answer);
      const auto next = static_cast<int32_t>(std::max_element(logits.begin(), logits.end()) - logits.begin());
      if (next == ref.tokenizer.eos_id()) break;
      answer.push_back(next);
    }
    EXPECT_EQ(s.predicted[static_cast<size_t>(k - 1)], match_generated_answer(t, ref.tokenizer.decode(answer)))
        << "exit " << k << ": '" << ref.tokenizer.decode(answer) << "'";
  }
}

TEST(Profiler, ResultsDoNotDependOnOrderPrefixReuseOrThreads) {
  REQUIRE_FIXTURES();
  Fixture f(8);
  Profiler together(f.setup(2));
  const Profile whole = together.run(f.manifest, {});
  ASSERT_EQ(whole.samples.size(), 8u);
  Profiler single_thread(f.setup(1));
  for (int64_t i = static_cast<int64_t>(f.manifest.records.size()) - 1; i >= 0; --i) {
    const SampleResult s = single_thread.profile_record(f.manifest.records[static_cast<size_t>(i)], i);
    EXPECT_EQ(s, whole.samples[static_cast<size_t>(i)]) << "record " << i;
  }
}

TEST(Profiler, ShardsMergeToTheWholeRun) {
  REQUIRE_FIXTURES();
  Fixture f(7);
  Profiler profiler(f.setup());
  const Profile whole = profiler.run(f.manifest, {});
  std::vector<Profile> parts;
  for (int i = 0; i < 3; ++i) {
    ProfileRunOptions o;
    o.shard = {i, 3};
    parts.push_back(profiler.run(f.manifest, o));
    for (const auto& s : parts.back().samples) EXPECT_EQ(s.index % 3, i);
  }
  EXPECT_EQ(merge_profiles(parts).samples, whole.samples);
}

TEST(Profiler, ResumeFromACheckpointEndsWithTheIdenticalProfile) {
  REQUIRE_FIXTURES();
  Fixture f(6);
  Profiler profiler(f.setup());
  const Profile whole = profiler.run(f.manifest, {});

  ProfileRunOptions first;
  first.checkpoint = f.dir / "cp.json";
  first.checkpoint_interval_s = 0;  // after every sample
  first.limit = 2;
  (void)profiler.run(f.manifest, first);
  ASSERT_TRUE(std::filesystem::exists(first.checkpoint));
  EXPECT_EQ(load_profile(first.checkpoint.string()).samples.size(), 2u);

  ProfileRunOptions rest;
  rest.checkpoint = first.checkpoint;
  rest.resume = true;
  EXPECT_EQ(profiler.run(f.manifest, rest), whole);
}

TEST(Profiler, StopRequestWritesTheCheckpointAndSaysHowToResume) {
  REQUIRE_FIXTURES();
  Fixture f(3);
  Profiler profiler(f.setup());
  std::atomic<bool> stop{true};
  ProfileRunOptions o;
  o.checkpoint = f.dir / "cp.json";
  o.stop = &stop;
  try {
    (void)profiler.run(f.manifest, o);
    FAIL() << "expected ProfileInterrupted";
  } catch (const ProfileInterrupted& e) {
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::exists(o.checkpoint));
}

TEST(Profiler, RefusesACheckpointOfAnotherManifest) {
  REQUIRE_FIXTURES();
  Fixture f(3);
  Profiler profiler(f.setup());
  ProfileRunOptions o;
  o.checkpoint = f.dir / "cp.json";
  o.checkpoint_interval_s = 0;
  (void)profiler.run(f.manifest, o);
  Fixture other(4);
  o.resume = true;
  const std::string what = test::error_of([&] { (void)profiler.run(other.manifest, o); });
  EXPECT_NE(what.find("manifest"), std::string::npos) << what;
}

TEST(Profiler, BoxTaskWithoutABoxNamesTheRecord) {
  REQUIRE_FIXTURES();
  Fixture f(1);
  Profiler profiler(f.setup());
  ManifestRecord r = f.manifest.records[0];
  r.task = "light";
  r.label = "red";
  r.id = "no-box";
  r.box.reset();
  const std::string what = test::error_of([&] { (void)profiler.profile_record(r, 0); });
  EXPECT_NE(what.find("no-box"), std::string::npos) << what;
  EXPECT_NE(what.find("box"), std::string::npos) << what;
}

TEST(Profiler, ABadImageMidRunKeepsTheWorkDoneInTheCheckpoint) {
  REQUIRE_FIXTURES();
  Fixture f(6);
  const auto broken = f.dir / "broken.png";
  test::write_text(broken, "\x89PNG\r\n\x1a\n this is not a PNG");
  f.manifest.records[3].image = broken;
  Profiler profiler(f.setup());
  ProfileRunOptions o;
  o.checkpoint = f.dir / "cp.json";
  o.checkpoint_interval_s = 1e9;  // only the failure writes it
  const std::string what = test::error_of([&] { (void)profiler.run(f.manifest, o); });
  EXPECT_NE(what.find("r3"), std::string::npos) << what;
  EXPECT_NE(what.find("--resume"), std::string::npos) << what;
  EXPECT_EQ(load_profile(o.checkpoint.string()).samples.size(), 3u);
}

}  // namespace
}  // namespace navee
