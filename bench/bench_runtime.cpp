// Online-runtime benchmark (docs/runtime-bench.md): what the two runtime optimisations buy, on LLaVA-1.6-
// shaped random-weight models through the real anyres image path.
//
// (A) Pre-switching. Weights are mmap'd and read lazily (MADV_RANDOM: one 4 KiB read per fault), so the
//     first frame after a switch from a shallow exit Ks to a deeper exit Kd stalls on page faults for the
//     blocks Ks..Kd-1 it has never run. Per repetition: a fresh model map and MultiTaskRunner
//     (prefetch_depth = Ks); two frames at Ks; the model file evicted from the page cache (fdatasync +
//     POSIX_FADV_DONTNEED: pages mapped by our shallow frames stay, the deeper blocks go, checked with
//     mincore); then either the first frame at Kd straight away ("without"), or BlockPrefetcher's page-in
//     of Ks..Kd-1 first, timed on its own, and then the first frame ("with"); then a second, warm frame
//     at Kd, the floor. Stall = first frame - warm frame.
// (B) Shared multi-task inference. Three frame tasks (exits L/4, L/2, L) on one frame, and the same plus
//     a box task on an ROI: MultiTaskRunner::run (vision once per view, image rows prefilled once, the
//     system text kept across frames) against run_separately (every task from an empty cache), warm,
//     median of 5; every task's probabilities must be identical bit for bit, or the bench exits 1.
//
//   bench_runtime [--dir DIR] [--threads N] [--type q4_k_m|q8_0] [--tile PX] [--reps-a N] [--reps-b N]
//                 [--image FILE] [--b-big] [--skip-a] [--skip-b] [--json FILE]

#include "bench_machine.hpp"

#include <navee/core/error.hpp>
#include <navee/core/image.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/ee/crop.hpp>
#include <navee/ee/exit_latency.hpp>
#include <navee/ee/task.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/image_preprocess.hpp>
#include <navee/model/llama_model.hpp>
#include <navee/model/llava_image.hpp>
#include <navee/model/random_clip.hpp>
#include <navee/runtime/block_prefetch.hpp>
#include <navee/runtime/multi_task.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using navee::fail;
using navee::runtime::MultiTaskOptions;
using navee::runtime::MultiTaskOutput;
using navee::runtime::MultiTaskRunner;
using navee::runtime::TaskRequest;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Options {
  fs::path dir;
  fs::path image;
  fs::path json_out;
  int threads = 2;
  std::string type = "q4_k_m";
  int tile = 56;
  int reps_a = 3, reps_b = 5;
  bool b_big = false, skip_a = false, skip_b = false;
};

using navee::bench::build_dir;

void usage() {
  std::puts(
      "bench_runtime [--dir DIR] [--threads 2] [--type q4_k_m|q8_0] [--tile 56] [--reps-a 3] [--reps-b 5]\n"
      "              [--image FILE] [--b-big] [--skip-a] [--skip-b] [--json FILE]\n"
      "(A) pre-switching: first-frame stall after a switch L/4 -> L on a TinyLlama-shaped model (demo\n"
      "    vocabulary, --type) evicted from the page cache, with and without BlockPrefetcher.\n"
      "(B) shared multi-task inference (MultiTaskRunner::run vs run_separately) on tiny-llava; --b-big adds\n"
      "    the TinyLlama-shaped model. Models are written once into --dir (default BUILD/bench-models).\n"
      "--tile: the TinyLlama mmproj's CLIP tile size (LLaVA's is 336: ~1950 image rows for a 640x360\n"
      "    frame, a minute per full-depth frame on 2 threads; 56 gives ~60 rows; the page-in measured\n"
      "    does not depend on it, only the compute around it does).\n"
      "--image: the camera frame (resized to 640x360); default ../shared/fixtures/images/road1280x720.png,\n"
      "    else a synthetic image.");
}

int parse_int(const std::string& flag, const std::string& v, int lo) {
  try {
    size_t used = 0;
    const int x = std::stoi(v, &used);
    if (used == v.size() && x >= lo) return x;
  } catch (const std::exception&) {
  }
  fail("{}: '{}' is not an integer >= {}", flag, v, lo);
}

Options parse(int argc, char** argv) {
  Options o;
  o.dir = build_dir() / "bench-models";
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      usage();
      std::exit(0);
    }
    if (flag == "--b-big") { o.b_big = true; continue; }
    if (flag == "--skip-a") { o.skip_a = true; continue; }
    if (flag == "--skip-b") { o.skip_b = true; continue; }
    if (i + 1 >= argc) fail("{}: missing value (see --help)", flag);
    const std::string v = argv[++i];
    if (flag == "--dir") o.dir = v;
    else if (flag == "--image") o.image = v;
    else if (flag == "--json") o.json_out = v;
    else if (flag == "--threads") o.threads = parse_int(flag, v, 1);
    else if (flag == "--type") o.type = v;
    else if (flag == "--tile") o.tile = parse_int(flag, v, 14);
    else if (flag == "--reps-a") o.reps_a = parse_int(flag, v, 1);
    else if (flag == "--reps-b") o.reps_b = parse_int(flag, v, 1);
    else fail("unknown option '{}' (see --help)", flag);
  }
  if (o.type != "q4_k_m" && o.type != "q8_0" && o.type != "f16") fail("--type: '{}': expected q4_k_m, q8_0 or f16", o.type);
  if (o.tile % 14 != 0) fail("--tile {}: must be a multiple of the patch size 14", o.tile);
  return o;
}

