// navee-train: trains the embedded driving VLM (trainer/tiny_vlm.hpp) on generated scenes with plain
// next-token loss on the answers of the shipped tasks (no early-exit loss: like a real VLM, so that what
// profiling finds is what a real model would show), then exports it as a text GGUF + mmproj GGUF.
//
//   navee-train --out DIR [--steps N] [--batch B] [--seed S] [--threads T] [--type f16|q8_0|f32] [--resume]
//
// One step = one batch of B examples of every task (gradients summed over the tasks), AdamW with warm-up
// and cosine decay, gradient norm clipped to 1. DIR gets checkpoint.pt (every --checkpoint-every steps and
// at the end; --resume continues from it), train.log (one line per --log-every steps) and, at the end,
// navee-drive-vlm.gguf + navee-drive-vlm-mmproj.gguf and eval.txt (full-depth accuracy per task on frames
// of a held-out seed).

#include "export_gguf.hpp"
#include "tiny_vlm.hpp"
#include "training_data.hpp"

#include "demo_generate.hpp"

#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/ee/task.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace navee;
using namespace navee::trainer;
using torch::indexing::Slice;

namespace {

struct Args {
  std::string out;
  std::vector<std::string> tasks{"config/tasks"};
  int steps = 1200;
  int batch = 4;
  uint64_t seed = 1;
  uint64_t eval_seed = 1000003;
  int eval_frames = 400;
  int threads = 2;
  double lr = 1e-3;
  int warmup = 60;
  std::string type = "f16";
  bool resume = false;
  std::vector<std::string> init_from;  // text GGUF, mmproj GGUF
  int log_every = 10;
  int checkpoint_every = 200;
};

// Logits at the positions that predict the answer tokens: [B, A, V].
torch::Tensor answer_logits(TinyVlm& m, const Batch& b, int64_t n_blocks = -1) {
  auto h = m->hidden(b.prefix, m->image_rows(b.pixels), b.suffix, n_blocks);
  const int64_t a = b.targets.size(1);
  const int64_t first = h.size(1) - b.suffix.size(1) + (b.suffix.size(1) - a);  // last prompt position - (a-1) .. end
  return m->logits(h.index({Slice(), Slice(first, first + a)}));
}

// First-token label decisions as navee scores them: the largest logit among the labels' first tokens.
std::vector<int> predicted_labels(const torch::Tensor& first_logits, const TaskPrompt& p) {
  std::vector<int64_t> ids;
  for (const auto& a : p.answers) ids.push_back(a.front());
  auto scores = first_logits.index_select(-1, torch::tensor(ids, torch::kLong));
  auto best = scores.argmax(-1);
  std::vector<int> out;
  for (int64_t i = 0; i < best.size(0); ++i) out.push_back(static_cast<int>(best[i].item<int64_t>()));
  return out;
}

double lr_at(const Args& a, int step) {
  if (step < a.warmup) return a.lr * (step + 1) / a.warmup;
  const double t = static_cast<double>(step - a.warmup) / std::max(1, a.steps - a.warmup);
  return a.lr * (0.05 + 0.95 * 0.5 * (1.0 + std::cos(M_PI * std::min(1.0, t))));
}

// Full-depth accuracy per task on frames of the held-out seed; returns the report text.
std::string evaluate(TinyVlm& m, const std::vector<TaskPrompt>& prompts, const Args& a, int image_size) {
  torch::NoGradGuard no_grad;
  m->eval();
  ExampleStream held_out(prompts, a.eval_seed, image_size, ImageNormalization{});
  std::string report = fmt::format("held-out accuracy at full depth ({} examples per task, seed {}):\n",
                                   a.eval_frames, a.eval_seed);
  for (size_t t = 0; t < prompts.size(); ++t) {
    int correct = 0, total = 0;
    for (int done = 0; done < a.eval_frames; done += 50) {
      const Batch b = held_out.next(static_cast<int>(t), std::min(50, a.eval_frames - done));
      const auto pred = predicted_labels(answer_logits(m, b).select(1, 0), prompts[t]);
      for (size_t i = 0; i < pred.size(); ++i) correct += pred[i] == b.labels[i], ++total;
    }
    report += fmt::format("  {:<20} {:5.1f}%  ({}/{})\n", prompts[t].task.id, 100.0 * correct / total, correct, total);
  }
  m->train();
  return report;
}

}  // namespace

