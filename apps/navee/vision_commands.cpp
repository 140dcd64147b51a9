// LLaVA commands: `navee embed-image` (the packed image rows), `navee mm-logits` (logits over a
// prefix + image + suffix sequence, as the golden checks compare) and `navee run` (what a user runs).

#include "cli_util.hpp"
#include "commands.hpp"
#include "session_util.hpp"
#include "task_exit.hpp"

#include <navee/core/error.hpp>
#include <navee/core/stopwatch.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/model/multimodal.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace navee::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct VisionArgs {
  std::string mmproj, image, precision;
  int threads = 0;
  bool pad_to_square = false;
};

void add_vision_options(CLI::App* cmd, VisionArgs& a) {
  cmd->add_option("--mmproj", a.mmproj, "mmproj GGUF (CLIP + projector)")->required();
  cmd->add_option("--vision-precision", a.precision, kVisionPrecisionHelp);
  cmd->add_option("--image", a.image, "image file (JPEG or PNG)")->required();
  cmd->add_option("--threads,-t", a.threads, "worker threads (0: all cores)");
  cmd->add_flag("--pad-to-square", a.pad_to_square,
                "LLaVA-1.5 files: original LLaVA's pad-to-square with the mean colour instead of HF's centre crop "
                "(the default for files whose clip.vision.image_aspect_ratio is pad)");
}

ImageEmbedding embed(const VisionArgs& a, const ClipVisionModel& clip, ThreadPool& pool, double& decode_ms) {
  const auto t0 = Clock::now();
  const ImageRGB8 image = decode_image_file(a.image);
  decode_ms = ms_since(t0);
  LlavaImageOptions o;
  if (a.pad_to_square) o.llava15_mode = Llava15Mode::kPadToSquare;  // else what the file says
  return embed_image(clip, image, o, pool);
}

void run_embed_image(const VisionArgs& a, const std::string& out, const std::string& meta_out) {
  const auto clip = ClipVisionModel::load(a.mmproj, parse_vision_precision(a.precision));
  ThreadPool pool(a.threads);
  double decode_ms = 0;
  const ImageEmbedding e = embed(a, *clip, pool, decode_ms);
  write_f32_file(out, e.rows);
  if (!meta_out.empty()) {
    if (!e.geometry) fail("--meta-out: {} is not an anyres (LLaVA-1.6) mmproj; there is no grid geometry", a.mmproj);
    write_text_file(meta_out, anyres_meta_json(*e.geometry, std::filesystem::path(a.image).filename().string(), e.n_embd));
  }
  std::fprintf(stderr, "navee embed-image: %lld rows x %lld from %d tiles -> %s (decode %.1f ms, preprocess %.1f ms, vision %.1f ms)\n",
               static_cast<long long>(e.n_rows), static_cast<long long>(e.n_embd), e.n_tiles, out.c_str(), decode_ms,
               e.preprocess_ms, e.vision_ms);
}

struct TextArgs {
  std::string model;
  int exit_layer = 0;
  std::string numerics = "exact";
};

DecoderSession open_session(const TextArgs& t, std::shared_ptr<const LlamaModel> model, int64_t n_positions,
                            int threads) {
  return open_exit_session(std::move(model), t.model, t.exit_layer, n_positions, threads, parse_numerics(t.numerics));
}