using navee::bench::cpu_model_name;
using navee::bench::utc_now;

double user_cpu_ms() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec) * 1e3 + static_cast<double>(u.ru_utime.tv_usec) * 1e-3;
}

long major_faults() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return u.ru_majflt;
}

// ---------------------------------------------------------------------------------------------- models

struct ModelFiles {
  fs::path text, mmproj;
  std::string text_desc, mmproj_desc;
};

// The text models' shapes (random_llama_preset): what a cached file must have to be reused.
struct TextShape {
  int n_layer = 0;
  int64_t n_embd = 0;
  const char* desc = "";
};
TextShape text_shape(const std::string& preset) {
  if (preset == "tinyllama") return {22, 2048, "TinyLlama-1.1B shape (2048 x 22 blocks, 32 heads / 4 KV, n_ff 5632)"};
  if (preset == "tiny-llava") return {8, 128, "tiny-llava shape (128 x 8 blocks, 4 heads / 4 KV, n_ff 384)"};
  fail("unknown text preset '{}'", preset);
}

bool cached_text_fits(const fs::path& path, const TextShape& shape) {
  if (!fs::exists(path)) return false;
  try {
    const auto m = navee::LlamaModel::load(path);
    return m->n_layer() == shape.n_layer && m->n_embd() == shape.n_embd &&
           m->file().find("tokenizer.ggml.tokens") != nullptr;
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "bench_runtime: %s: unusable cached model (%s); rewriting it\n", path.c_str(), e.what());
    return false;
  }
}

// The text model is written by navee-random-llama (next to this executable), not in-process:
// src/model/random_weights.hpp defines tensor_seed() non-inline, so linking write_random_llama and
// write_random_clip into one binary fails with a duplicate symbol.
void write_text_model(const fs::path& path, const std::string& preset, const std::string& type) {
  const fs::path tool = build_dir() / "bin" / "navee-random-llama";
  if (!fs::exists(tool))
    fail("{} not found: build it first (cmake --build BUILD --target navee-random-llama)", tool.string());
  std::vector<std::string> args{tool.string(), "--preset", preset, "--type", type, "--vocab", "demo", "--seed", "42",
                                "--out", path.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (const int rc = ::posix_spawn(&pid, tool.c_str(), nullptr, nullptr, argv.data(), environ); rc != 0)
    fail("{}: cannot start: {}", tool.string(), std::strerror(rc));
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    fail("{} failed writing {}", tool.string(), path.string());
}

bool cached_clip_fits(const fs::path& path, const navee::RandomClipSpec& spec) {
  if (!fs::exists(path)) return false;
  try {
    const auto c = navee::ClipVisionModel::load(path);
    return c->hparams().image_size == spec.image_size && c->n_output_embd() == spec.n_out &&
           c->hparams().n_layer == spec.n_layer && navee::is_anyres(*c) == spec.anyres;
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "bench_runtime: %s: unusable cached mmproj (%s); rewriting it\n", path.c_str(), e.what());
    return false;
  }
}

ModelFiles ensure_models(const fs::path& dir, const std::string& preset, const std::string& type, int tile) {
  fs::create_directories(dir);
  const TextShape shape = text_shape(preset);
  ModelFiles f;
  f.text = dir / fmt::format("runtime-{}-demo-{}.gguf", preset, type);
  f.text_desc = fmt::format("{} {}, demo vocabulary, random weights (seed 42)", shape.desc, type);
  if (!cached_text_fits(f.text, shape)) {
    std::fprintf(stderr, "bench_runtime: writing %s: %s...\n", f.text.c_str(), f.text_desc.c_str());
    const auto t0 = Clock::now();
    write_text_model(f.text, preset, type);
    std::fprintf(stderr, "bench_runtime: wrote %s in %.1f s\n", f.text.c_str(), ms_since(t0) / 1000.0);
  }
  navee::RandomClipSpec c = navee::random_clip_preset("tiny");
  c.image_size = tile;
  c.n_out = shape.n_embd;
  f.mmproj = dir / fmt::format("runtime-clip-tiny-{}px-to{}.gguf", tile, shape.n_embd);
  f.mmproj_desc = fmt::format("random CLIP 'tiny' (width {}, {} blocks, anyres), {}px tiles, projector to {}",
                              c.n_embd, c.n_layer, c.image_size, c.n_out);
  if (!cached_clip_fits(f.mmproj, c)) {
    std::fprintf(stderr, "bench_runtime: writing %s: %s...\n", f.mmproj.c_str(), f.mmproj_desc.c_str());
    navee::write_random_clip(f.mmproj, c);
  }
  return f;
}