int main(int argc, char** argv) {
  // Debian's libtorch runs its own OpenMP threads and calls the system BLAS from them; OpenBLAS would add
  // its own threads per call on top, and on small matrices that oversubscription made training 7x slower
  // (measured: 1.3 vs 9.3 examples/s on 2 cores). OpenBLAS reads the variable when it loads, so set it and
  // start again.
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) {
    setenv("OPENBLAS_NUM_THREADS", "1", 1);
    execv("/proc/self/exe", argv);
    std::perror("navee-train: re-executing with OPENBLAS_NUM_THREADS=1");  // go on: slower, not wrong
  }
  Args a;
  CLI::App app{"navee-train: train the embedded driving VLM on generated scenes and export it as GGUF files"};
  app.add_option("--out", a.out, "output folder (checkpoint, log, GGUF files)")->required();
  app.add_option("--tasks", a.tasks, "task definitions (files or folders)");
  app.add_option("--steps", a.steps, "optimizer steps");
  app.add_option("--batch", a.batch, "examples per task per step");
  app.add_option("--seed", a.seed, "training frames' seed (also initialises the weights)");
  app.add_option("--eval-seed", a.eval_seed, "held-out frames' seed");
  app.add_option("--eval-examples", a.eval_frames, "held-out examples per task");
  app.add_option("--threads", a.threads, "torch threads");
  app.add_option("--lr", a.lr, "peak learning rate");
  app.add_option("--warmup", a.warmup, "warm-up steps");
  app.add_option("--type", a.type, "exported weight type: f16, q8_0 or f32");
  app.add_flag("--resume", a.resume, "continue from OUT/checkpoint.pt");
  app.add_option("--init-from", a.init_from,
                 "start from the weights of a text GGUF + mmproj GGUF pair this trainer wrote (e.g. the shipped model)")
      ->expected(2);
  app.add_option("--log-every", a.log_every, "steps between log lines");
  app.add_option("--checkpoint-every", a.checkpoint_every, "steps between checkpoints");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto type = dtype_from_name(a.type);
    if (!type || (*type != DType::F16 && *type != DType::Q8_0 && *type != DType::F32))
      fail("--type '{}': expected f16, q8_0 or f32", a.type);
    fs::create_directories(a.out);
    torch::set_num_threads(a.threads);
    torch::manual_seed(a.seed);

    const Tokenizer tokenizer = demo_tokenizer(fs::path(a.out) / "scratch");
    std::vector<fs::path> task_paths(a.tasks.begin(), a.tasks.end());
    std::vector<TaskDefinition> tasks;
    const auto& generated = demo::generated_tasks();
    for (auto& t : load_tasks(task_paths))
      if (std::find(generated.begin(), generated.end(), t.id) != generated.end()) tasks.push_back(std::move(t));
    if (tasks.empty()) fail("none of the tasks in {} is one the scene generator labels", fmt::join(a.tasks, ", "));
    const auto prompts = make_task_prompts(tasks, tokenizer);

    TinyVlmShape shape;
    shape.n_vocab = tokenizer.n_vocab();
    if (!a.init_from.empty()) shape = shape_of_gguf(a.init_from[0], a.init_from[1]);
    if (shape.n_vocab != tokenizer.n_vocab())
      fail("--init-from {}: vocabulary of {} pieces, the demo vocabulary has {}", a.init_from[0], shape.n_vocab,
           tokenizer.n_vocab());
    TinyVlm model(shape);
    if (!a.init_from.empty()) {
      if (a.resume) fail("--init-from and --resume both set the weights: give one");
      load_gguf_weights(model, a.init_from[0], a.init_from[1]);
      std::cerr << fmt::format("initialised from {} + {}\n", a.init_from[0], a.init_from[1]);
    }
    torch::optim::AdamW opt(model->parameters(), torch::optim::AdamWOptions(a.lr).weight_decay(0.05).betas({0.9, 0.98}));
    int step = 0;
    uint64_t first_frame = 0;
    const fs::path ckpt = fs::path(a.out) / "checkpoint.pt";
    if (a.resume) {
      if (!fs::exists(ckpt)) fail("--resume: {} does not exist", ckpt.string());
      torch::serialize::InputArchive in;
      in.load_from(ckpt.string());
      model->load(in);
      torch::serialize::InputArchive oin;
      in.read("optimizer", oin);
      opt.load(oin);
      torch::Tensor meta;
      in.read("meta", meta);
      step = static_cast<int>(meta[0].item<int64_t>());
      first_frame = static_cast<uint64_t>(meta[1].item<int64_t>());
      std::cerr << fmt::format("resumed at step {} (frame {})\n", step, first_frame);
    }
    ExampleStream stream(prompts, a.seed, static_cast<int>(shape.image_size), ImageNormalization{}, first_frame);
    auto save = [&](int completed_steps) {
      torch::serialize::OutputArchive out;
      model->save(out);
      torch::serialize::OutputArchive oout;
      opt.save(oout);
      out.write("optimizer", oout);
      out.write("meta", torch::tensor({static_cast<int64_t>(completed_steps),
                                       static_cast<int64_t>(first_frame + stream.frames_rendered())}));
      const fs::path tmp = ckpt.string() + ".tmp";
      out.save_to(tmp.string());
      fs::rename(tmp, ckpt);
    };

    std::ofstream log(fs::path(a.out) / "train.log", std::ios::app);
    std::cerr << fmt::format("training {} tasks, {} examples per task per step, {} steps; model: vision {}x{} ({} blocks), "
                             "decoder {} x {} blocks, vocab {}\n",
                             prompts.size(), a.batch, a.steps, shape.v_embd, shape.n_patches(), shape.v_layers,
                             shape.t_embd, shape.t_layers, shape.n_vocab);
    std::vector<int> correct(prompts.size()), seen(prompts.size());
    double loss_sum = 0, data_s = 0;  // data_s: time spent rendering and preparing examples
    const auto t_start = std::chrono::steady_clock::now();
    const int step0 = step;
    for (; step < a.steps; ++step) {
      for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr_at(a, step));
      opt.zero_grad();
      for (size_t t = 0; t < prompts.size(); ++t) {
        const auto t_data = std::chrono::steady_clock::now();
        const Batch b = stream.next(static_cast<int>(t), a.batch);
        data_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_data).count();
        const auto logits = answer_logits(model, b);
        auto loss = torch::nn::functional::cross_entropy(
            logits.reshape({-1, logits.size(-1)}), b.targets.reshape({-1}),
            torch::nn::functional::CrossEntropyFuncOptions().ignore_index(-100));
        (loss / static_cast<double>(prompts.size())).backward();
        loss_sum += loss.item<double>() / static_cast<double>(prompts.size());
        const auto pred = predicted_labels(logits.select(1, 0).detach(), prompts[t]);
        for (size_t i = 0; i < pred.size(); ++i) correct[t] += pred[i] == b.labels[i], ++seen[t];
      }
      torch::nn::utils::clip_grad_norm_(model->parameters(), 1.0);
      opt.step();
      if ((step + 1) % a.log_every == 0 || step + 1 == a.steps) {
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        const double rate = (step + 1 - step0) / secs;
        std::string line = fmt::format("step {}/{} loss {:.4f} lr {:.2e} train-acc", step + 1, a.steps,
                                       loss_sum / a.log_every, lr_at(a, step));
        for (size_t t = 0; t < prompts.size(); ++t)
          line += fmt::format(" {}={:.2f}", prompts[t].task.id, seen[t] ? double(correct[t]) / seen[t] : 0.0);
        line += fmt::format("  {:.2f} steps/s ({:.1f} examples/s, {:.0f}% preparing data) ETA {}", rate,
                            rate * a.batch * prompts.size(), 100.0 * data_s / secs,
                            Progress::format_duration((a.steps - step - 1) / rate));
        std::cerr << line << "\n";
        log << line << "\n" << std::flush;
        loss_sum = 0;
        std::fill(correct.begin(), correct.end(), 0);
        std::fill(seen.begin(), seen.end(), 0);
      }
      if ((step + 1) % a.checkpoint_every == 0) save(step + 1);
    }
    save(step);
    const double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

    const std::string report = evaluate(model, prompts, a, static_cast<int>(shape.image_size));
    std::cerr << report;
    std::ofstream(fs::path(a.out) / "eval.txt") << report;

    ExportInfo info;
    info.description = fmt::format("navee's embedded driving VLM: trained by navee-train on generated scenes "
                                   "(seed {}, {} steps x {} examples per task, {} tasks)",
                                   a.seed, a.steps, a.batch, prompts.size());
    const fs::path text = fs::path(a.out) / "navee-drive-vlm.gguf";
    const fs::path mmproj = fs::path(a.out) / "navee-drive-vlm-mmproj.gguf";
    const uint64_t text_bytes = write_text_gguf(text, model, *type, info);
    const uint64_t mmproj_bytes = write_mmproj_gguf(mmproj, model, *type, info);
    std::cerr << fmt::format("wrote {} ({:.1f} MB) and {} ({:.1f} MB); this run trained for {}\n", text.string(),
                             text_bytes / 1e6, mmproj.string(), mmproj_bytes / 1e6, Progress::format_duration(train_s));
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "navee-train: " << e.what() << "\n";
    return 1;
  }
}
