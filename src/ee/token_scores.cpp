#include <navee/ee/token_scores.hpp>

#include <algorithm>
#include <cmath>

namespace navee {

float token_log_prob(std::span<const float> logits, int32_t token) {
  const float m = *std::max_element(logits.begin(), logits.end());
  double s = 0;
  for (float v : logits) s += std::exp(static_cast<double>(v - m));
  return static_cast<float>(static_cast<double>(logits[static_cast<size_t>(token)] - m) - std::log(s));
}

int32_t argmax_token(std::span<const float> logits) {
  return static_cast<int32_t>(std::max_element(logits.begin(), logits.end()) - logits.begin());
}

}  // namespace navee
