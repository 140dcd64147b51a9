#pragma once
// One decoder call that keeps what the golden checks compare: logits at every position and every block's
// output residual (the golden `l_out_I` / `suffix_l_out_I` files).

#include <navee/model/decoder_session.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace navee::test {

struct CapturedRun {
  std::vector<float> logits;               // [n_tokens][n_vocab]
  std::vector<std::vector<float>> l_out;   // per block run: [n_tokens][n_embd]
};

inline CapturedRun eval_capturing_layers(DecoderSession& s, std::span<const int32_t> tokens, int exit_layer = 0) {
  CapturedRun r;
  const LayerObserver keep = [&](int, std::span<const float> residual, int64_t) {
    r.l_out.emplace_back(residual.begin(), residual.end());
  };
  EvalRequest req;
  req.exit_layer = exit_layer;
  req.logits = LogitsFor::All;
  req.observer = &keep;
  r.logits = s.eval_tokens(tokens, req);
  return r;
}

}  // namespace navee::test