// ---------------------------------------------------------------------------------------------- inputs

constexpr const char* kTasksYaml = R"(tasks:
  - id: pedestrian
    question: "Is there a pedestrian in this image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes", "yes"]}
      - {name: "no", answers: ["No", "no"]}
  - id: vehicle
    question: "Is there a vehicle, such as a car, truck, bus or motorcycle, in this image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes", "yes"]}
      - {name: "no", answers: ["No", "no"]}
  - id: animal
    question: "Is there an animal in this image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes", "yes"]}
      - {name: "no", answers: ["No", "no"]}
  - id: traffic_light_state
    question: "What colour is the traffic light showing? Answer with one word: red, yellow, green, or off if no light is lit."
    labels:
      - {name: red, answers: [Red, red]}
      - {name: yellow, answers: [Yellow, yellow, Amber]}
      - {name: green, answers: [Green, green]}
      - {name: "off", answers: ["Off", "off", Dark, dark]}
    crop: {mode: box, margin: 0.5, min_size: 64}
)";

// The tasks YAML written to a private temp dir and loaded as the runtime loads task files.
std::vector<navee::TaskDefinition> load_bench_tasks() {
  char tmpl[] = "/tmp/navee-bench-runtime-XXXXXX";
  if (::mkdtemp(tmpl) == nullptr) fail("cannot create a temp dir under /tmp: {}", std::strerror(errno));
  const fs::path dir = tmpl, file = dir / "tasks.yaml";
  {
    std::ofstream out(file, std::ios::binary);
    out << kTasksYaml;
  }
  auto tasks = navee::load_tasks(file);
  std::error_code ec;
  fs::remove_all(dir, ec);
  return tasks;
}

fs::path default_image() {
  if (const char* env = std::getenv("NAVEE_SHARED_DIR"); env != nullptr && *env != '\0')
    return fs::path(env) / "fixtures/images/road1280x720.png";
  return build_dir().parent_path().parent_path() / "shared/fixtures/images/road1280x720.png";
}

// A 640x360 camera frame: the fixture road image resized (PIL bicubic, as LLaVA's preprocessing), or a
// synthetic road-like picture when no image is at hand.
navee::ImageRGB8 camera_frame(const Options& o, std::string& source) {
  const fs::path p = o.image.empty() ? default_image() : o.image;
  if (fs::exists(p)) {
    const navee::ImageRGB8 img = navee::decode_image_file(p);
    source = fmt::format("{} ({}x{}) resized to 640x360", p.string(), img.width, img.height);
    return img.width == 640 && img.height == 360 ? img : navee::resize_bicubic_pil(img, 640, 360);
  }
  if (!o.image.empty()) fail("--image {}: no such file", p.string());
  navee::ImageRGB8 img(640, 360);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      uint8_t* px = img.at(x, y);
      const bool sky = y < 160;
      px[0] = static_cast<uint8_t>(sky ? 110 + y / 4 : 70 + (x * 7 + y * 3) % 40);
      px[1] = static_cast<uint8_t>(sky ? 150 + y / 5 : 70 + (x * 5 + y) % 35);
      px[2] = static_cast<uint8_t>(sky ? 220 : 75 + (x + y * 11) % 30);
    }
  source = "synthetic 640x360 (no fixture image found at " + p.string() + ")";
  return img;
}

std::string image_rows_text(const navee::ClipVisionModel& clip, const navee::ImageRGB8& frame, int threads,
                            int64_t& n_rows) {
  navee::ThreadPool pool(threads);
  const auto e = navee::embed_image(clip, frame, {}, pool);
  n_rows = e.n_rows;
  return fmt::format("{} tiles -> {} image rows", e.n_tiles, e.n_rows);
}

// ---------------------------------------------------------------------------------------------- (A)

// Drops the file's unmapped pages from the page cache. Pages mapped by a process stay (the kernel does
// not invalidate mapped pages): exactly "the blocks we ran stay, the rest go".
void evict_from_page_cache(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("{}: cannot open to evict: {}", path.string(), std::strerror(errno));
  ::fdatasync(fd);  // dirty pages (a just-written model) cannot be dropped
  const int rc = ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
  ::close(fd);
  if (rc != 0) fail("{}: posix_fadvise(DONTNEED): {}", path.string(), std::strerror(rc));
}

// Mean residency of blocks [from, to), in [0, 1]; -1 when mincore cannot say.
double residency(const navee::LlamaModel& m, int from, int to) {
  double sum = 0;
  for (int b = from; b < to; ++b) {
    const double r = navee::runtime::BlockPrefetcher::block_residency(m, b);
    if (r < 0) return -1;
    sum += r;
  }
  return to > from ? sum / (to - from) : 1.0;
}

uint64_t blocks_bytes(const navee::LlamaModel& m, int from, int to) {
  uint64_t n = 0;
  for (int b = from; b < to; ++b)
    for (const auto bytes : m.block_bytes(b)) n += bytes.size();
  return n;
}