void run_mm_logits(const VisionArgs& a, const TextArgs& t, const std::string& prefix_file, const std::string& suffix_file,
                   const std::string& out, const std::string& dump_dir) {
  parse_numerics(t.numerics);  // refuse a bad value before loading anything
  auto model = LlamaModel::load(t.model);
  const auto clip = ClipVisionModel::load(a.mmproj, parse_vision_precision(a.precision));
  check_vision_fits_text(*clip, *model);
  const auto prefix = read_token_file(prefix_file);
  const auto suffix = read_token_file(suffix_file);
  if (suffix.empty()) fail("{}: no token ids (logits are reported at the suffix positions)", suffix_file);
  ThreadPool pool(a.threads);
  double decode_ms = 0;
  const ImageEmbedding e = embed(a, *clip, pool, decode_ms);
  DecoderSession s = open_session(t, model, static_cast<int64_t>(prefix.size() + suffix.size()) + e.n_rows, a.threads);
  EvalRequest quiet;
  quiet.logits = LogitsFor::None;
  if (!prefix.empty()) s.eval_tokens(prefix, quiet);
  s.eval_embeddings(e.rows, e.n_rows, quiet);
  if (!dump_dir.empty()) std::filesystem::create_directories(dump_dir);
  const LayerObserver dump = [&](int layer, std::span<const float> residual, int64_t) {
    write_f32_file(std::filesystem::path(dump_dir) / fmt::format("suffix_l_out_{}.f32", layer), residual);
  };
  EvalRequest all;
  all.logits = LogitsFor::All;
  if (!dump_dir.empty()) all.observer = &dump;
  write_f32_file(out, s.eval_tokens(suffix, all));
  std::fprintf(stderr, "navee mm-logits: %zu prefix + %lld image rows + %zu suffix tokens, %d of %d blocks -> %s\n",
               prefix.size(), static_cast<long long>(e.n_rows), suffix.size(), s.max_depth(), model->n_layer(),
               out.c_str());
}

struct RunArgs {
  std::string prompt;  // default: the task's question, else "Describe the image."
  std::string task, tasks = "config/tasks", exit_table;
  std::string template_name;  // empty: the model's own (choose_prompt_template)
  int n_predict = 64;
};

void run_run(const VisionArgs& a, const TextArgs& text, const RunArgs& r) {
  parse_numerics(text.numerics);  // refuse a bad value before loading anything
  if (!r.template_name.empty() && !prompt_template_from_name(r.template_name))
    fail("--template '{}': expected {}", r.template_name, kPromptTemplateNames);  // before loading anything
  if (r.n_predict < 0) fail("-n {} must be >= 0", r.n_predict);
  auto model = LlamaModel::load(text.model);
  const auto clip = ClipVisionModel::load(a.mmproj, parse_vision_precision(a.precision));
  check_vision_fits_text(*clip, *model);
  const TaskAtExit task = resolve_task_exit(r.task, r.tasks, r.exit_table, text.exit_layer, text.model, *model, a.mmproj);
  TextArgs t = text;
  t.exit_layer = task.exit_layer;
  const std::string prompt = !r.prompt.empty() ? r.prompt : task.task ? task.task->question : "Describe the image.";
  const Tokenizer tokenizer = Tokenizer::from_gguf(model->file());
  ThreadPool pool(a.threads);
  double decode_image_ms = 0;
  const ImageEmbedding e = embed(a, *clip, pool, decode_image_ms);

  const auto chunks = tokenize_prompt(tokenizer, apply_prompt_template(choose_prompt_template(r.template_name, model->file()), prompt, true));
  std::vector<const ImageEmbedding*> images;
  for (const auto& c : chunks)
    if (c.kind == PromptChunk::Kind::Image) images.push_back(&e);
  const int64_t n_prompt = prompt_positions(chunks, images);
  DecoderSession s = open_session(t, model, n_prompt + r.n_predict + 1, a.threads);
  auto t0 = Clock::now();
  std::vector<float> logits = eval_prompt(s, chunks, images);
  const double prefill_ms = ms_since(t0);
  const std::vector<float> answer_logits = task.task ? logits : std::vector<float>();

  t0 = Clock::now();
  std::vector<int32_t> answer;
  for (int i = 0; i < r.n_predict; ++i) {
    const auto next = static_cast<int32_t>(std::max_element(logits.begin(), logits.end()) - logits.begin());
    if (next == tokenizer.eos_id()) break;
    answer.push_back(next);
    if (i + 1 < r.n_predict) logits = s.eval_tokens(std::span<const int32_t>(&next, 1));
  }
  const double decode_ms = ms_since(t0);
  std::printf("%s\n", tokenizer.decode(answer).c_str());
  if (task.task)
    std::printf("task %s at exit %d of %d [%s]: %s\n", task.task->id.c_str(), s.max_depth(), model->n_layer(),
                task.why.c_str(), label_result(*task.task, tokenizer, answer_logits, tokenizer.decode(answer)).c_str());
  std::fflush(stdout);  // the answer before the timing lines on stderr, also when both go to one pipe
  std::fprintf(stderr,
               "\nimage     %s: %d tiles -> %lld rows (%s)\n"
               "exit      %d of %d blocks\n"
               "time      image decode %.1f ms, preprocessing %.1f ms, vision %.1f ms, prefill %.1f ms (%lld "
               "positions), decode %.1f ms (%zu tokens, %.1f ms/token)\n",
               a.image.c_str(), e.n_tiles, static_cast<long long>(e.n_rows),
               e.layout.c_str(), s.max_depth(), model->n_layer(), decode_image_ms,
               e.preprocess_ms, e.vision_ms, prefill_ms, static_cast<long long>(n_prompt), decode_ms,
               answer.size(), answer.empty() ? 0.0 : decode_ms / static_cast<double>(answer.size()));
}

}  // namespace

