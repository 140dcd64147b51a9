// `navee profile`: Nav-EE offline profiling over a labelled manifest (one vision pass and one all-layer
// decoder pass per record), with shards, MPI ranks, checkpoints and resume; `navee profile merge` joins
// shard profiles into one.

#include "cli_util.hpp"
#include "commands.hpp"
#include "stop_signal.hpp"
#include "mpi_world.hpp"
#include "session_util.hpp"

#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/ee/exit_latency.hpp>
#include <navee/ee/profile.hpp>
#include <navee/ee/profiler.hpp>
#include <navee/ee/task.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/io/manifest.hpp>
#include <navee/model/prompt_template.hpp>

#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace navee::cli {

namespace {

struct ProfileArgs {
  std::string model, mmproj, manifest, out, csv, checkpoint, template_name, shard, latency = "quarters";
  std::string vision_precision;
  std::vector<std::string> tasks;
  bool resume = false, strict = false;
  double checkpoint_every = 30;
  int threads = 2;
  int64_t limit = 0;
  int latency_repeats = 3;
  int latency_decode = 4;
};


ShardSpec parse_shard(const std::string& s) {
  ShardSpec sh;
  if (s.empty()) return sh;
  int i = -1, n = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &i, &slash, &n, &extra) != 3 || slash != '/' || n < 1 || i < 0 || i >= n)
    fail("--shard '{}': expected I/N with 0 <= I < N (e.g. 0/4)", s);
  sh.index = i;
  sh.count = n;
  return sh;
}

std::vector<int> latency_exits(const std::string& spec, int L) {
  if (spec == "none") return {};
  if (spec == "quarters") return quarter_exits(L);
  if (spec == "every") {
    std::vector<int> all;
    for (int k = 1; k <= L; ++k) all.push_back(k);
    return all;
  }
  fail("--latency '{}': expected every, quarters or none", spec);
}

// Lat(l) on the first record (its image as its task sees it, its question); the answer's decode is timed
// over a few tokens.
std::vector<LayerLatency> measure_latency(const ProfileArgs& a, Profiler& profiler, const Manifest& m) {
  ExitLatencyOptions o;
  o.exits = latency_exits(a.latency, profiler.n_layers());
  if (o.exits.empty() || m.records.empty()) return {};
  o.n_decode = a.latency_decode;
  o.repeats = a.latency_repeats;
  o.n_threads = a.threads;
  Progress progress("latency", static_cast<int64_t>(o.exits.size()) * o.repeats, "runs");
  auto rows = profiler.measure_latency(m.records.front(), o, &progress);
  progress.finish();
  return rows;
}

void print_summary(const Profile& p, std::FILE* f) {
  for (const auto& t : p.tasks) {
    const LayerCounts all = count_layers(p, t.id, SplitSelection::All);
    if (all.n == 0) continue;
    std::fprintf(f, "  %-24s %5lld samples  acc at exit 1..%d:", t.id.c_str(), static_cast<long long>(all.n), p.n_layers);
    for (int l = 1; l <= p.n_layers; ++l) std::fprintf(f, " %.2f", all.accuracy(l));
    std::fprintf(f, "\n");
  }
}

void run_profile(const ProfileArgs& a) {
  // Empty --template: the model's own (navee.prompt_template), read from its header only.
  const PromptTemplate tmpl = choose_prompt_template(a.template_name, *gguf::Reader::open(a.model));
  std::vector<std::filesystem::path> task_paths(a.tasks.begin(), a.tasks.end());
  std::vector<TaskDefinition> tasks = load_tasks(task_paths);

  ManifestLoadOptions mo;
  mo.strict = a.strict;
  mo.known_labels = known_labels(tasks);
  const Manifest manifest = load_manifest(a.manifest, mo);
  if (!manifest.problems.empty())
    std::fprintf(stderr, "%s", format_problems(manifest.problems).c_str());
  if (manifest.records.empty()) fail("{}: no usable records", a.manifest);

  const auto world = MpiWorld::join_if_launched();
  ShardSpec shard = parse_shard(a.shard);
  if (world) {
    if (shard.count != 1) fail("--shard and mpirun split the records each; use one of them");
    shard = {world->rank(), world->size()};
  }
  const bool root = !world || world->rank() == 0;

  install_stop_handlers();

  ProfilerSetup setup;
  setup.model_path = a.model;
  setup.mmproj_path = a.mmproj;
  setup.tasks = tasks;
  setup.prompt_template = tmpl;
  setup.n_threads = a.threads;
  setup.vision_precision = parse_vision_precision(a.vision_precision);
  Profiler profiler(setup);

  ProfileRunOptions ro;
  ro.shard = shard;
  ro.checkpoint = a.checkpoint.empty() ? std::filesystem::path(a.out + ".checkpoint") : std::filesystem::path(a.checkpoint);
  if (world) ro.checkpoint += fmt::format(".rank{}", world->rank());
  ro.resume = a.resume;
  ro.checkpoint_interval_s = a.checkpoint_every;
  ro.stop = &stop_requested();
  ro.limit = a.limit;
  const int64_t in_shard = records_in_shard(static_cast<int64_t>(manifest.records.size()), shard, a.limit);
  Progress progress(world ? fmt::format("profile rank {}", world->rank()) : std::string("profile"), in_shard, "samples");
  if (!root) progress.set_visible(false);
  ro.progress = &progress;

  if (root)
    std::fprintf(stderr, "navee profile: %lld records (%lld in this %s), %zu tasks, %d blocks, %s template\n",
                 static_cast<long long>(manifest.records.size()), static_cast<long long>(in_shard),
                 world ? fmt::format("rank of {}", world->size()).c_str() : fmt::format("shard {}/{}", shard.index, shard.count).c_str(),
                 tasks.size(), profiler.n_layers(), std::string(prompt_template_name(tmpl)).c_str());

  Profile p;
  std::string failure;
  try {
    p = profiler.run(manifest, ro);
  } catch (const Error& e) {
    if (!world) throw;
    failure = e.what();  // reported through the gather, so that no rank waits forever for a dead one
  }
  progress.finish();

  if (world) {
    const auto parts = world->gather_to_root(failure.empty() ? profile_to_json(p) : "ERROR " + failure);
    if (!root) {
      if (!failure.empty()) fail("{}", failure);
      std::filesystem::remove(ro.checkpoint);
      return;
    }
    std::vector<Profile> profiles;
    for (size_t r = 0; r < parts.size(); ++r) {
      if (parts[r].rfind("ERROR ", 0) == 0) fail("MPI rank {} failed: {}", r, parts[r].substr(6));
      profiles.push_back(profile_from_json(parts[r], fmt::format("MPI rank {}", r)));
    }
    p = merge_profiles(profiles);
  }

  p.latency = measure_latency(a, profiler, manifest);
  save_profile(a.out, p);
  if (!a.csv.empty()) write_text_file(a.csv, profile_counts_csv(p));
  std::filesystem::remove(ro.checkpoint);
  std::fprintf(stderr, "navee profile: %zu samples -> %s%s%s\n", p.samples.size(), a.out.c_str(),
               a.csv.empty() ? "" : ", ", a.csv.c_str());
  print_summary(p, stderr);
}

