// Profiles: per-layer counts, the JSON file (exact round trip, every validation), CSV, and merging shards
// into exactly what a single run gives.

#include "support/error_text.hpp"

#include <navee/core/error.hpp>
#include <navee/ee/profile.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <unistd.h>

namespace navee {
namespace {

using Json = nlohmann::ordered_json;

ModelIdentity tiny_model(int n_layers) {
  ModelIdentity m;
  m.model_path = "models/tiny.gguf";
  m.model_sha256 = std::string(64, 'a');
  m.mmproj_path = "models/tiny-mmproj.gguf";
  m.mmproj_sha256 = std::string(64, 'b');
  m.architecture = "llama";
  m.name = "tiny";
  m.n_layers = n_layers;
  return m;
}

// A whole run over `n_records` records: two tasks, pseudo-random predictions and probabilities (random
// float bit patterns, so the round trip is tested on values without short decimal forms).
Profile random_profile(int n_layers, int64_t n_records, uint32_t seed) {
  Profile p;
  p.model = tiny_model(n_layers);
  p.manifest_path = "data/manifest.jsonl";
  p.manifest_sha256 = std::string(64, 'c');
  p.prompt_template = "vicuna";
  p.tasks = {{"pedestrian", {"yes", "no"}, "first-token"}, {"traffic_light", {"red", "yellow", "green", "off"}, "sequence"}};
  p.n_layers = n_layers;
  p.records_total = n_records;
  p.shards = {{0, 1}};
  p.latency = {{1, 10.5, 20.25, 1.0 / 3.0}, {n_layers, 10.5, 0.1 + 0.2, 2.0 / 3.0}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int64_t i = 0; i < n_records; ++i) {
    if (i % 7 == 3) continue;  // records that did not make it into the profile (e.g. unreadable images)
    SampleResult s;
    s.index = i;
    s.id = "rec/" + std::to_string(i);
    const bool light = i % 2 == 1;
    s.task = light ? "traffic_light" : "pedestrian";
    const int n_labels = light ? 4 : 2;
    s.split = static_cast<Split>(rng() % 3);
    s.label = static_cast<int>(rng() % static_cast<uint32_t>(n_labels));
    for (int l = 0; l < n_layers; ++l) {
      s.predicted.push_back(static_cast<int>(rng() % static_cast<uint32_t>(n_labels + 1)) - 1);
      for (int j = 0; j < n_labels; ++j) s.label_probs.push_back(unit(rng));
    }
    p.samples.push_back(std::move(s));
  }
  return p;
}

using test::error_of;

// ---- counts ----

Profile crafted_profile() {
  Profile p;
  p.model = tiny_model(3);
  p.n_layers = 3;
  p.tasks = {{"cyclist", {"yes", "no"}, "first-token"}, {"animal", {"yes", "no"}, "generate"}};
  p.records_total = 5;
  p.shards = {{0, 1}};
  //            index id   task       split               label predicted     label_probs [layer][label]
  p.samples = {{0, "a", "cyclist", Split::Train, 0, {1, 0, 0}, {0.25f, 0.75f, 0.5f, 0.5f, 0.875f, 0.125f}},
               {1, "b", "cyclist", Split::Train, 1, {1, 1, 0}, {0.25f, 0.75f, 0.25f, 0.75f, 0.5f, 0.5f}},
               {2, "c", "cyclist", Split::Test, 1, {-1, 0, 1}, {0.5f, 0.5f, 0.5f, 0.5f, 0.0f, 1.0f}},
               {3, "d", "animal", Split::Train, 0, {0, 0, 0}, {}},
               {4, "e", "animal", Split::Calibration, 1, {0, -1, 1}, {}}};
  return p;
}

TEST(ProfileCounts, CountsCorrectPredictionsPerLayer) {
  const Profile p = crafted_profile();
  const LayerCounts train = count_layers(p, "cyclist", SplitSelection::Train);
  EXPECT_EQ(train.task, "cyclist");
  EXPECT_EQ(train.n, 2);
  EXPECT_EQ(train.correct, (std::vector<int64_t>{1, 2, 1}));
  EXPECT_DOUBLE_EQ(train.true_label_prob[0], 0.25 + 0.75);
  EXPECT_DOUBLE_EQ(train.true_label_prob[1], 0.5 + 0.75);
  EXPECT_DOUBLE_EQ(train.true_label_prob[2], 0.875 + 0.5);
  EXPECT_DOUBLE_EQ(train.accuracy(1), 0.5);
  EXPECT_DOUBLE_EQ(train.mean_confidence(3), (0.875 + 0.5) / 2);

  const LayerCounts all = count_layers(p, "cyclist", SplitSelection::All);
  EXPECT_EQ(all.n, 3);
  EXPECT_EQ(all.correct, (std::vector<int64_t>{1, 2, 2}));  // -1 (no answer) is wrong

  const LayerCounts test = count_layers(p, "cyclist", SplitSelection::Test);
  EXPECT_EQ(test.n, 1);
  EXPECT_DOUBLE_EQ(test.accuracy(3), 1.0);
  EXPECT_DOUBLE_EQ(test.mean_confidence(3), 1.0);
}

TEST(ProfileCounts, GenerateModeHasCountsWithoutConfidence) {
  const Profile p = crafted_profile();
  const LayerCounts c = count_layers(p, "animal", SplitSelection::All);
  EXPECT_EQ(c.n, 2);
  EXPECT_EQ(c.correct, (std::vector<int64_t>{1, 1, 2}));
  EXPECT_EQ(c.true_label_prob, (std::vector<double>{0, 0, 0}));
  const LayerCounts calib = count_layers(p, "animal", SplitSelection::Calibration);
  EXPECT_EQ(calib.n, 1);
  EXPECT_EQ(calib.correct, (std::vector<int64_t>{0, 0, 1}));
}

TEST(ProfileCounts, EmptySelectionHasZeroAccuracy) {
  const Profile p = crafted_profile();
  const LayerCounts c = count_layers(p, "cyclist", SplitSelection::Calibration);
  EXPECT_EQ(c.n, 0);
  EXPECT_EQ(c.accuracy(2), 0.0);
  EXPECT_EQ(c.mean_confidence(2), 0.0);
  EXPECT_NE(error_of([&] { (void)c.accuracy(4); }).find("outside 1..3"), std::string::npos);
  EXPECT_NE(error_of([&] { (void)c.accuracy(0); }).find("outside 1..3"), std::string::npos);
}

TEST(ProfileCounts, UnknownTaskNamesTheKnownOnes) {
  const Profile p = crafted_profile();
  const std::string e = error_of([&] { count_layers(p, "dog", SplitSelection::All); });
  EXPECT_NE(e.find("'dog'"), std::string::npos) << e;
  EXPECT_NE(e.find("cyclist, animal"), std::string::npos) << e;
  EXPECT_EQ(&find_profile_task(p, "animal"), &p.tasks[1]);
}

TEST(ProfileCounts, MalformedInMemorySampleIsAnError) {
  Profile p = crafted_profile();
  p.samples[1].predicted.pop_back();
  EXPECT_NE(error_of([&] { count_layers(p, "cyclist", SplitSelection::All); }).find("sample 1 ('b')"),
            std::string::npos);
  p = crafted_profile();
  p.samples[0].label = 2;
  EXPECT_NE(error_of([&] { count_layers(p, "cyclist", SplitSelection::All); }).find("label 2"), std::string::npos);
}

TEST(ProfileCounts, SplitSelection) {
  EXPECT_EQ(split_selection_name(SplitSelection::Calibration), "calibration");
  EXPECT_EQ(split_selection_name(SplitSelection::All), "all");
  EXPECT_TRUE(split_selected(SplitSelection::All, Split::Test));
  EXPECT_TRUE(split_selected(SplitSelection::Test, Split::Test));
  EXPECT_FALSE(split_selected(SplitSelection::Train, Split::Calibration));
}

// ---- JSON ----

TEST(ProfileJson, RoundTripIsExact) {
  const Profile p = random_profile(6, 60, 7);
  const std::string text = profile_to_json(p);
  const Profile back = profile_from_json(text, "mem.json");
  EXPECT_TRUE(back == p);
  EXPECT_EQ(profile_to_json(back), text);  // and the text is stable
}

TEST(ProfileJson, RoundTripKeepsExtremeFloats) {
  Profile p = random_profile(2, 4, 1);
  p.samples[0].label_probs = {std::numeric_limits<float>::denorm_min(), 1.0f, std::nextafter(1.0f, 0.0f),
                              std::numeric_limits<float>::min()};
  p.latency = {{1, 1e-300, 1.0 / 7.0, 123456789.123456789}};
  EXPECT_TRUE(profile_from_json(profile_to_json(p), "mem.json") == p);
}

TEST(ProfileJson, RoundTripIsExactForEveryKindOfFloat) {
  // 100k float bit patterns spread over [0, 1], subnormals included: each is written as the shortest
  // decimal that reads back as it, and must.
  Profile p = random_profile(100, 0, 1);
  p.tasks = {{"many", {}, "sequence"}};
  for (int j = 0; j < 100; ++j) p.tasks[0].labels.push_back(fmt::format("l{}", j));  // (GCC 12 warns falsely on "l" + to_string)
  p.records_total = 10;
  std::mt19937 rng(5);
  for (int i = 0; i < 10; ++i) {
    SampleResult s{i, fmt::format("r{}", i), "many", Split::Test, 0, std::vector<int>(100, 0), {}};
    for (int k = 0; k < 100 * 100; ++k) {
      const uint32_t bits = rng() % 0x3f800001u;  // 0 .. the bits of 1.0f
      float f;
      std::memcpy(&f, &bits, sizeof f);
      s.label_probs.push_back(f);
    }
    p.samples.push_back(std::move(s));
  }
  EXPECT_TRUE(profile_from_json(profile_to_json(p), "mem.json") == p);
}

TEST(ProfileJson, EmptyProfileRoundTrips) {
  Profile p = random_profile(3, 0, 1);
  p.latency.clear();
  EXPECT_TRUE(profile_from_json(profile_to_json(p), "mem.json") == p);
}

TEST(ProfileJson, SaveAndLoadFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("navee_profile_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "profile.json").string();
  const Profile p = random_profile(4, 20, 3);
  save_profile(path, p);
  EXPECT_TRUE(load_profile(path) == p);
  // Only the finished file is left beside it.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
  const std::string missing = (dir / "missing.json").string();
  EXPECT_NE(error_of([&] { load_profile(missing); }).find(missing), std::string::npos);
  std::filesystem::remove_all(dir);
}

// One edit of a valid profile's JSON, and what the error must mention.
struct BadProfile {
  std::string name;
  std::function<void(Json&)> edit;
  std::string expected;  // substring of the message (the source is checked for every case)
};

TEST(ProfileJson, EveryValidationNamesTheProblem) {
  const Profile good = random_profile(3, 12, 5);
  const std::vector<BadProfile> cases = {
      {"version", [](Json& j) { j["schema_version"] = 2; }, "schema_version: 2 is not supported"},
      {"no version", [](Json& j) { j.erase("schema_version"); }, "missing key 'schema_version'"},
      {"missing key", [](Json& j) { j.erase("tasks"); }, "missing key 'tasks'"},
      {"unknown key", [](Json& j) { j["extra"] = 1; }, "unknown key 'extra'"},
      {"model key", [](Json& j) { j["model"].erase("sha256"); }, "model: missing key 'sha256'"},
      {"layers vs model", [](Json& j) { j["model"]["n_layers"] = 4; }, "differs from model.n_layers = 4"},
      {"zero layers", [](Json& j) { j["n_layers"] = 0; }, "n_layers: 0 is outside 1.."},
      {"type", [](Json& j) { j["prompt_template"] = 3; }, "prompt_template: expected a string"},
      {"duplicate task", [](Json& j) { j["tasks"][1]["id"] = "pedestrian"; }, "tasks[1].id: task 'pedestrian' listed twice"},
      {"no labels", [](Json& j) { j["tasks"][0]["labels"] = Json::array(); }, "task 'pedestrian' has no labels"},
      {"duplicate label", [](Json& j) { j["tasks"][0]["labels"][1] = "yes"; }, "label 'yes' listed twice"},
      {"scoring", [](Json& j) { j["tasks"][0]["scoring"] = "vote"; }, "unknown scoring 'vote'"},
      {"no shards", [](Json& j) { j["shards"] = Json::array(); }, "shards: empty"},
      {"shard range", [](Json& j) { j["shards"][0]["index"] = 1; }, "shards[0].index: 1 is outside 0..0"},
      {"latency order", [](Json& j) { std::swap(j["latency"][0], j["latency"][1]); }, "expected increasing exit layers"},
      {"latency layer", [](Json& j) { j["latency"][1]["exit_layer"] = 4; }, "latency[1].exit_layer: 4 is outside 1..3"},
      {"latency sign", [](Json& j) { j["latency"][0]["decode_ms"] = -1.0; }, "latency[0].decode_ms: -1 is negative"},
      {"unknown task", [](Json& j) { j["samples"][2]["task"] = "dog"; }, "samples[2] (index 2, id 'rec/2').task: unknown task 'dog'"},
      {"split", [](Json& j) { j["samples"][0]["split"] = "dev"; }, "samples[0] (index 0, id 'rec/0').split: unknown split 'dev'"},
      {"label", [](Json& j) { j["samples"][0]["label"] = 2; }, "samples[0] (index 0, id 'rec/0').label: 2 is outside 0..1"},
      {"label type", [](Json& j) { j["samples"][0]["label"] = "yes"; }, ".label: expected an integer"},
      {"predicted size", [](Json& j) { j["samples"][1]["predicted"].erase(0); }, "samples[1] (index 1, id 'rec/1').predicted: 2 entries, expected n_layers = 3"},
      {"predicted range", [](Json& j) { j["samples"][0]["predicted"][2] = 5; }, "samples[0] (index 0, id 'rec/0').predicted[2]: 5 is outside -1..1"},
      {"probs rows", [](Json& j) { j["samples"][0]["label_probs"].erase(0); }, ".label_probs: 2 rows, expected n_layers = 3"},
      {"probs labels", [](Json& j) { j["samples"][1]["label_probs"][0].erase(0); }, ".label_probs[0]: 3 entries, expected the task's 4 labels"},
      {"probability", [](Json& j) { j["samples"][0]["label_probs"][1][0] = 1.5; }, ".label_probs[1][0]: probability 1.5 outside 0..1"},
      {"unsorted", [](Json& j) { std::swap(j["samples"][0], j["samples"][1]); }, "index 0 after 1: expected increasing, unique indices"},
      {"duplicate index", [](Json& j) { j["samples"][1]["index"] = 0; j["samples"][1]["task"] = "pedestrian"; j["samples"][1]["label"] = 0;
                            j["samples"][1]["predicted"] = {0, 0, 0}; j["samples"][1]["label_probs"] = Json::array(); },
       "index 0 after 0"},
      {"beyond records", [](Json& j) { j["records_total"] = 11; }, "index 11 outside the manifest's 11 records"},
      {"not in shard", [](Json& j) { j["shards"] = Json::array({Json{{"index", 1}, {"count", 2}}}); },
       "samples[0] (index 0, id 'rec/0'): index belongs to none of the profile's shards"},
      {"duplicate id", [](Json& j) { j["samples"][1]["id"] = "rec/0"; }, "id 'rec/0' appears twice"},
      {"sample key", [](Json& j) { j["samples"][0]["confidence"] = 1; }, "samples[0]: unknown key 'confidence'"},
  };
  const Json base = Json::parse(profile_to_json(good));
  ASSERT_TRUE(profile_from_json(base.dump(), "ok.json") == good);
  for (const BadProfile& c : cases) {
    Json j = base;
    c.edit(j);
    const std::string e = error_of([&] { profile_from_json(j.dump(), "bad.json"); });
    EXPECT_EQ(e.rfind("bad.json: ", 0), 0u) << c.name << ": " << e;
    EXPECT_NE(e.find(c.expected), std::string::npos) << c.name << ": " << e;
  }
}

TEST(ProfileJson, NotJsonAndNotAnObject) {
  EXPECT_NE(error_of([] { profile_from_json("{\"schema_version\": 1,", "cut.json"); }).find("cut.json: not valid JSON"),
            std::string::npos);
  EXPECT_NE(error_of([] { profile_from_json("[1, 2]", "list.json"); }).find("list.json: top level: expected an object"),
            std::string::npos);
  EXPECT_NE(error_of([] { profile_from_json("", "empty.json"); }).find("empty.json: not valid JSON"), std::string::npos);
}

// ---- CSV ----

TEST(ProfileCsv, OneRowPerTaskSplitAndLayer) {
  const Profile p = crafted_profile();
  const std::string csv = profile_counts_csv(p);
  EXPECT_EQ(csv.rfind("task,split,exit_layer,n,correct,accuracy,mean_true_label_prob\n", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 4 * 3);
  EXPECT_NE(csv.find("\ncyclist,train,3,2,1,0.5,0.6875\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\ncyclist,all,3,3,2,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nanimal,calibration,3,1,1,1,0\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nanimal,test,1,0,0,0,0\n"), std::string::npos) << csv;
}

TEST(ProfileCsv, QuotesTaskIdsThatNeedIt) {
  Profile p = crafted_profile();
  p.tasks[0].id = "a,\"b\"";
  for (SampleResult& s : p.samples)
    if (s.task == "cyclist") s.task = p.tasks[0].id;
  EXPECT_NE(profile_counts_csv(p).find("\n\"a,\"\"b\"\"\",train,1,2,1,"), std::string::npos);
}

// ---- merge ----

// The whole run's records split as `navee profile --shard I/N` would, latency measured by one shard only.
std::vector<Profile> shards_of(const Profile& whole, int count, int latency_shard) {
  std::vector<Profile> parts;
  for (int i = 0; i < count; ++i) {
    Profile part = whole;
    part.shards = {{i, count}};
    part.samples.clear();
    for (const SampleResult& s : whole.samples)
      if (s.index % count == i) part.samples.push_back(s);
    if (i != latency_shard) part.latency.clear();
    parts.push_back(std::move(part));
  }
  return parts;
}

TEST(ProfileMerge, ShardsMergeIntoTheWholeRun) {
  const Profile whole = random_profile(5, 50, 11);
  for (int count : {1, 2, 3, 7}) {
    std::vector<Profile> parts = shards_of(whole, count, count - 1);
    EXPECT_TRUE(merge_profiles(parts) == whole) << count << " shards";
    std::reverse(parts.begin(), parts.end());  // the order parts are given in does not matter
    EXPECT_TRUE(merge_profiles(parts) == whole) << count << " shards, reversed";
  }
}

TEST(ProfileMerge, ThroughFilesTheMergeIsStillExact) {
  const Profile whole = random_profile(4, 30, 13);
  std::vector<Profile> reloaded;
  for (const Profile& part : shards_of(whole, 3, 1))
    reloaded.push_back(profile_from_json(profile_to_json(part), "shard.json"));
  const Profile merged = merge_profiles(reloaded);
  EXPECT_TRUE(merged == whole);
  EXPECT_EQ(profile_to_json(merged), profile_to_json(whole));
}

TEST(ProfileMerge, MergedCountsAreTheSumOfTheShards) {
  const Profile whole = random_profile(4, 40, 17);
  const std::vector<Profile> parts = shards_of(whole, 4, 0);
  const LayerCounts total = count_layers(merge_profiles(parts), "traffic_light", SplitSelection::Train);
  std::vector<int64_t> sum(4, 0);
  int64_t n = 0;
  for (const Profile& part : parts) {
    const LayerCounts c = count_layers(part, "traffic_light", SplitSelection::Train);
    n += c.n;
    for (size_t l = 0; l < 4; ++l) sum[l] += c.correct[l];
  }
  EXPECT_EQ(total.n, n);
  EXPECT_EQ(total.correct, sum);
}

TEST(ProfileMerge, PartialShardSetKeepsItsShards) {
  const Profile whole = random_profile(3, 20, 19);
  const std::vector<Profile> parts = shards_of(whole, 4, 0);
  const Profile merged = merge_profiles(std::span<const Profile>(parts).first(2));
  EXPECT_EQ(merged.shards, (std::vector<ShardSpec>{{0, 4}, {1, 4}}));
  EXPECT_EQ(merged.latency, whole.latency);
}

TEST(ProfileMerge, RecordProfiledTwiceIsNamed) {
  const Profile whole = random_profile(3, 20, 23);
  std::vector<Profile> parts = shards_of(whole, 2, 0);
  parts[1].samples.insert(parts[1].samples.begin(), whole.samples[2]);  // index 2 belongs to shard 0
  const std::vector<std::string> names = {"a.json", "b.json"};
  const std::string e = error_of([&] { merge_profiles(parts, names); });
  EXPECT_NE(e.find("record 2 ('rec/2') was profiled twice, in a.json and b.json"), std::string::npos) << e;
}

TEST(ProfileMerge, IncompatiblePartsAreRefused) {
  const Profile whole = random_profile(3, 20, 29);
  const std::vector<std::pair<std::string, std::function<void(Profile&)>>> cases = {
      {"model differs", [](Profile& p) { p.model.model_sha256 = std::string(64, 'f'); }},
      {"mmproj differs", [](Profile& p) { p.model.mmproj_sha256.clear(); }},
      {"model architecture differs", [](Profile& p) { p.model.architecture = "mistral"; }},
      {"manifest differs", [](Profile& p) { p.manifest_sha256 = std::string(64, 'e'); }},
      {"prompt template differs", [](Profile& p) { p.prompt_template = "raw"; }},
      {"n_layers differs", [](Profile& p) { p.n_layers = 4; }},
      {"records_total differs", [](Profile& p) { p.records_total = 21; }},
      {"task count differs", [](Profile& p) { p.tasks.pop_back(); }},
      {"labels of task 'pedestrian' differs", [](Profile& p) { p.tasks[0].labels = {"no", "yes"}; }},
      {"scoring of task 'pedestrian' differs", [](Profile& p) { p.tasks[0].scoring = "sequence"; }},
  };
  for (const auto& [expected, edit] : cases) {
    std::vector<Profile> parts = shards_of(whole, 2, 0);
    edit(parts[1]);
    const std::string e = error_of([&] { merge_profiles(parts); });
    EXPECT_NE(e.find("cannot merge part 2 into part 1: " + expected), std::string::npos) << e;
  }
}

TEST(ProfileMerge, SameFilesAtOtherPathsMerge) {
  const Profile whole = random_profile(3, 20, 31);
  std::vector<Profile> parts = shards_of(whole, 2, 0);
  parts[1].model.model_path = "/other/machine/tiny.gguf";
  parts[1].manifest_path = "/other/machine/manifest.jsonl";
  EXPECT_TRUE(merge_profiles(parts) == whole);  // the first part's paths are kept
}

TEST(ProfileMerge, ShardGivenTwiceOrMissing) {
  const Profile whole = random_profile(3, 20, 37);
  std::vector<Profile> parts = shards_of(whole, 2, 0);
  parts[1].shards = {{0, 2}};
  parts[1].samples.clear();
  EXPECT_NE(error_of([&] { merge_profiles(parts); }).find("shard 0/2 is in both part 1 and part 2"), std::string::npos);
  parts[1].shards.clear();
  EXPECT_NE(error_of([&] { merge_profiles(parts); }).find("part 2 lists no shards"), std::string::npos);
  EXPECT_NE(error_of([] { merge_profiles(std::span<const Profile>{}); }).find("no profiles"), std::string::npos);
}

TEST(ProfileMerge, SameIdOnTwoRecordsIsRefused) {
  const Profile whole = random_profile(3, 20, 41);
  std::vector<Profile> parts = shards_of(whole, 2, 0);
  parts[1].samples[0].id = parts[0].samples[0].id;
  EXPECT_NE(error_of([&] { merge_profiles(parts); }).find("id 'rec/0' is on two records"), std::string::npos);
}

}  // namespace
}  // namespace navee
