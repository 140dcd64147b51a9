// `navee bench-exits`: latency against exit layer (prefill and decode), the Lat(l) of Nav-EE.

#include "cli_util.hpp"
#include "commands.hpp"

#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/ee/exit_latency.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/kernels/cpu_features.hpp>

#include <fmt/format.h>

#include <cstdio>
#include <fstream>
#include <memory>

namespace navee::cli {

namespace {

struct BenchExitsArgs {
  std::string model;
  std::vector<int> exits;
  bool every_layer = false;
  int n_prompt = 512;
  int n_decode = 32;
  int repeats = 3;
  int threads = 2;
  std::string json_out, svg_out;
};

void run(const BenchExitsArgs& a) {
  auto model = LlamaModel::load(a.model);
  const int L = model->n_layer();
  ExitLatencyOptions o;
  o.exits = a.exits;
  if (a.every_layer)
    for (int k = 1; k <= L; ++k) o.exits.push_back(k);
  o.n_prompt = a.n_prompt;
  o.n_decode = a.n_decode;
  o.repeats = a.repeats;
  o.n_threads = a.threads;
  const size_t n_exits = o.exits.empty() ? quarter_exits(L).size() : o.exits.size();
  std::printf("model   %s (%d blocks, n_embd %lld, vocab %lld)\n", a.model.c_str(), L,
              static_cast<long long>(model->n_embd()), static_cast<long long>(model->n_vocab()));
  std::printf("run     prompt %d tokens, then %d decoded; median of %d; %d threads; kernels %s\n\n", o.n_prompt,
              o.n_decode, o.repeats, o.n_threads, std::string(isa_name(active_isa())).c_str());
  std::fflush(stdout);
  Progress progress("bench-exits", static_cast<int64_t>(n_exits) * o.repeats, "runs");
  const auto rows = measure_exit_latency(model, o, &progress);
  progress.finish();
  std::printf("%s", format_exit_latency_table(rows, L).c_str());
  if (!a.json_out.empty()) write_text_file(a.json_out, exit_latency_json(rows, L));
  if (!a.svg_out.empty())
    write_text_file(a.svg_out, exit_latency_svg(rows, L, fmt::format("Latency against exit layer: {}", model->file().display_name())));
}

}  // namespace

void register_bench_exits(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench-exits", "latency against exit layer: prefill and decode per exit K");
  auto a = std::make_shared<BenchExitsArgs>();
  cmd->add_option("--model,-m", a->model, "GGUF model file")->required();
  cmd->add_option("--exits", a->exits, "exit layers to measure (default: L/4, L/2, 3L/4, L)")->delimiter(',');
  cmd->add_flag("--every-layer", a->every_layer, "measure every exit 1 .. L");
  cmd->add_option("--prompt", a->n_prompt, "prefill tokens")->capture_default_str();
  cmd->add_option("--decode", a->n_decode, "decoded tokens after the prompt")->capture_default_str();
  cmd->add_option("--repeats", a->repeats, "runs per exit (median reported)")->capture_default_str();
  cmd->add_option("--threads,-t", a->threads, "worker threads")->capture_default_str();
  cmd->add_option("--json", a->json_out, "write the rows as JSON");
  cmd->add_option("--svg", a->svg_out, "write a latency-against-exit chart");
  cmd->callback([a] { run(*a); });
}

}  // namespace navee::cli
