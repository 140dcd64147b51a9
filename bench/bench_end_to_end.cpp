// End-to-end benchmark of the engine core on real model shapes with random weights: prefill tokens/s
// (512-token prompt), decode tokens/s (32 tokens after it) and latency against exit layer
// (K = L/4, L/2, 3L/4, L), next to llama.cpp's numbers for the same shape, type and thread count.
//
// The models are deterministic (navee::write_random_llama), written once into --models-dir and reused.
// Wall time and user CPU time are both reported: the machine is shared, and a user/wall ratio far below
// the thread count means other work took the cores and the tokens/s are low for that reason.

#include "bench_machine.hpp"

#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/core/svg_chart.hpp>
#include <navee/ee/exit_latency.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/model/llama_model.hpp>
#include <navee/model/random_llama.hpp>

#include <fmt/format.h>

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using navee::fail;

struct Shape {
  std::string key;  // the --shapes name and file-name prefix
  navee::RandomLlamaSpec spec;
};

Shape make_shape(const std::string& key) {
  if (key != "tinyllama" && key != "vicuna7b") fail("--shapes: unknown shape '{}' (expected tinyllama or vicuna7b)", key);
  Shape s{key, navee::random_llama_preset(key)};
  s.spec.seed = 42;  // the same files as `navee-random-llama --preset <shape> --type <type>`
  return s;
}

void apply_type(navee::RandomLlamaSpec& spec, const std::string& type) {
  if (type != "f16" && type != "q8_0" && type != "q4_k_m")
    fail("--types: unknown type '{}' (expected f16, q8_0 or q4_k_m)", type);
  navee::set_random_llama_type(spec, type);
}

// llama.cpp (llama-bench, 2 threads, this machine class): prefill pp512 and decode tg32 tokens/s.
struct Reference {
  std::optional<double> prefill, decode;
};
Reference llama_cpp_reference(const std::string& shape, const std::string& type, int threads) {
  if (shape != "tinyllama" || threads != 2) return {};
  if (type == "q4_k_m") return {141.0, 55.0};
  if (type == "q8_0") return {58.0, 19.0};
  return {};
}

struct Options {
  std::vector<std::string> shapes{"tinyllama"};
  std::vector<std::string> types{"f16", "q8_0", "q4_k_m"};
  int threads = 2;
  int repeats = 3;
  int n_prompt = 512;
  int n_decode = 32;
  fs::path models_dir, out_dir;
};

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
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

using navee::bench::build_dir;

void usage() {
  std::puts(
      "bench_end_to_end [--shapes tinyllama,vicuna7b] [--types f16,q8_0,q4_k_m] [--threads 2] [--repeats 3]\n"
      "                 [--prompt 512] [--decode 32] [--models-dir DIR] [--out-dir DIR]\n"
      "Defaults: TinyLlama shape in f16, q8_0 and q4_k_m; models cached in BUILD/bench-models; results\n"
      "(bench.txt, bench.json, exit_latency.svg) in the current directory.\n"
      "Vicuna-7B is opt-in: its F16 file is 13.5 GB (generation takes minutes).");
}

Options parse(int argc, char** argv) {
  Options o;
  o.models_dir = build_dir() / "bench-models";
  o.out_dir = fs::current_path();
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      usage();
      std::exit(0);
    }
    if (i + 1 >= argc) fail("{}: missing value (see --help)", flag);
    const std::string v = argv[++i];
    if (flag == "--shapes") o.shapes = split_list(v);
    else if (flag == "--types") o.types = split_list(v);
    else if (flag == "--threads") o.threads = parse_int(flag, v, 1);
    else if (flag == "--repeats") o.repeats = parse_int(flag, v, 1);
    else if (flag == "--prompt") o.n_prompt = parse_int(flag, v, 1);
    else if (flag == "--decode") o.n_decode = parse_int(flag, v, 1);
    else if (flag == "--models-dir") o.models_dir = v;
    else if (flag == "--out-dir") o.out_dir = v;
    else fail("unknown option '{}' (see --help)", flag);
  }
  if (o.shapes.empty() || o.types.empty()) fail("--shapes and --types need at least one entry");
  for (const auto& s : o.shapes) (void)make_shape(s);
  navee::RandomLlamaSpec check;
  for (const auto& t : o.types) apply_type(check, t);  // unknown names fail now, not after an hour of benching
  return o;
}

