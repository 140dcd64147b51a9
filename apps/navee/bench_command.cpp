// `navee bench`: times any GGUF the way llama.cpp's llama-bench does, so that the two can be run side by
// side on the same file (scripts/bench-peer): "pp N" evaluates an N-token prompt from an empty cache,
// "tg N" generates N tokens one at a time from an empty cache (random token ids, logits of each step);
// one untimed warm-up of each first, then --repeats runs, reported as mean +- sample stddev of tokens/s.
// With --mmproj, one 336x336 tile through the CLIP encoder (what llama.cpp's llama-cliptime times).
// Every row also reports the process's CPU time against wall time (on a shared machine, user/wall far
// below the thread count means the numbers are low because the cores were taken), and the run ends with
// resident memory (VmRSS, VmHWM) against file size + KV cache, and the CPU the idle pool burns between
// two calls (it must sleep, not spin).

#include "cli_util.hpp"
#include "commands.hpp"
#include "session_util.hpp"

#include <navee/core/error.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/decoder_session.hpp>
#include <navee/model/llama_model.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace navee::cli {

// Named rather than anonymous: the command's files compile in unity batches, where file-local names of
// different files meet.
namespace bench_command {

struct BenchArgs {
  std::string model, mmproj, jsonl_out, vision_precision;
  std::vector<int> n_prompt{512};
  std::vector<int> n_gen{128};
  std::vector<int> threads;
  int repeats = 5;
  int idle_ms = 500;
};

double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// User + system CPU seconds of the whole process (every pool thread).
double cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// A "VmRSS:" style line of /proc/self/status in bytes (0 when absent, e.g. not Linux).
uint64_t proc_status_bytes(const std::string& key) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key + ":", 0) == 0) return std::stoull(line.substr(key.size() + 1)) * 1024;  // "  1234 kB"
  return 0;
}

// llama_ftype names as llama-bench prints them (general.file_type).
std::string file_type_name(const gguf::Reader& f) {
  const std::optional<int64_t> t = f.get_int("general.file_type");
  if (!t) return "?";
  switch (*t) {
    case 0: return "all F32";
    case 1: return "F16";
    case 2: return "Q4_0";
    case 3: return "Q4_1";
    case 7: return "Q8_0";
    case 8: return "Q5_0";
    case 9: return "Q5_1";
    case 10: return "Q2_K - Medium";
    case 11: return "Q3_K - Small";
    case 12: return "Q3_K - Medium";
    case 13: return "Q3_K - Large";
    case 14: return "Q4_K - Small";
    case 15: return "Q4_K - Medium";
    case 16: return "Q5_K - Small";
    case 17: return "Q5_K - Medium";
    case 18: return "Q6_K";
    case 32: return "BF16";
    default: return fmt::format("file type {}", *t);
  }
}