struct FrameTime {
  double wall_ms = 0;
  long major_faults = 0;
  MultiTaskOutput out;
};

FrameTime timed_run(MultiTaskRunner& runner, const navee::ImageRGB8& frame, const std::vector<TaskRequest>& req) {
  FrameTime t;
  const long f0 = major_faults();
  const auto t0 = Clock::now();
  t.out = runner.run(frame, req);
  t.wall_ms = ms_since(t0);
  t.major_faults = major_faults() - f0;
  return t;
}

struct SwitchRun {
  bool with = false;
  double shallow_warm_ms = 0;
  double resident_shallow = 0, resident_deep_after_evict = 0, resident_deep_before_first = 0;
  double pagein_ms = 0;
  double system_prepare_ms = 0;  // with: the kept system text deepened to Kd between frames
  int pagein_blocks = 0;
  double first_ms = 0, warm_ms = 0;
  // The frames' own split: prefill = system text (deepened from Ks on the first deep frame) + image rows.
  double first_prefill_ms = 0, warm_prefill_ms = 0, first_tasks_ms = 0, warm_tasks_ms = 0;
  int64_t system_tokens = 0;
  long first_faults = 0, warm_faults = 0, pagein_faults = 0;
  bool same_probs = true;
};

bool probs_identical(const navee::runtime::TaskResult& a, const navee::runtime::TaskResult& b) {
  if (a.probs.size() != b.probs.size()) return false;
  for (const auto& [label, p] : a.probs) {
    const auto it = b.probs.find(label);
    if (it == b.probs.end() || std::bit_cast<uint64_t>(p) != std::bit_cast<uint64_t>(it->second)) return false;
  }
  return true;
}

SwitchRun one_switch(const ModelFiles& f, std::shared_ptr<const navee::ClipVisionModel> clip,
                     const std::vector<navee::TaskDefinition>& tasks, const navee::ImageRGB8& frame, int threads,
                     int ks, int kd, bool with) {
  SwitchRun r;
  r.with = with;
  const auto model = navee::LlamaModel::load(f.text);  // a fresh map: nothing of earlier runs mapped
  const int L = model->n_layer();
  MultiTaskOptions mo;
  mo.n_threads = threads;
  mo.n_ctx = 1024;
  mo.prefetch_depth = ks;
  MultiTaskRunner runner(model, std::move(clip), tasks, mo);
  navee::runtime::BlockPrefetcher prefetcher(runner.model_ptr());
  const std::vector<TaskRequest> shallow{{"pedestrian", ks, std::nullopt, "", ""}};
  const std::vector<TaskRequest> deep{{"pedestrian", kd, std::nullopt, "", ""}};
  (void)timed_run(runner, frame, shallow);
  r.shallow_warm_ms = timed_run(runner, frame, shallow).wall_ms;

  evict_from_page_cache(f.text);
  r.resident_shallow = residency(*model, 0, ks);
  r.resident_deep_after_evict = residency(*model, ks, L);
  if (with) {
    const long f0 = major_faults();
    const auto t0 = Clock::now();
    prefetcher.note_used(runner.touched_depth());
    r.pagein_blocks = prefetcher.request(kd);
    prefetcher.wait();
    r.pagein_ms = ms_since(t0);
    r.pagein_faults = major_faults() - f0;
    // The other half of pre-switching (NavEeRuntime::prepare, between frames): the system text.
    r.system_prepare_ms = runner.prepare_system_text(kd);
  }
  r.resident_deep_before_first = residency(*model, ks, L);
  const FrameTime first = timed_run(runner, frame, deep);
  const FrameTime warm = timed_run(runner, frame, deep);
  r.first_ms = first.wall_ms;
  r.first_prefill_ms = first.out.prefill_ms;
  r.warm_prefill_ms = warm.out.prefill_ms;
  r.first_tasks_ms = first.out.tasks_ms;
  r.warm_tasks_ms = warm.out.tasks_ms;
  r.system_tokens = runner.session().n_past();  // run() leaves the cache at the end of the system text
  r.first_faults = first.major_faults;
  r.warm_ms = warm.wall_ms;
  r.warm_faults = warm.major_faults;
  r.same_probs = first.out.tasks.size() == 1 && warm.out.tasks.size() == 1 &&
                 probs_identical(first.out.tasks[0], warm.out.tasks[0]);
  return r;
}

std::string pct(double r) { return r < 0 ? "n/a" : fmt::format("{:.1f}%", 100.0 * r); }

