// `navee bench-exits`: latency against exit layer, the Lat(l) of Nav-EE. Text only: a random prompt of
// --prompt tokens. With --mmproj and --image: the real frame — vision (once, independent of K), then the
// multimodal prompt's prefill and the answer's decode at each exit K.

#include "cli_util.hpp"
#include "commands.hpp"
#include "session_util.hpp"

#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/ee/exit_latency.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/kernels/cpu_features.hpp>
#include <navee/model/clip_model.hpp>
#include <navee/model/multimodal.hpp>
#include <navee/model/prompt_template.hpp>
#include <navee/model/tokenizer.hpp>

#include <fmt/format.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <utility>

namespace navee::cli {

namespace {

struct BenchExitsArgs {
  std::string model;
  std::string mmproj, image, question = "Is there a pedestrian in front of the car? Answer yes or no.";
  std::string vision_precision;
  std::string template_name;  // empty: the model's own (choose_prompt_template)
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

  if (a.mmproj.empty() != a.image.empty()) fail("bench-exits: --mmproj and --image go together");
  ImageEmbedding embedding;
  if (!a.mmproj.empty()) {
    const PromptTemplate tmpl = choose_prompt_template(a.template_name, model->file());
    const auto clip = ClipVisionModel::load(a.mmproj, parse_vision_precision(a.vision_precision));
    check_vision_fits_text(*clip, *model);
    const ImageRGB8 image = decode_image_file(a.image);
    ThreadPool pool(a.threads);
    VisionLatency vision = measure_vision_latency(*clip, image, {}, a.repeats, pool);
    embedding = std::move(vision.embedding);
    o.vision_ms = vision.median_ms;
    o.images = {&embedding};
    o.chunks = tokenize_prompt(Tokenizer::from_gguf(model->file()), apply_prompt_template(tmpl, a.question, true));
    std::printf("frame   %s: %dx%d, %d tiles, %lld image rows; vision %.1f ms (median of %d)\n", a.image.c_str(),
                image.width, image.height, embedding.n_tiles, static_cast<long long>(embedding.n_rows), o.vision_ms,
                a.repeats);
    std::printf("run     %s prompt with the image, then %d decoded; median of %d; %d threads; kernels %s\n\n",
                std::string(prompt_template_name(tmpl)).c_str(), o.n_decode, o.repeats, o.n_threads, std::string(isa_name(active_isa())).c_str());
  } else {
    std::printf("run     prompt %d tokens, then %d decoded; median of %d; %d threads; kernels %s\n\n", o.n_prompt,
                o.n_decode, o.repeats, o.n_threads, std::string(isa_name(active_isa())).c_str());
  }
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
  cmd->add_option("--mmproj", a->mmproj, "mmproj GGUF: measure a real frame (vision + multimodal prefill)");
  cmd->add_option("--image", a->image, "image for --mmproj (JPEG or PNG)");
  cmd->add_option("--vision-precision", a->vision_precision, kVisionPrecisionHelp);
  cmd->add_option("--question", a->question, "question asked about the image")->capture_default_str();
  cmd->add_option("--template", a->template_name, "vicuna | mistral | raw | deepseek-vl2 (default: the model's navee.prompt_template, else vicuna)");
  cmd->add_option("--exits", a->exits, "exit layers to measure (default: L/4, L/2, 3L/4, L)")->delimiter(',');
  cmd->add_flag("--every-layer", a->every_layer, "measure every exit 1 .. L");
  cmd->add_option("--prompt", a->n_prompt, "prefill tokens (text only)")->capture_default_str();
  cmd->add_option("--decode", a->n_decode, "decoded tokens after the prompt")->capture_default_str();
  cmd->add_option("--repeats", a->repeats, "runs per exit (median reported)")->capture_default_str();
  cmd->add_option("--threads,-t", a->threads, "worker threads")->capture_default_str();
  cmd->add_option("--json", a->json_out, "write the rows as JSON");
  cmd->add_option("--svg", a->svg_out, "write a latency-against-exit chart");
  cmd->callback([a] { run(*a); });
}

}  // namespace navee::cli
