#include "session_util.hpp"

#include <navee/core/error.hpp>

#include <algorithm>

namespace navee::cli {

DecoderSession open_exit_session(std::shared_ptr<const LlamaModel> model, const std::string& model_path,
                                 int exit_layer, int64_t n_ctx, int threads, Numerics numerics) {
  const int n_layer = model->n_layer();
  if (exit_layer < 0 || exit_layer > n_layer)
    fail("--exit-layer {} is out of range: {} has {} blocks (use 1 .. {}, or 0 for all)", exit_layer, model_path,
         n_layer, n_layer);
  SessionOptions o;
  o.max_depth = exit_layer == 0 ? n_layer : exit_layer;
  o.n_threads = threads;
  o.n_ctx = std::max<int64_t>(n_ctx, 1);
  o.numerics = numerics;
  return DecoderSession(std::move(model), o);
}

Numerics parse_numerics(const std::string& name) {
  if (name.empty() || name == "exact") return Numerics::Exact;
  if (name == "llama.cpp" || name == "llamacpp") return Numerics::LlamaCpp;
  fail("--numerics '{}' is not known: use exact or llama.cpp", name);
}

GemmPrecision parse_vision_precision(const std::string& name) {
  if (name.empty() || name == "exact") return GemmPrecision::Exact;
  if (name == "bf16") return GemmPrecision::Bf16;
  fail("--vision-precision '{}' is not known: use exact or bf16", name);
}

}  // namespace navee::cli