double user_cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec) + static_cast<double>(u.ru_utime.tv_usec) * 1e-6;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A cached file is reused when it loads and has the shape asked for; anything else is rewritten.
bool cached_model_fits(const fs::path& path, const navee::RandomLlamaSpec& spec) {
  if (!fs::exists(path)) return false;
  try {
    const auto m = navee::LlamaModel::load(path);
    const auto& hp = m->hparams();
    return hp.n_layer == spec.n_layer && hp.n_embd == spec.n_embd && hp.n_vocab == spec.n_vocab &&
           hp.n_ff == spec.n_ff && hp.n_head == spec.n_head && hp.n_head_kv == spec.n_head_kv;
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "bench: %s: unusable cached model (%s); rewriting it\n", path.c_str(), e.what());
    return false;
  }
}

struct Result {
  std::string shape, type, file;
  uint64_t bytes = 0;
  int n_layer = 0;
  std::vector<navee::ExitLatencyRow> rows;
  Reference ref;
  double wall_s = 0, user_s = 0, generate_s = 0;
  const navee::ExitLatencyRow& full() const { return rows.back(); }  // quarter_exits ends at L
};

Result bench_one(const Options& o, const std::string& shape_key, const std::string& type) {
  Shape shape = make_shape(shape_key);
  apply_type(shape.spec, type);
  Result r;
  r.shape = shape_key;
  r.type = type;
  const fs::path path = o.models_dir / fmt::format("{}-{}.gguf", shape_key, type);
  r.file = path.string();
  if (!cached_model_fits(path, shape.spec)) {
    std::fprintf(stderr, "bench: writing %s: %s\n", path.c_str(), navee::describe(shape.spec).c_str());
    const auto t0 = std::chrono::steady_clock::now();
    navee::write_random_llama(path, shape.spec);
    r.generate_s = seconds_since(t0);
    std::fprintf(stderr, "bench: wrote %s in %.1f s\n", path.c_str(), r.generate_s);
  }
  r.bytes = fs::file_size(path);
  const auto model = navee::LlamaModel::load(path);
  r.n_layer = model->n_layer();
  r.ref = llama_cpp_reference(shape_key, type, o.threads);

  navee::ExitLatencyOptions eo;
  eo.n_prompt = o.n_prompt;
  eo.n_decode = o.n_decode;
  eo.repeats = o.repeats;
  eo.n_threads = o.threads;
  navee::Progress progress(fmt::format("{} {}", shape_key, type),
                           static_cast<int64_t>(navee::quarter_exits(r.n_layer).size()) * o.repeats, "runs");
  const double user0 = user_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  r.rows = navee::measure_exit_latency(model, eo, &progress);
  r.wall_s = seconds_since(t0);
  r.user_s = user_cpu_seconds() - user0;
  progress.finish();
  return r;
}

std::string opt_num(std::optional<double> v) { return v ? fmt::format("{:.0f}", *v) : "-"; }
std::string ratio(double ours, std::optional<double> ref) {
  return ref && *ref > 0 ? fmt::format("{:.2f}x", ours / *ref) : "-";
}

std::string summary_table(const std::vector<Result>& results) {
  std::string s = fmt::format("{:<10} {:<7} {:>8} | {:>9} {:>9} {:>6} | {:>9} {:>9} {:>6} | {:>7} {:>7} {:>5}\n",
                              "shape", "type", "GiB", "prefill/s", "llama.cpp", "ratio", "decode/s", "llama.cpp",
                              "ratio", "wall s", "user s", "u/w");
  for (const auto& r : results) {
    const auto& f = r.full();
    s += fmt::format("{:<10} {:<7} {:>8.2f} | {:>9.1f} {:>9} {:>6} | {:>9.1f} {:>9} {:>6} | {:>7.1f} {:>7.1f} {:>5.2f}\n",
                     r.shape, r.type, static_cast<double>(r.bytes) / (1024.0 * 1024.0 * 1024.0),
                     f.prefill_tokens_per_s(), opt_num(r.ref.prefill), ratio(f.prefill_tokens_per_s(), r.ref.prefill),
                     f.decode_tokens_per_s(), opt_num(r.ref.decode), ratio(f.decode_tokens_per_s(), r.ref.decode),
                     r.wall_s, r.user_s, r.wall_s > 0 ? r.user_s / r.wall_s : 0.0);
  }
  return s;
}

using navee::bench::cpu_model_name;
using navee::bench::utc_now;

std::string json_opt(std::optional<double> v) { return v ? fmt::format("{:.1f}", *v) : "null"; }

