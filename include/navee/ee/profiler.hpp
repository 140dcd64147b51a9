#pragma once
// Nav-EE offline profiling (Algorithm 1): per record, one vision pass over the task's view of the image and
// one decoder pass over all L blocks with the label-restricted lens at the answer position. The result is a
// Profile (ee/profile.hpp): per sample, the label probabilities after every block.
//
// Records that share an image and crop share the vision pass and the decoded image prefix: the session is
// rolled back to the end of the image, and only the question runs again, as the runtime does per frame.
// Results do not depend on that reuse, on the thread count or on sharding: each record's numbers come from
// the same arithmetic on the same positions.

#include <navee/core/error.hpp>
#include <navee/ee/exit_latency.hpp>
#include <navee/ee/profile.hpp>
#include <navee/ee/task.hpp>
#include <navee/io/manifest.hpp>
#include <navee/kernels/gemm.hpp>
#include <navee/model/llava_image.hpp>
#include <navee/model/prompt_template.hpp>

#include <atomic>
#include <filesystem>
#include <memory>
#include <vector>

namespace navee {

class Progress;

struct ProfilerSetup {
  std::filesystem::path model_path;
  std::filesystem::path mmproj_path;
  std::vector<TaskDefinition> tasks;      // every task the manifest names must be here
  PromptTemplate prompt_template = PromptTemplate::Vicuna;
  LlavaImageOptions image_options;
  GemmPrecision vision_precision = GemmPrecision::Exact;  // the vision encoder's products (gemm.hpp)
  int n_threads = 0;
  int64_t n_ctx = 0;                      // 0: enough for the largest image the mmproj can produce + the question
};

struct ProfileRunOptions {
  ShardSpec shard;
  // A partial profile rewritten (atomically) every checkpoint_interval_s and when the run stops. With
  // resume, the samples it holds are kept and skipped; it must come from the same model, manifest, tasks,
  // template and shard (checked, naming what differs).
  std::filesystem::path checkpoint;
  bool resume = false;
  double checkpoint_interval_s = 30;
  // Set from a signal handler: the current sample finishes, the checkpoint is written, run() throws
  // ProfileInterrupted.
  const std::atomic<bool>* stop = nullptr;
  int64_t limit = 0;                      // profile at most this many records of the shard (0: all)
  Progress* progress = nullptr;
};

struct ProfileInterrupted : Error {
  using Error::Error;
};

class Profiler {
 public:
  explicit Profiler(ProfilerSetup setup);
  ~Profiler();
  Profiler(const Profiler&) = delete;
  Profiler& operator=(const Profiler&) = delete;

  const ModelIdentity& identity() const;
  int n_layers() const;

  // The profile's header for `manifest` (identity, tasks, template), no samples.
  Profile empty_profile(const Manifest& manifest) const;
  // One record (index = its position in manifest.records).
  SampleResult profile_record(const ManifestRecord& record, int64_t index);
  // Every record of the shard (index % count == shard index), with checkpoint/resume and progress.
  Profile run(const Manifest& manifest, const ProfileRunOptions& options);
  // Lat(l) on one record as profiling sees it (its task's view of the image, its question): vision once,
  // then the multimodal prefill and per-token decode at each of options.exits, with the models already
  // loaded here (the measurement of navee bench-exits; options.chunks/images/vision_ms are filled in).
  std::vector<LayerLatency> measure_latency(const ManifestRecord& record, ExitLatencyOptions options,
                                            Progress* progress = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// How many records run() profiles for `shard` of n_records (index % count == shard index), at most `limit`
// when limit > 0: the progress total.
int64_t records_in_shard(int64_t n_records, const ShardSpec& shard, int64_t limit = 0);

// Manifest SHA-256 over the usable records' content (id, image, box, task, label, split), so that a
// reformatted file with the same records profiles as the same dataset.
std::string manifest_digest(const Manifest& manifest);

}  // namespace navee
