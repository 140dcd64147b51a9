#pragma once
// Reading one vocabulary row of logits: the greedy token and a token's log-probability. Profiling (every
// exit layer) and the runtime (one exit per task) score sequence and generate tasks with the same two.

#include <cstdint>
#include <span>

namespace navee {

// log softmax(logits)[token], in double precision for the sum.
float token_log_prob(std::span<const float> logits, int32_t token);

// The highest logit's index (the lowest on ties).
int32_t argmax_token(std::span<const float> logits);

}  // namespace navee