json bench_preswitch(const Options& o, const ModelFiles& f, const std::vector<navee::TaskDefinition>& tasks,
                     const navee::ImageRGB8& frame, bool& ok) {
  const auto clip = navee::ClipVisionModel::load(f.mmproj);
  int L = 0, ks = 0, kd = 0;
  uint64_t deep_bytes = 0;
  {
    const auto probe = navee::LlamaModel::load(f.text);  // unmapped again before the runs
    L = probe->n_layer();
    ks = navee::quarter_exits(L).front();
    kd = L;
    deep_bytes = blocks_bytes(*probe, ks, kd);
  }
  const uint64_t file_bytes = fs::file_size(f.text);
  int64_t n_rows = 0;
  const std::string rows = image_rows_text(*clip, frame, o.threads, n_rows);
  std::printf("\n(A) pre-switching: first frame after a switch from exit %d to exit %d of %d, file evicted from the page cache\n",
              ks, kd, L);
  std::printf("    model %s\n          %s, %.0f MiB; blocks %d..%d: %.1f MiB to page in\n", f.text.c_str(),
              f.text_desc.c_str(), static_cast<double>(file_bytes) / 1048576.0, ks, kd - 1,
              static_cast<double>(deep_bytes) / 1048576.0);
  std::printf("    mmproj %s (%s); frame: %s; task 'pedestrian' (first-token, whole frame)\n", f.mmproj_desc.c_str(),
              rows.c_str(), "640x360");
  std::printf("    %d repetitions, each on a fresh model map; median reported\n\n", o.reps_a);
  std::printf("    %-8s %3s %9s %9s %9s %9s %9s %10s %9s %9s\n", "mode", "rep", "res<Ks", "res>=Ks", "page-in", "res>=Ks",
              "first", "majflt", "warm", "stall");
  std::printf("    %-8s %3s %9s %9s %9s %9s %9s %10s %9s %9s\n", "", "", "evicted", "evicted", "ms", "at first", "ms",
              "first", "ms", "ms");

  std::vector<SwitchRun> runs;
  json j;
  const auto wall0 = Clock::now();
  const double user0 = user_cpu_ms();
  for (int rep = 0; rep < o.reps_a; ++rep) {
    for (const bool with : {false, true}) {
      SwitchRun r = one_switch(f, clip, tasks, frame, o.threads, ks, kd, with);
      std::printf("    %-8s %3d %9s %9s %9s %9s %9.0f %10ld %9.0f %9.0f\n", with ? "with" : "without", rep + 1,
                  pct(r.resident_shallow).c_str(), pct(r.resident_deep_after_evict).c_str(),
                  with ? fmt::format("{:.0f}", r.pagein_ms).c_str() : "-", pct(r.resident_deep_before_first).c_str(),
                  r.first_ms, r.first_faults, r.warm_ms, r.first_ms - r.warm_ms);
      std::fflush(stdout);
      if (r.resident_deep_after_evict < 0) {
        std::printf("    mincore cannot report residency here: (A) skipped\n");
        return {{"skipped", "mincore cannot report page-cache residency on this system"}};
      }
      if (r.resident_deep_after_evict > 0.5) {
        std::printf("    eviction did not work on this filesystem (%s of blocks >= Ks still resident after "
                    "POSIX_FADV_DONTNEED): (A) skipped\n",
                    pct(r.resident_deep_after_evict).c_str());
        return {{"skipped", fmt::format("POSIX_FADV_DONTNEED left {:.1f}% of the deep blocks resident",
                                        100.0 * r.resident_deep_after_evict)}};
      }
      if (!r.same_probs) {
        std::printf("    ERROR: the first and the warm frame at exit %d gave different probabilities\n", kd);
        ok = false;
      }
      runs.push_back(r);
    }
  }
  auto med = [&](bool with, auto field) {
    std::vector<double> v;
    for (const auto& r : runs)
      if (r.with == with) v.push_back(field(r));
    return median(v);
  };
  const double wo_first = med(false, [](const SwitchRun& r) { return r.first_ms; });
  const double wo_warm = med(false, [](const SwitchRun& r) { return r.warm_ms; });
  const double wo_stall = med(false, [](const SwitchRun& r) { return r.first_ms - r.warm_ms; });
  const double wi_first = med(true, [](const SwitchRun& r) { return r.first_ms; });
  const double wi_warm = med(true, [](const SwitchRun& r) { return r.warm_ms; });
  const double wi_stall = med(true, [](const SwitchRun& r) { return r.first_ms - r.warm_ms; });
  const double pagein = med(true, [](const SwitchRun& r) { return r.pagein_ms; });
  const double prepare = med(true, [](const SwitchRun& r) { return r.system_prepare_ms; });
  const double wo_stall_prefill = med(false, [](const SwitchRun& r) { return r.first_prefill_ms - r.warm_prefill_ms; });
  const double wi_stall_prefill = med(true, [](const SwitchRun& r) { return r.first_prefill_ms - r.warm_prefill_ms; });
  const double wo_stall_tasks = med(false, [](const SwitchRun& r) { return r.first_tasks_ms - r.warm_tasks_ms; });
  const double wi_stall_tasks = med(true, [](const SwitchRun& r) { return r.first_tasks_ms - r.warm_tasks_ms; });
  const double wo_faults = med(false, [](const SwitchRun& r) { return static_cast<double>(r.first_faults); });
  const double wi_faults = med(true, [](const SwitchRun& r) { return static_cast<double>(r.first_faults); });
  const double shallow = median([&] {
    std::vector<double> v;
    for (const auto& r : runs) v.push_back(r.shallow_warm_ms);
    return v;
  }());
  const double user_over_wall = (user_cpu_ms() - user0) / ms_since(wall0);
  const double mb = static_cast<double>(deep_bytes) / 1e6;
  std::printf("\n    %-34s %12s %12s\n", "median over repetitions", "without", "with");
  std::printf("    %-34s %12.0f %12.0f\n", "first frame at exit L, ms", wo_first, wi_first);
  std::printf("    %-34s %12.0f %12.0f\n", "warm frame at exit L (floor), ms", wo_warm, wi_warm);
  std::printf("    %-34s %12.0f %12.0f\n", "stall = first - warm, ms", wo_stall, wi_stall);
  std::printf("    %-34s %12.0f %12.0f\n", "  of it in prefill (system + image)", wo_stall_prefill, wi_stall_prefill);
  std::printf("    %-34s %12.0f %12.0f\n", "  of it in the task's question", wo_stall_tasks, wi_stall_tasks);
  std::printf("    %-34s %12.0f %12.0f\n", "major page faults, first frame", wo_faults, wi_faults);
  std::printf("    %-34s %12s %12.0f\n", "background page-in, ms", "-", pagein);
  std::printf("    %-34s %12s %12.0f\n", "system text deepened ahead, ms", "-", prepare);
  std::printf("    %-34s %12.1f %12.1f\n", "MB of blocks paged (Ks..L-1)", mb, mb);
  std::printf("    %-34s %12s %12.0f\n", "page-in throughput, MB/s", "-", pagein > 0 ? mb / (pagein / 1000.0) : 0.0);
  std::printf("    warm frame at the shallow exit %d: %.0f ms; user/wall CPU over (A): %.2f of %d threads\n", ks,
              shallow, user_over_wall, o.threads);
  std::printf("    (without pre-switching the first deep frame also deepens the kept system text, %lld tokens,\n"
              "    through blocks %d..%d; with it, that is done between frames, as NavEeRuntime::prepare does)\n",
              static_cast<long long>(runs.front().system_tokens), ks, kd - 1);

  j["model"] = f.text.string();
  j["model_desc"] = f.text_desc;
  j["model_bytes"] = file_bytes;
  j["mmproj"] = f.mmproj_desc;
  j["image_rows"] = n_rows;
  j["n_layer"] = L;
  j["shallow_exit"] = ks;
  j["deep_exit"] = kd;
  j["paged_bytes"] = deep_bytes;
  j["repetitions"] = o.reps_a;
  j["user_over_wall"] = user_over_wall;
  j["system_tokens"] = runs.front().system_tokens;
  j["median"] = {{"without",
                  {{"first_ms", wo_first}, {"warm_ms", wo_warm}, {"stall_ms", wo_stall}, {"stall_prefill_ms", wo_stall_prefill},
                   {"stall_tasks_ms", wo_stall_tasks}, {"first_major_faults", wo_faults}}},
                 {"with",
                  {{"first_ms", wi_first}, {"warm_ms", wi_warm}, {"stall_ms", wi_stall}, {"stall_prefill_ms", wi_stall_prefill},
                   {"stall_tasks_ms", wi_stall_tasks}, {"first_major_faults", wi_faults}, {"pagein_ms", pagein},
                   {"system_prepare_ms", prepare}}},
                 {"shallow_warm_ms", shallow}};
  json rs = json::array();
  for (const auto& r : runs)
    rs.push_back({{"mode", r.with ? "with" : "without"},
                  {"shallow_warm_ms", r.shallow_warm_ms},
                  {"resident_below_ks_after_evict", r.resident_shallow},
                  {"resident_from_ks_after_evict", r.resident_deep_after_evict},
                  {"resident_from_ks_before_first", r.resident_deep_before_first},
                  {"pagein_ms", r.pagein_ms},
                  {"pagein_blocks", r.pagein_blocks},
                  {"pagein_major_faults", r.pagein_faults},
                  {"first_ms", r.first_ms},
                  {"first_prefill_ms", r.first_prefill_ms},
                  {"first_tasks_ms", r.first_tasks_ms},
                  {"warm_prefill_ms", r.warm_prefill_ms},
                  {"warm_tasks_ms", r.warm_tasks_ms},
                  {"first_major_faults", r.first_faults},
                  {"warm_ms", r.warm_ms},
                  {"warm_major_faults", r.warm_faults},
                  {"first_equals_warm_probs", r.same_probs}});
  j["runs"] = rs;
  return j;
}