void run_merge(const std::vector<std::string>& parts, const std::string& out, const std::string& csv) {
  if (parts.empty()) fail("profile merge: give the shard profiles to merge");
  std::vector<Profile> profiles;
  for (const auto& f : parts) profiles.push_back(load_profile(f));
  const Profile p = merge_profiles(profiles);
  save_profile(out, p);
  if (!csv.empty()) write_text_file(csv, profile_counts_csv(p));
  std::fprintf(stderr, "navee profile merge: %zu profiles, %zu samples -> %s\n", profiles.size(), p.samples.size(), out.c_str());
}

}  // namespace

void register_profile(CLI::App& app) {
  auto* cmd = app.add_subcommand("profile", "Nav-EE offline profiling: accuracy of every exit layer per task");
  auto a = std::make_shared<ProfileArgs>();
  cmd->add_option("--model,-m", a->model, "text model GGUF");
  cmd->add_option("--mmproj", a->mmproj, "mmproj GGUF (CLIP + projector)");
  cmd->add_option("--vision-precision", a->vision_precision, kVisionPrecisionHelp);
  cmd->add_option("--tasks", a->tasks, "task definitions: YAML files or folders (config/tasks)");
  cmd->add_option("--manifest", a->manifest, "dataset manifest (JSONL; navee dataset import makes one)");
  cmd->add_option("--out,-o", a->out, "profile JSON to write");
  cmd->add_option("--csv", a->csv, "also write per-task, per-layer counts as CSV");
  cmd->add_option("--template", a->template_name, "vicuna | mistral | raw | deepseek-vl2 (default: the model's navee.prompt_template, else vicuna)");
  cmd->add_option("--threads,-t", a->threads, "worker threads")->capture_default_str();
  cmd->add_option("--shard", a->shard, "I/N: profile records with index % N == I (merge with `profile merge`)");
  cmd->add_option("--checkpoint", a->checkpoint, "partial profile for --resume (default: OUT.checkpoint)");
  cmd->add_option("--checkpoint-every", a->checkpoint_every, "seconds between checkpoint writes")->capture_default_str();
  cmd->add_flag("--resume", a->resume, "keep the checkpoint's samples and profile only the rest");
  cmd->add_option("--limit", a->limit, "profile at most this many records (of this shard)");
  cmd->add_flag("--strict", a->strict, "any manifest problem is fatal");
  cmd->add_option("--latency", a->latency, "Lat(l) measured at: every | quarters | none")->capture_default_str();
  cmd->add_option("--latency-repeats", a->latency_repeats, "runs per exit layer (median)")->capture_default_str();
  cmd->add_option("--latency-decode", a->latency_decode, "decoded tokens timed per exit layer")->capture_default_str();

  auto* merge = cmd->add_subcommand("merge", "join shard profiles (from --shard or separate machines) into one");
  auto parts = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto csv = std::make_shared<std::string>();
  merge->add_option("parts", *parts, "shard profiles")->required();
  merge->add_option("--out,-o", *out, "merged profile")->required();
  merge->add_option("--csv", *csv, "also write the merged counts as CSV");
  merge->callback([parts, out, csv] { run_merge(*parts, *out, *csv); });

  cmd->callback([cmd, merge, a] {
    if (merge->parsed()) return;
    for (const auto& [v, name] : {std::pair{&a->model, "--model"}, {&a->mmproj, "--mmproj"}, {&a->manifest, "--manifest"}, {&a->out, "--out"}})
      if (v->empty()) fail("profile: {} is required", name);
    if (a->tasks.empty()) fail("profile: --tasks is required");
    (void)cmd;
    run_profile(*a);
  });
}

}  // namespace navee::cli