struct Stats {
  double mean = 0, stddev = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  for (const double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0;
    for (const double x : v) ss += (x - s.mean) * (x - s.mean);
    s.stddev = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return s;
}

struct TestResult {
  std::string test;  // "pp512", "tg128", "clip tile"
  int threads = 0;
  std::vector<double> samples;  // tokens/s (ms per tile for the vision row)
  double wall_s = 0, cpu_s = 0;
};

std::vector<int32_t> random_tokens(int n, int64_t n_vocab, std::mt19937& rng) {
  std::uniform_int_distribution<int32_t> pick(0, static_cast<int32_t>(n_vocab - 1));
  std::vector<int32_t> ids(static_cast<size_t>(n));
  for (auto& id : ids) id = pick(rng);
  return ids;
}

// One pp or tg run from an empty cache; returns seconds.
double run_once(DecoderSession& s, bool prompt, int n, std::mt19937& rng) {
  s.truncate(0);
  const std::vector<int32_t> ids = random_tokens(n, s.model().n_vocab(), rng);
  const double t0 = seconds_now();
  if (prompt) {
    (void)s.eval_tokens(ids);
  } else {
    for (const int32_t id : ids) (void)s.eval_tokens(std::span<const int32_t>(&id, 1));
  }
  return seconds_now() - t0;
}

TestResult time_text(DecoderSession& s, bool prompt, int n, int repeats, std::mt19937& rng) {
  TestResult r;
  r.test = fmt::format("{}{}", prompt ? "pp" : "tg", n);
  r.threads = s.pool().size();
  (void)run_once(s, prompt, prompt ? n : 1, rng);  // warm-up, as llama-bench's
  const double cpu0 = cpu_seconds(), wall0 = seconds_now();
  for (int i = 0; i < repeats; ++i) r.samples.push_back(n / run_once(s, prompt, n, rng));
  r.wall_s = seconds_now() - wall0;
  r.cpu_s = cpu_seconds() - cpu0;
  return r;
}

TestResult time_vision(const ClipVisionModel& clip, int threads, int repeats) {
  ThreadPool pool(threads);
  // Normalised pixels of a plausible range; the values do not change the cost.
  std::vector<float> pixels(static_cast<size_t>(clip.tile_floats()));
  for (size_t i = 0; i < pixels.size(); ++i)
    pixels[i] = static_cast<float>(static_cast<int>(i * 2654435761u % 4001) - 2000) / 1000.0f;
  std::vector<float> out;
  auto once = [&] {
    const double t0 = seconds_now();
    out = clip.encode(pixels, 1, pool);
    return (seconds_now() - t0) * 1e3;
  };
  TestResult r;
  r.test = fmt::format("clip tile {}x{}", clip.hparams().image_size, clip.hparams().image_size);
  r.threads = threads;
  (void)once();  // pages the weights in
  const double cpu0 = cpu_seconds(), wall0 = seconds_now();
  for (int i = 0; i < repeats; ++i) r.samples.push_back(once());
  r.wall_s = seconds_now() - wall0;
  r.cpu_s = cpu_seconds() - cpu0;
  if (out.empty()) fail("{}: the encoder returned nothing", clip.file().display_name());
  return r;
}

// CPU time of the process while a session that has just run sits idle for idle_ms: the pool's workers
// spin for a few milliseconds after a call and must then sleep.
double idle_cpu_ms(DecoderSession& s, int idle_ms, std::mt19937& rng) {
  (void)run_once(s, false, 1, rng);
  const double cpu0 = cpu_seconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(idle_ms));
  const double used = (cpu_seconds() - cpu0) * 1e3;
  (void)run_once(s, false, 1, rng);  // the pool still answers after sleeping
  return used;
}

std::string table_row(const std::string& model, const std::string& size, const std::string& params,
                      const std::string& backend, const TestResult& r, bool ms) {
  const Stats st = stats(r.samples);
  const std::string value = ms ? fmt::format("{:.1f} ± {:.1f} ms", st.mean, st.stddev)
                               : fmt::format("{:.2f} ± {:.2f}", st.mean, st.stddev);
  return fmt::format("| {:<28} | {:>10} | {:>7} | {:<12} | {:>7} | {:>14} | {:>20} | {:>9.2f} |\n", model, size, params,
                     backend, r.threads, r.test, value, r.wall_s > 0 ? r.cpu_s / r.wall_s : 0.0);
}

// One flat record per line (as llama-bench -o jsonl), so that scripts/bench-peer reads both alike.
nlohmann::json result_json(const std::string& kind, const TestResult& r) {
  const Stats st = stats(r.samples);
  return {{"kind", kind},     {"test", r.test},       {"n_threads", r.threads}, {"samples", r.samples},
          {"avg", st.mean},   {"stddev", st.stddev},  {"wall_s", r.wall_s},     {"cpu_s", r.cpu_s}};
}

void print_table_header() {
  std::printf("| %-28s | %10s | %7s | %-12s | %7s | %14s | %20s | %9s |\n", "model", "size", "params", "backend",
              "threads", "test", "t/s", "cpu/wall");
  std::printf("| %s | %s | %s | %s | %s | %s | %s | %s |\n", std::string(28, '-').c_str(), std::string(10, '-').c_str(),
              std::string(7, '-').c_str(), std::string(12, '-').c_str(), std::string(7, '-').c_str(),
              std::string(14, '-').c_str(), std::string(20, '-').c_str(), std::string(9, '-').c_str());
  std::fflush(stdout);
}

std::string gib(uint64_t bytes) { return fmt::format("{:.2f} GiB", static_cast<double>(bytes) / (1u << 30)); }

struct TextOutcome {
  uint64_t kv_bytes = 0;
  int n_ctx = 0;
};

