#include "session_util.hpp"

#include <navee/core/error.hpp>

#include <algorithm>

namespace navee::cli {

DecoderSession open_exit_session(std::shared_ptr<const LlamaModel> model, const std::string& model_path,
                                 int exit_layer, int64_t n_ctx, int threads) {
  const int n_layer = model->n_layer();
  if (exit_layer < 0 || exit_layer > n_layer)
    fail("--exit-layer {} is out of range: {} has {} blocks (use 1 .. {}, or 0 for all)", exit_layer, model_path,
         n_layer, n_layer);
  SessionOptions o;
  o.max_depth = exit_layer == 0 ? n_layer : exit_layer;
  o.n_threads = threads;
  o.n_ctx = std::max<int64_t>(n_ctx, 1);
  return DecoderSession(std::move(model), o);
}

}  // namespace navee::cli
