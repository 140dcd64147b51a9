#include "policy_options.hpp"

#include <navee/core/error.hpp>

namespace navee::cli {

void add_policy_options(CLI::App* cmd, PolicyArgs& a) {
  cmd->add_option("--policy", a.policy, "paper | tolerance | risk | fraction | confidence")->capture_default_str();
  cmd->add_option("--epsilon", a.options.epsilon, "tolerance, risk: accuracy that may be lost")->capture_default_str();
  cmd->add_option("--delta", a.options.delta, "risk: allowed probability of losing more than epsilon")->capture_default_str();
  cmd->add_option("--fraction", a.options.fraction, "fraction (General-EE): share of the layers")->capture_default_str();
  cmd->add_option("--tau", a.options.tau, "confidence: top label probability that ends a sample")->capture_default_str();
  cmd->add_option("--answer-tokens", a.options.n_answer_tokens, "decode steps counted in the expected latency")
      ->capture_default_str();
}

SelectionOptions policy_options(const PolicyArgs& a) {
  SelectionOptions o = a.options;
  const auto p = selection_policy_from_name(a.policy);
  if (!p) fail("--policy '{}': expected paper, tolerance, risk, fraction or confidence", a.policy);
  o.policy = *p;
  if (!(o.epsilon >= 0 && o.epsilon < 1)) fail("--epsilon {} must be in [0, 1)", o.epsilon);
  if (!(o.delta > 0 && o.delta < 1)) fail("--delta {} must be in (0, 1)", o.delta);
  if (!(o.fraction > 0 && o.fraction <= 1)) fail("--fraction {} must be in (0, 1]", o.fraction);
  if (!(o.tau > 0 && o.tau <= 1)) fail("--tau {} must be in (0, 1]", o.tau);
  if (o.n_answer_tokens < 1) fail("--answer-tokens {} must be >= 1", o.n_answer_tokens);
  return o;
}

}  // namespace navee::cli