std::string results_json(const Options& o, const std::vector<Result>& results, const std::string& date) {
  std::string s = fmt::format(
      "{{\"date\": \"{}\", \"cpu\": \"{}\", \"kernels\": \"{}\", \"threads\": {}, \"repeats\": {}, \"n_prompt\": {}, "
      "\"n_decode\": {}, \"models\": [",
      date, navee::xml_escape(cpu_model_name()), navee::isa_name(navee::active_isa()), o.threads, o.repeats,
      o.n_prompt, o.n_decode);
  for (size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    std::string exits = navee::exit_latency_json(r.rows, r.n_layer);
    while (!exits.empty() && exits.back() == '\n') exits.pop_back();
    s += fmt::format(
        "{}\n  {{\"shape\": \"{}\", \"type\": \"{}\", \"bytes\": {}, \"prefill_tokens_per_s\": {:.2f}, "
        "\"decode_tokens_per_s\": {:.2f}, \"llama_cpp_prefill_tokens_per_s\": {}, \"llama_cpp_decode_tokens_per_s\": {}, "
        "\"wall_s\": {:.2f}, \"user_cpu_s\": {:.2f}, \"generate_s\": {:.2f}, \"exit_latency\": {}}}",
        i ? "," : "", r.shape, r.type, r.bytes, r.full().prefill_tokens_per_s(), r.full().decode_tokens_per_s(),
        json_opt(r.ref.prefill), json_opt(r.ref.decode), r.wall_s, r.user_s, r.generate_s, exits);
  }
  return s + "\n]}\n";
}

// One chart, one line per model: total latency (prefill + all decoded tokens) against exit layer.
std::string results_svg(const Options& o, const std::vector<Result>& results) {
  std::vector<navee::ChartSeries> series;
  for (const auto& r : results) {
    navee::ChartSeries c;
    c.name = fmt::format("{} {}", r.shape, r.type);
    for (const auto& row : r.rows) {
      c.x.push_back(row.exit_layer);
      c.y.push_back(row.total_ms() / 1000.0);
    }
    series.push_back(std::move(c));
  }
  navee::ChartSpec spec;
  spec.title = fmt::format("Latency against exit layer ({}-token prefill + {} decoded, {} threads)", o.n_prompt,
                           o.n_decode, o.threads);
  spec.x_label = "exit layer K";
  spec.y_label = "total latency (s)";
  spec.integer_x = true;
  return navee::svg_line_chart(spec, series);
}

void write_text(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) fail("{}: cannot write", tmp.string());
    out << text;
    if (!out.flush()) fail("{}: write failed", tmp.string());
  }
  fs::rename(tmp, path);
}

int run(const Options& o) {
  fs::create_directories(o.models_dir);
  fs::create_directories(o.out_dir);
  const std::string date = utc_now();
  std::string header = fmt::format(
      "navee end-to-end bench, {}\ncpu {}; kernels {}; {} threads; prompt {} tokens, then {} decoded; median of {}\n"
      "models {}\n\n",
      date, cpu_model_name(), navee::isa_name(navee::active_isa()), o.threads, o.n_prompt, o.n_decode, o.repeats,
      o.models_dir.string());
  std::fputs(header.c_str(), stdout);
  std::fflush(stdout);

  std::vector<Result> results;
  std::string details;
  for (const auto& shape : o.shapes)
    for (const auto& type : o.types) {
      results.push_back(bench_one(o, shape, type));
      const auto& r = results.back();
      const std::string d = fmt::format("{} {} ({} blocks, {:.2f} GiB): {:.1f} s wall, {:.1f} s user CPU\n{}\n", shape,
                                        type, r.n_layer, static_cast<double>(r.bytes) / (1024.0 * 1024.0 * 1024.0),
                                        r.wall_s, r.user_s, navee::format_exit_latency_table(r.rows, r.n_layer));
      std::fputs(d.c_str(), stdout);
      std::fflush(stdout);
      details += d;
    }
  const std::string table = summary_table(results);
  std::fputs(("full model (K = L); llama.cpp: llama-bench pp512 / tg32, same thread count\n" + table).c_str(), stdout);
  write_text(o.out_dir / "bench.txt", header + details + table);
  write_text(o.out_dir / "bench.json", results_json(o, results, date));
  write_text(o.out_dir / "exit_latency.svg", results_svg(o, results));
  std::printf("\nwrote %s/{bench.txt,bench.json,exit_latency.svg}\n", o.out_dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_end_to_end: error: %s\n", e.what());
    return 1;
  }
}
