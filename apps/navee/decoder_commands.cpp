// `navee logits` and `navee generate`: the equivalents of llama-eval-callback and a greedy llama-cli run,
// with early exit. Their outputs are what the golden checks compare.

#include "cli_util.hpp"
#include "commands.hpp"
#include "session_util.hpp"

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/decoder_session.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

namespace navee::cli {

namespace {

struct DecoderArgs {
  std::string model;
  std::string tokens_file;
  int exit_layer = 0;
  int threads = 0;
  int64_t n_ctx = 0;
  std::string numerics = "exact";
};

void add_decoder_options(CLI::App* cmd, DecoderArgs& a) {
  cmd->add_option("--model,-m", a.model, "GGUF model file")->required();
  cmd->add_option("--tokens-file", a.tokens_file, "whitespace-separated token ids")->required();
  cmd->add_option("--exit-layer", a.exit_layer, "run only the first K blocks (0 or absent: all)");
  cmd->add_option("--threads,-t", a.threads, "worker threads (0: all cores)");
  cmd->add_option("--ctx", a.n_ctx, "KV cache positions (0: enough for the prompt and output)");
  cmd->add_option("--numerics", a.numerics, kNumericsHelp);
}

DecoderSession open_session(const DecoderArgs& a, int64_t n_positions) {
  const Numerics numerics = parse_numerics(a.numerics);  // before loading: a typo costs nothing
  return open_exit_session(LlamaModel::load(a.model), a.model, a.exit_layer, a.n_ctx > 0 ? a.n_ctx : n_positions,
                           a.threads, numerics);
}

void run_logits(const DecoderArgs& a, const std::string& out, const std::string& dump_dir) {
  const auto tokens = read_token_file(a.tokens_file);
  if (tokens.empty()) fail("{}: no token ids", a.tokens_file);
  DecoderSession session = open_session(a, static_cast<int64_t>(tokens.size()));
  const int64_t n_embd = session.model().n_embd();
  if (!dump_dir.empty()) std::filesystem::create_directories(dump_dir);
  const LayerObserver dump = [&](int layer, std::span<const float> residual, int64_t) {
    write_f32_file(std::filesystem::path(dump_dir) / fmt::format("l_out_{}.f32", layer), residual);
  };
  EvalRequest req;
  req.logits = LogitsFor::All;
  if (!dump_dir.empty()) req.observer = &dump;
  const auto logits = session.eval_tokens(tokens, req);
  write_f32_file(out, logits);
  std::fprintf(stderr, "navee logits: %zu tokens x %lld vocab, %d of %d blocks (n_embd %lld) -> %s\n", tokens.size(),
               static_cast<long long>(session.model().n_vocab()), session.max_depth(), session.model().n_layer(),
               static_cast<long long>(n_embd), out.c_str());
}

int32_t argmax(std::span<const float> v) {
  return static_cast<int32_t>(std::max_element(v.begin(), v.end()) - v.begin());
}

void run_generate(const DecoderArgs& a, int n_predict, bool stop_at_eos) {
  const auto tokens = read_token_file(a.tokens_file);
  if (tokens.empty()) fail("{}: no token ids", a.tokens_file);
  if (n_predict < 0) fail("-n {} must be >= 0", n_predict);
  DecoderSession session = open_session(a, static_cast<int64_t>(tokens.size()) + n_predict);
  const int32_t eos = static_cast<int32_t>(session.model().file().get_int("tokenizer.ggml.eos_token_id").value_or(2));
  std::vector<float> logits = session.eval_tokens(tokens);
  std::string line;
  for (int i = 0; i < n_predict; ++i) {
    const int32_t next = argmax(logits);
    if (stop_at_eos && next == eos) break;
    line += fmt::format("{}{}", line.empty() ? "" : " ", next);
    if (i + 1 < n_predict) logits = session.eval_tokens(std::span<const int32_t>(&next, 1));
  }
  std::printf("%s\n", line.c_str());
}

}  // namespace

void register_logits(CLI::App& app) {
  auto* cmd = app.add_subcommand("logits", "logits at every position of a token batch (and per-block residuals)");
  auto args = std::make_shared<DecoderArgs>();
  auto out = std::make_shared<std::string>();
  auto dump = std::make_shared<std::string>();
  add_decoder_options(cmd, *args);
  cmd->add_option("--out,-o", *out, "output: [n_tokens][n_vocab] float32")->required();
  cmd->add_option("--dump-layers", *dump, "directory for l_out_I.f32: [n_tokens][n_embd] after block I");
  cmd->callback([args, out, dump] { run_logits(*args, *out, *dump); });
}

void register_generate(CLI::App& app) {
  auto* cmd = app.add_subcommand("generate", "greedy continuation of a token prompt; ids on stdout");
  auto args = std::make_shared<DecoderArgs>();
  auto n = std::make_shared<int>(16);
  auto ignore_eos = std::make_shared<bool>(false);
  add_decoder_options(cmd, *args);
  cmd->add_option("-n,--n-predict", *n, "tokens to generate");
  cmd->add_flag("--ignore-eos", *ignore_eos, "keep going after the end-of-sequence token");
  cmd->callback([args, n, ignore_eos] { run_generate(*args, *n, !*ignore_eos); });
}

}  // namespace navee::cli