// ---------------------------------------------------------------------------------------------- (B)

struct Split {
  double total = 0, vision = 0, prefill = 0, tasks = 0;
};

Split split_of(const MultiTaskOutput& out, double wall_ms) {
  return {wall_ms, out.preprocess_ms + out.vision_ms, out.prefill_ms, out.tasks_ms};
}

// Two runners over the same model and mmproj: one runs shared, one separately, so that their runs can
// alternate (machine load drifts; a block of one then a block of the other would carry the drift into
// the comparison) without run_separately emptying the shared runner's kept system text.
json bench_shared_one(const Options& o, const std::string& label, MultiTaskRunner& shared_runner,
                      MultiTaskRunner& separate_runner, const navee::ImageRGB8& frame,
                      const std::vector<TaskRequest>& req, bool warm_up, bool& ok) {
  // Warm: weights paged in, buffers grown, the shared runner's system text in its cache (steady state).
  // A later configuration on the same runners finds all of that done already.
  if (warm_up) {
    (void)separate_runner.run_separately(frame, req);
    (void)shared_runner.run(frame, req);
  }
  std::vector<Split> sep, shr;
  std::vector<MultiTaskOutput> sep_out, shr_out;
  double wall_ms = 0, user_ms = 0;
  const double user0 = user_cpu_ms();
  for (int r = 0; r < o.reps_b; ++r) {
    const bool shared_first = r % 2 == 0;
    for (const bool shared : {shared_first, !shared_first}) {
      const auto t0 = Clock::now();
      auto out = shared ? shared_runner.run(frame, req) : separate_runner.run_separately(frame, req);
      const double ms = ms_since(t0);
      wall_ms += ms;
      (shared ? shr : sep).push_back(split_of(out, ms));
      (shared ? shr_out : sep_out).push_back(std::move(out));
    }
  }
  user_ms = user_cpu_ms() - user0;
  // Every repetition of each against the first separate run: bit for bit.
  const auto& ref = sep_out.front();
  int mismatches = 0;
  for (const auto* outs : {&sep_out, &shr_out})
    for (const auto& out : *outs)
      for (size_t i = 0; i < req.size(); ++i)
        if (out.tasks.size() != req.size() || !probs_identical(out.tasks[i], ref.tasks[i])) ++mismatches;

  auto med = [](const std::vector<Split>& v, double Split::*f) {
    std::vector<double> x;
    for (const auto& s : v) x.push_back(s.*f);
    return median(x);
  };
  auto least = [](const std::vector<Split>& v, double Split::*f) {
    double m = v.front().*f;
    for (const auto& s : v) m = std::min(m, s.*f);
    return m;
  };
  std::printf("\n    %s: %zu requests (median of %d, warm, alternating; user/wall CPU %.2f of %d threads)\n",
              label.c_str(), req.size(), o.reps_b, wall_ms > 0 ? user_ms / wall_ms : 0.0, o.threads);
  std::printf("    %-10s %10s %10s %9s   %10s %10s %9s\n", "ms", "separate", "shared", "saving", "min sep", "min shr",
              "saving");
  json parts;
  for (const auto& [name, f] : {std::pair{"vision", &Split::vision}, std::pair{"prefill", &Split::prefill},
                                std::pair{"tasks", &Split::tasks}, std::pair{"total", &Split::total}}) {
    const double a = med(sep, f), b = med(shr, f), a1 = least(sep, f), b1 = least(shr, f);
    const double saving = a > 0 ? 1.0 - b / a : 0.0, saving_min = a1 > 0 ? 1.0 - b1 / a1 : 0.0;
    std::printf("    %-10s %10.1f %10.1f %8.1f%%   %10.1f %10.1f %8.1f%%\n", name, a, b, 100.0 * saving, a1, b1,
                100.0 * saving_min);
    json sep_all = json::array(), shr_all = json::array();
    for (const auto& x : sep) sep_all.push_back(x.*f);
    for (const auto& x : shr) shr_all.push_back(x.*f);
    parts[name] = {{"separate_ms", a}, {"shared_ms", b}, {"saving", saving}, {"separate_min_ms", a1},
                   {"shared_min_ms", b1}, {"saving_min", saving_min}, {"separate_all_ms", sep_all},
                   {"shared_all_ms", shr_all}};
  }
  std::printf("    %-28s %-8s %5s %-44s %s\n", "task", "view", "exit", "probs (shared)", "identical");
  json tj = json::array();
  for (size_t i = 0; i < req.size(); ++i) {
    std::string probs;
    for (const auto& [name, p] : shr_out.front().tasks[i].probs) probs += fmt::format("{}={:.6f} ", name, p);
    bool same = true;
    for (const auto* outs : {&sep_out, &shr_out})
      for (const auto& out : *outs) same = same && out.tasks.size() == req.size() && probs_identical(out.tasks[i], ref.tasks[i]);
    std::printf("    %-28s %-8s %5d %-44s %s\n", req[i].task.c_str(), req[i].roi ? "roi" : "frame", req[i].exit_layer,
                probs.c_str(), same ? "yes" : "NO");
    tj.push_back({{"task", req[i].task}, {"exit", req[i].exit_layer}, {"roi", req[i].roi.has_value()},
                  {"probs", shr_out.front().tasks[i].probs}, {"identical", same}});
  }
  if (mismatches > 0) {
    std::printf("    ERROR: %d task results differ between shared and separate runs (bit for bit)\n", mismatches);
    ok = false;
  }
  return {{"label", label}, {"requests", req.size()}, {"repetitions", o.reps_b}, {"ms", parts}, {"tasks", tj},
          {"identical", mismatches == 0}, {"user_over_wall", wall_ms > 0 ? user_ms / wall_ms : 0.0}};
}

