// The risk policy's promise, checked by simulation: over many independent calibration sets drawn from a
// population whose per-layer loss rates are known, the chosen exit truly loses more than epsilon in at
// most a share delta of the draws, while it still exits early when a shallow layer is safe. A naive rule
// on the same draws breaks the promise, so the check can fail.

#include <navee/ee/selection.hpp>

#include <gtest/gtest.h>

#include <random>

namespace navee {
namespace {

// Uniform in [0, 1) from the generator's raw output: mt19937_64's sequence is fixed by the standard, the
// library's distributions are not, so this keeps the test identical on every platform.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// One calibration set of n samples: losses[l-1] counts samples lost at exit l. Each sample draws one u and
// is lost at every layer whose rate exceeds it, so a sample lost at l is lost at every shallower layer
// with a higher rate (the usual pattern), and each layer's count is Binomial(n, rate).
std::vector<int64_t> draw_losses(const std::vector<double>& rates, int64_t n, std::mt19937_64& rng) {
  std::vector<int64_t> losses(rates.size(), 0);
  for (int64_t i = 0; i < n; ++i) {
    const double u = uniform(rng);
    for (size_t l = 0; l < rates.size(); ++l)
      if (u < rates[l]) ++losses[l];
  }
  return losses;
}

// The shallowest layer whose observed loss is within epsilon: what one would do without a bound.
int naive_exit(const std::vector<int64_t>& losses, int64_t n, double epsilon) {
  for (size_t l = 0; l < losses.size(); ++l)
    if (static_cast<double>(losses[l]) <= epsilon * static_cast<double>(n)) return static_cast<int>(l) + 1;
  return static_cast<int>(losses.size());
}

struct Outcome {
  double violation_rate = 0;        // risk rule: P(true loss of the chosen exit > epsilon)
  double naive_violation_rate = 0;  // the same for the naive rule
  double early_rate = 0;            // share of draws that exit at or before `early_layer`
};

Outcome simulate(const std::vector<double>& rates, int64_t n, double epsilon, double delta, int draws, int early_layer,
                 uint64_t seed) {
  std::mt19937_64 rng(seed);
  int violations = 0, naive_violations = 0, early = 0;
  for (int d = 0; d < draws; ++d) {
    const std::vector<int64_t> losses = draw_losses(rates, n, rng);
    const int chosen = risk_exit(losses, n, epsilon, delta);
    violations += rates[static_cast<size_t>(chosen - 1)] > epsilon ? 1 : 0;
    naive_violations += rates[static_cast<size_t>(naive_exit(losses, n, epsilon) - 1)] > epsilon ? 1 : 0;
    early += chosen <= early_layer ? 1 : 0;
  }
  return {static_cast<double>(violations) / draws, static_cast<double>(naive_violations) / draws,
          static_cast<double>(early) / draws};
}

// Slack for a rate measured on `draws` Bernoulli trials whose true rate is at most delta: three standard
// errors.
double slack(double delta, int draws) { return 3.0 * std::sqrt(delta * (1 - delta) / draws); }

constexpr int kDraws = 2000;

TEST(RiskGuarantee, ViolationRateStaysWithinDelta) {
  // L = 12; loss falls with depth. With epsilon = 3 %, layers 9..11 are truly safe, layer 8 (3.5 %) is not.
  const std::vector<double> rates = {0.30, 0.25, 0.20, 0.15, 0.10, 0.07, 0.05, 0.035, 0.025, 0.015, 0.005, 0.0};
  const double epsilon = 0.03, delta = 0.1;
  const Outcome o = simulate(rates, 500, epsilon, delta, kDraws, 10, 20261213);
  EXPECT_LE(o.violation_rate, delta + slack(delta, kDraws)) << "risk rule";
  // Not trivially safe: it exits at layer 10 or earlier in most draws (layer 10 loses 1.5 %).
  EXPECT_GE(o.early_rate, 0.5);
  // The naive rule picks layer 8 whenever its sample loss happens to dip to 3 %: far more often than delta.
  EXPECT_GT(o.naive_violation_rate, delta + slack(delta, kDraws)) << "naive rule";
}

TEST(RiskGuarantee, HoldsAtTheBoundaryWhereItIsTight) {
  // Every layer below L loses just over epsilon: any early exit is a violation, and a layer is as easy to
  // mistake for safe as it can be.
  const double epsilon = 0.05, delta = 0.1;
  const std::vector<double> rates = {0.0501, 0.0501, 0.0501, 0.0501, 0.0501, 0.0501, 0.0501, 0.0};
  const Outcome o = simulate(rates, 200, epsilon, delta, kDraws, 7, 7);
  EXPECT_LE(o.violation_rate, delta + slack(delta, kDraws));
  EXPECT_GT(o.naive_violation_rate, 0.4);  // the observed loss is at or below 5 % about half the time
}

TEST(RiskGuarantee, HoldsForOtherLevels) {
  const std::vector<double> rates = {0.2, 0.12, 0.08, 0.061, 0.04, 0.02, 0.0};
  for (const double delta : {0.05, 0.2}) {
    const Outcome o = simulate(rates, 600, 0.06, delta, kDraws, 5, 99);
    EXPECT_LE(o.violation_rate, delta + slack(delta, kDraws)) << "delta " << delta;
    EXPECT_GT(o.early_rate, 0.5) << "delta " << delta;  // layer 5 (4 %) is safe and usually certified
  }
}

TEST(RiskGuarantee, ExitsAtTheFirstLayerWhenEverythingIsSafe) {
  const std::vector<double> rates(10, 0.0);
  const Outcome o = simulate(rates, 1000, 0.01, 0.1, 50, 1, 3);
  EXPECT_EQ(o.violation_rate, 0.0);
  EXPECT_EQ(o.early_rate, 1.0);  // 0 of 1000: UCB = 0.0023 <= 0.01 at every layer
}

}  // namespace
}  // namespace navee