// pp and tg at every thread count, one session per count (its pool), the cache cleared between runs.
TextOutcome bench_text(const BenchArgs& a, const std::vector<int>& threads, std::vector<nlohmann::json>& records) {
  const auto model = LlamaModel::load(a.model);
  const gguf::Reader& f = model->file();
  // Matrix weights other than token_embd: what a token's products multiply (2 ops per weight) and what
  // decode streams once per token (token_embd is read one row per token).
  int64_t params = 0, matmul_params = 0;
  uint64_t streamed = 0;
  for (const auto& t : f.tensors()) {
    params += t.n_elements();
    if (t.ne.size() >= 2 && t.name != "token_embd.weight") {
      matmul_params += t.n_elements();
      streamed += t.nbytes;
    }
  }
  if (f.find_tensor("output.weight") == nullptr) {  // tied head: token_embd is multiplied and streamed too
    const auto& e = f.require_tensor("token_embd.weight");
    matmul_params += e.n_elements();
    streamed += e.nbytes;
  }
  const uint64_t file_bytes = std::filesystem::file_size(a.model);
  const std::string name = fmt::format("{} {:.2f}B {}", f.get_string("general.architecture").value_or("?"),
                                       static_cast<double>(params) * 1e-9, file_type_name(f));
  const std::string backend = fmt::format("CPU {}", isa_name(active_isa()));
  TextOutcome o;
  o.n_ctx = 1;
  for (const int n : a.n_prompt) o.n_ctx = std::max(o.n_ctx, n);
  for (const int n : a.n_gen) o.n_ctx = std::max(o.n_ctx, n);
  std::printf("model %s: %s, %s, %d blocks, vocab %lld; %d repeats\n\n", a.model.c_str(), name.c_str(),
              human_bytes(file_bytes).c_str(), model->n_layer(), static_cast<long long>(model->n_vocab()), a.repeats);
  print_table_header();
  records.push_back({{"kind", "model"}, {"model", a.model}, {"name", name}, {"file_bytes", file_bytes},
                     {"params", params}, {"matmul_params", matmul_params}, {"streamed_bytes", streamed},
                     {"kernels", isa_name(active_isa())}, {"repeats", a.repeats}});
  std::mt19937 rng(1234);
  for (const int t : threads) {
    SessionOptions so;
    so.n_ctx = o.n_ctx;
    so.n_threads = t;
    DecoderSession session(model, so);
    o.kv_bytes = std::max(o.kv_bytes, session.kv_cache_bytes());
    std::vector<TestResult> rows;
    for (const int n : a.n_prompt)
      if (n > 0) rows.push_back(time_text(session, true, n, a.repeats, rng));
    for (const int n : a.n_gen)
      if (n > 0) rows.push_back(time_text(session, false, n, a.repeats, rng));
    for (const auto& r : rows) {
      std::printf("%s", table_row(name, gib(file_bytes), fmt::format("{:.2f} B", static_cast<double>(params) * 1e-9),
                                  backend, r, false)
                            .c_str());
      std::fflush(stdout);
      records.push_back(result_json("text", r));
    }
    if (t > 1 && a.idle_ms > 0)
      records.push_back({{"kind", "idle"}, {"n_threads", t}, {"idle_ms", a.idle_ms},
                         {"cpu_ms", idle_cpu_ms(session, a.idle_ms, rng)}});
  }
  return o;
}

// Multiply-adds of one tile, counted as 2 ops each: every matrix of the vision blocks over all tokens
// (patches + class token), the projector over the patches, and the two attention products per block.
double clip_tile_gflop(const ClipVisionModel& clip) {
  const auto& hp = clip.hparams();
  const int64_t side = hp.image_size / hp.patch_size;
  const double n_tok = static_cast<double>(side * side + 1);
  double flop = 0;
  for (const auto& t : clip.file().tensors()) {
    if (t.ne.size() != 2 || t.ne[1] <= 1) continue;
    if (t.name.rfind("v.blk.", 0) == 0) flop += 2.0 * static_cast<double>(t.n_elements()) * n_tok;
    else if (t.name.rfind("mm.", 0) == 0) flop += 2.0 * static_cast<double>(t.n_elements()) * (n_tok - 1);
  }
  flop += 4.0 * n_tok * n_tok * static_cast<double>(hp.n_embd) * hp.n_layer;
  return flop * 1e-9;
}