json bench_shared(const Options& o, const ModelFiles& f, const std::vector<navee::TaskDefinition>& tasks,
                  const navee::ImageRGB8& frame, bool& ok) {
  const auto model = navee::LlamaModel::load(f.text);
  const auto clip = navee::ClipVisionModel::load(f.mmproj);
  const int L = model->n_layer();
  const auto q = navee::quarter_exits(L);
  const int e4 = q.front(), e2 = q.size() >= 2 ? q[1] : L;  // L/4 and L/2
  int64_t n_rows = 0;
  const std::string rows = image_rows_text(*clip, frame, o.threads, n_rows);
  std::printf("\n(B) shared multi-task inference: MultiTaskRunner::run vs run_separately\n");
  std::printf("    model %s (%d blocks)\n    mmproj %s; frame 640x360: %s\n", f.text_desc.c_str(), L,
              f.mmproj_desc.c_str(), rows.c_str());
  MultiTaskOptions mo;
  mo.n_threads = o.threads;
  mo.n_ctx = model->hparams().n_ctx_train > 0 ? std::min<int64_t>(model->hparams().n_ctx_train, 4096) : 4096;
  mo.prefetch_depth = L;
  MultiTaskRunner shared_runner(model, clip, tasks, mo), separate_runner(model, clip, tasks, mo);
  json j;
  const std::vector<TaskRequest> three{{"pedestrian", e4, std::nullopt, "", ""},
                                       {"vehicle", e2, std::nullopt, "", ""},
                                       {"animal", L, std::nullopt, "", ""}};
  std::vector<TaskRequest> four = three;
  // A traffic light's ROI near the top right of the frame, as a map-based detector would give it.
  four.push_back({"traffic_light_state", e2, navee::BoundingBox{452, 40, 24, 60}, "", ""});
  {
    const navee::ImageRGB8 view = navee::crop_for_task(navee::find_task(tasks, "traffic_light_state"), four.back().roi, frame);
    int64_t roi_rows = 0;
    const std::string r = image_rows_text(*clip, view, o.threads, roi_rows);
    std::printf("    box task's view: ROI 24x60 at (452, 40), crop %dx%d: %s\n", view.width, view.height, r.c_str());
    j["roi_image_rows"] = roi_rows;
  }
  j["model"] = f.text_desc;
  j["mmproj"] = f.mmproj_desc;
  j["image_rows"] = n_rows;
  j["n_layer"] = L;
  j["configs"] = json::array(
      {bench_shared_one(o, "3 frame tasks", shared_runner, separate_runner, frame, three, true, ok),
       bench_shared_one(o, "3 frame tasks + 1 box task (ROI)", shared_runner, separate_runner, frame, four, false, ok)});
  return j;
}

