#pragma once
// A layer-wise profile (Nav-EE Algorithm 1's output): for every sample, the label probabilities the lens
// gives after each decoder block, plus what identifies the run (model files, manifest, tasks) and the
// measured latency per exit layer. Per-task, per-layer correct counts derive from the samples and are
// additive, so shards and MPI ranks merge by taking the union of their samples.
//
// Exit layer l (1..L) means blocks 0..l-1 ran (ARCHITECTURE.md); arrays indexed by layer use l-1.

#include <navee/io/manifest.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee {

struct ModelIdentity {
  std::string model_path, model_sha256;    // the text GGUF
  std::string mmproj_path, mmproj_sha256;  // empty for text-only profiles
  std::string architecture;                // general.architecture
  std::string name;                        // general.name, if any
  int n_layers = 0;
  bool operator==(const ModelIdentity&) const = default;
};

struct ProfileTask {
  std::string id;
  std::vector<std::string> labels;
  std::string scoring;  // scoring_mode_name
  bool operator==(const ProfileTask&) const = default;
};

struct SampleResult {
  int64_t index = 0;  // record's position in the manifest: the ordering and de-duplication key
  std::string id;
  std::string task;
  Split split = Split::Train;
  int label = 0;                   // true label (index into the task's labels)
  std::vector<int> predicted;      // [n_layers]: predicted label at exit l (index l-1); -1: no answer matched
  std::vector<float> label_probs;  // [n_layers][n_labels]; empty in generate mode
  bool operator==(const SampleResult&) const = default;
};

// Lat(l): measured per exit layer (navee bench-exits). Vision does not depend on l.
struct LayerLatency {
  int exit_layer = 0;
  double vision_ms = 0;
  double prefill_ms = 0;  // the whole prompt (text + image rows)
  double decode_ms = 0;   // per decoded token
  bool operator==(const LayerLatency&) const = default;
};

struct ShardSpec {
  int index = 0, count = 1;  // this run profiled the records with manifest index % count == index
  bool operator==(const ShardSpec&) const = default;
};

struct Profile {
  static constexpr int kSchemaVersion = 1;
  ModelIdentity model;
  std::string manifest_path, manifest_sha256;
  std::string prompt_template;             // vicuna | mistral | raw
  std::vector<ProfileTask> tasks;
  int n_layers = 0;
  std::vector<SampleResult> samples;       // sorted by index
  std::vector<LayerLatency> latency;       // sorted by exit_layer; may be empty
  std::vector<ShardSpec> shards;           // the shards merged into this profile ({0/1} for a whole run)
  int64_t records_total = 0;               // usable records in the manifest (all shards)
  bool operator==(const Profile&) const = default;  // exact: resume and merge equivalence tests use it
};

const ProfileTask& find_profile_task(const Profile& p, std::string_view task_id);  // throws naming known ids

// Which samples a count or policy reads.
enum class SplitSelection { Train, Calibration, Test, All };
std::string_view split_selection_name(SplitSelection s);
bool split_selected(SplitSelection s, Split split);

struct LayerCounts {
  std::string task;
  SplitSelection split = SplitSelection::All;
  int64_t n = 0;                         // samples
  std::vector<int64_t> correct;          // [n_layers]
  std::vector<double> true_label_prob;   // [n_layers] sum over samples of the true label's probability
  double accuracy(int exit_layer) const;          // correct / n (0 when n == 0)
  double mean_confidence(int exit_layer) const;   // true_label_prob / n
};
LayerCounts count_layers(const Profile& p, std::string_view task_id, SplitSelection split);

// JSON (schema version checked on load; every field validated: sizes of predicted/label_probs against
// n_layers and the task's labels, label indices in range, sorted unique indices). Errors name `source`.
std::string profile_to_json(const Profile& p);
Profile profile_from_json(std::string_view text, const std::string& source);
Profile load_profile(const std::string& path);
void save_profile(const std::string& path, const Profile& p);  // atomically

// CSV: task,split,exit_layer,n,correct,accuracy,mean_true_label_prob — one row per task, split
// (train, calibration, test, all) and layer.
std::string profile_counts_csv(const Profile& p);

// The union of shard profiles. They must agree on model, manifest, template, tasks, n_layers and
// records_total; sample indices must be disjoint (a record profiled twice is an error naming it). Latency
// is taken from the first profile that has it. The result equals a single run's profile over all shards.
Profile merge_profiles(std::span<const Profile> parts);
// The same, with a name per part (its file) for the messages; without, parts are called "part 1", ...
// Model and manifest agree when their sha256 match (paths may differ between machines; the first part's
// are kept), or, unhashed, when their paths do. A shard set that covers every residue of one count
// becomes {0/1}, as a single run writes it.
Profile merge_profiles(std::span<const Profile> parts, std::span<const std::string> sources);

}  // namespace navee