void run(const BenchArgs& a) {
  if (a.model.empty() && a.mmproj.empty()) fail("bench: give --model, --mmproj or both");
  if (a.repeats < 1) fail("--repeats {}: expected at least 1", a.repeats);
  for (const int n : a.n_prompt)
    if (n < 0) fail("-p {}: expected a prompt length >= 0 (0 skips the test)", n);
  for (const int n : a.n_gen)
    if (n < 0) fail("-n {}: expected a token count >= 0 (0 skips the test)", n);
  std::vector<int> threads = a.threads;
  if (threads.empty()) threads.push_back(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  for (const int t : threads)
    if (t < 1) fail("-t {}: expected at least 1 thread", t);

  std::vector<nlohmann::json> records;
  TextOutcome text;
  if (!a.model.empty()) text = bench_text(a, threads, records);

  uint64_t mmproj_bytes = 0;
  if (!a.mmproj.empty()) {
    const GemmPrecision precision = parse_vision_precision(a.vision_precision);
    const auto clip = ClipVisionModel::load(a.mmproj, precision);
    mmproj_bytes = std::filesystem::file_size(a.mmproj);
    if (a.model.empty()) print_table_header();
    // "bf16" only where the products really run on bf16 pairs (elsewhere the mode runs the exact path).
    const bool pairs = gemm_runs_bf16(clip->block(0).fc1.w.type, precision);
    const std::string backend = fmt::format("CPU {}{}", isa_name(active_isa()), pairs ? " bf16" : "");
    const double gflop = clip_tile_gflop(*clip);
    for (const int t : threads) {
      const TestResult r = time_vision(*clip, t, a.repeats);
      std::printf("%s", table_row("clip " + std::filesystem::path(a.mmproj).filename().string(), gib(mmproj_bytes), "-",
                                  backend, r, true)
                            .c_str());
      std::fflush(stdout);
      nlohmann::json j = result_json("vision_ms", r);
      j["gflop_per_tile"] = gflop;
      j["vision_precision"] = pairs ? "bf16" : "exact";
      records.push_back(j);
    }
  }

  const uint64_t rss = proc_status_bytes("VmRSS"), hwm = proc_status_bytes("VmHWM");
  const uint64_t file_bytes = a.model.empty() ? 0 : std::filesystem::file_size(a.model);
  const uint64_t budget = file_bytes + mmproj_bytes + text.kv_bytes;
  std::printf("\nmemory: VmRSS %s, VmHWM %s; files %s + KV cache %s (f16, %d positions) = %s; peak / that = %.2f\n",
              human_bytes(rss).c_str(), human_bytes(hwm).c_str(), human_bytes(file_bytes + mmproj_bytes).c_str(),
              human_bytes(text.kv_bytes).c_str(), text.n_ctx, human_bytes(budget).c_str(),
              budget > 0 ? static_cast<double>(hwm) / static_cast<double>(budget) : 0.0);
  for (const auto& i : records)
    if (i["kind"] == "idle")
      std::printf("idle pool (%d threads): %.1f ms CPU in %d ms asleep between two calls\n", i["n_threads"].get<int>(),
                  i["cpu_ms"].get<double>(), i["idle_ms"].get<int>());
  records.push_back({{"kind", "memory"}, {"vm_rss", rss}, {"vm_hwm", hwm}, {"kv_cache_bytes", text.kv_bytes},
                     {"file_bytes", file_bytes}, {"mmproj_bytes", mmproj_bytes}});
  if (!a.jsonl_out.empty()) {
    std::string out;
    for (const auto& r : records) out += r.dump() + "\n";
    write_text_file(a.jsonl_out, out);
  }
}

}  // namespace bench_command

void register_bench(CLI::App& app) {
  using namespace bench_command;
  auto* cmd = app.add_subcommand("bench", "time a GGUF as llama-bench does (pp N, tg N; tokens/s), memory, vision tile");
  auto a = std::make_shared<BenchArgs>();
  cmd->add_option("--model,-m", a->model, "GGUF model file (pp and tg tests)");
  cmd->add_option("--mmproj", a->mmproj, "mmproj GGUF: time one image tile through its CLIP encoder");
  cmd->add_option("--vision-precision", a->vision_precision, kVisionPrecisionHelp);
  cmd->add_option("-p,--n-prompt", a->n_prompt, "prompt lengths to time (0: none)")->delimiter(',')->capture_default_str();
  cmd->add_option("-n,--n-gen", a->n_gen, "generated token counts to time (0: none)")->delimiter(',')->capture_default_str();
  cmd->add_option("-t,--threads", a->threads, "thread counts, e.g. 1,2 (default: all cores)")->delimiter(',');
  cmd->add_option("-r,--repeats", a->repeats, "timed runs per test")->capture_default_str();
  cmd->add_option("--idle-ms", a->idle_ms, "idle time over which the pool's CPU use is measured (0: skip)")
      ->capture_default_str();
  cmd->add_option("--jsonl", a->jsonl_out, "write every sample, memory and idle CPU as JSON lines (one record each)");
  cmd->callback([a] { run(*a); });
}

}  // namespace navee::cli