int run(const Options& o) {
  const std::string cpu = cpu_model_name(), date = utc_now();
  std::printf("bench_runtime: %s, %s, %d threads (%u online), kernels %s\n", date.c_str(), cpu.c_str(), o.threads,
              std::thread::hardware_concurrency(), std::string(navee::isa_name(navee::active_isa())).c_str());
  std::string image_source;
  const navee::ImageRGB8 frame = camera_frame(o, image_source);
  std::printf("frame: %s\n", image_source.c_str());
  const auto tasks = load_bench_tasks();
  bool ok = true;
  json j{{"date", date}, {"cpu", cpu}, {"threads", o.threads},
         {"kernels", std::string(navee::isa_name(navee::active_isa()))}, {"frame", image_source}};
  std::optional<ModelFiles> big;
  if (!o.skip_a || o.b_big) big = ensure_models(o.dir, "tinyllama", o.type, o.tile);
  if (!o.skip_a) j["preswitch"] = bench_preswitch(o, *big, tasks, frame, ok);
  if (!o.skip_b) {
    json b = json::array();
    b.push_back(bench_shared(o, ensure_models(o.dir, "tiny-llava", "f16", 336), tasks, frame, ok));
    if (o.b_big) b.push_back(bench_shared(o, *big, tasks, frame, ok));
    j["shared"] = b;
  }
  j["ok"] = ok;
  if (!o.json_out.empty()) {
    std::ofstream out(o.json_out, std::ios::binary);
    out << j.dump(2) << "\n";
    if (!out) fail("{}: cannot write", o.json_out.string());
    std::printf("\nwrote %s\n", o.json_out.c_str());
  }
  if (!ok) std::fprintf(stderr, "bench_runtime: FAILED: results differ where they must be identical (see above)\n");
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress shows through `| tee` during a minutes-long run
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_runtime: error: %s\n", e.what());
    return 1;
  }
}