void register_embed_image(CLI::App& app) {
  auto* cmd = app.add_subcommand("embed-image", "an image's rows for the language model (CLIP + projector + packing)");
  auto a = std::make_shared<VisionArgs>();
  auto out = std::make_shared<std::string>();
  auto meta = std::make_shared<std::string>();
  add_vision_options(cmd, *a);
  cmd->add_option("--out,-o", *out, "output: [n_tokens][n_embd_text] float32")->required();
  cmd->add_option("--meta-out", *meta, "LLaVA-1.6: the anyres geometry as JSON");
  cmd->callback([a, out, meta] { run_embed_image(*a, *out, *meta); });
}

void register_mm_logits(CLI::App& app) {
  auto* cmd = app.add_subcommand("mm-logits", "logits at every suffix position of prefix + image + suffix");
  auto a = std::make_shared<VisionArgs>();
  auto t = std::make_shared<TextArgs>();
  auto files = std::make_shared<std::array<std::string, 4>>();
  add_vision_options(cmd, *a);
  cmd->add_option("--model,-m", t->model, "text model GGUF")->required();
  cmd->add_option("--prefix-tokens", (*files)[0], "token ids before the image")->required();
  cmd->add_option("--suffix-tokens", (*files)[1], "token ids after the image")->required();
  cmd->add_option("--out,-o", (*files)[2], "output: [n_suffix][n_vocab] float32")->required();
  cmd->add_option("--exit-layer", t->exit_layer, "run only the first K blocks, for the whole sequence");
  cmd->add_option("--numerics", t->numerics, kNumericsHelp);
  cmd->add_option("--dump-layers", (*files)[3], "directory for suffix_l_out_I.f32 ([n_suffix][n_embd] after block I)");
  cmd->callback([a, t, files] { run_mm_logits(*a, *t, (*files)[0], (*files)[1], (*files)[2], (*files)[3]); });
}

void register_run(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "answer a question about an image (LLaVA, DeepSeek-VL2), with early exit");
  auto a = std::make_shared<VisionArgs>();
  auto t = std::make_shared<TextArgs>();
  auto r = std::make_shared<RunArgs>();
  add_vision_options(cmd, *a);
  cmd->add_option("--model,-m", t->model, "text model GGUF")->required();
  cmd->add_option("--prompt,-p", r->prompt,
                  "the question; <image> marks the image (default: before the text; with --task: the task's question)");
  cmd->add_option("--task", r->task, "a driving task (config/tasks): its question, its labels' probabilities");
  cmd->add_option("--tasks", r->tasks, "task definitions: YAML file or folder")->capture_default_str();
  cmd->add_option("--exit-table", r->exit_table, "exit table from `navee select`: run --task at its exit layer");
  cmd->add_option("--template", r->template_name, "vicuna | mistral | raw | deepseek-vl2 (default: the model's navee.prompt_template, else vicuna)");
  cmd->add_option("--exit-layer", t->exit_layer, "run only the first K blocks");
  cmd->add_option("--numerics", t->numerics, kNumericsHelp);
  cmd->add_option("-n,--n-predict", r->n_predict, "most tokens to generate")->capture_default_str();
  cmd->callback([a, t, r] { run_run(*a, *t, *r); });
}

}  // namespace navee::cli
