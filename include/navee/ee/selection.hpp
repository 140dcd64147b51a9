#pragma once
// Choosing a task's exit layer from its profile (Nav-EE Eq. 1-3 and safer rules).
//
//   paper       l* = min{ l : Acc_train(l) >= Acc_train(L) }  (the paper's aggressive rule)
//   tolerance   l* = min{ l : Acc_train(l) >= Acc_train(L) - epsilon }
//   risk        Learn-then-Test on the calibration split: the loss of exit l is the share of samples the
//               full model gets right and exit l gets wrong (it bounds Acc(L) - Acc(l) from above). For
//               l = L-1, L-2, ... (fixed-sequence testing, deep to shallow) H0: loss(l) > epsilon is
//               rejected when the one-sided Clopper-Pearson upper bound at level delta is <= epsilon; the
//               first acceptance stops the sequence. l* is the shallowest rejected layer (L if none), so
//               P(loss(l*) > epsilon) <= delta.
//   fraction    the paper's General-EE baseline: l* = ceil(fraction * L)
//   confidence  per sample: the first layer whose top label probability reaches tau (else L); reported as
//               the mean exit layer and its accuracy.
// Every result carries the layer, accuracies on the selection split and the test split, and the expected
// latency from the profile's Lat(l).

#include <navee/ee/profile.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee {

enum class SelectionPolicy { Paper, Tolerance, Risk, Fraction, Confidence };
std::string_view selection_policy_name(SelectionPolicy p);  // paper | tolerance | risk | fraction | confidence
std::optional<SelectionPolicy> selection_policy_from_name(std::string_view name);

struct SelectionOptions {
  SelectionPolicy policy = SelectionPolicy::Paper;
  double epsilon = 0.02;   // tolerance, risk: accuracy that may be lost
  double delta = 0.1;      // risk: allowed probability that the loss exceeds epsilon
  double fraction = 0.5;   // fraction
  double tau = 0.9;        // confidence
  int n_answer_tokens = 1; // decode steps counted in the expected latency (first-token scoring: 1)
};

struct SelectionResult {
  std::string task;
  SelectionPolicy policy = SelectionPolicy::Paper;
  int exit_layer = 0;            // confidence: the deepest layer any sample used
  double mean_exit_layer = 0;    // = exit_layer except for confidence
  std::string selected_on;       // split the rule read (train | calibration | none)
  int64_t n_select = 0, n_test = 0;
  double select_accuracy = 0;    // at the chosen exit, on selected_on
  double test_accuracy = 0;      // at the chosen exit, on test
  double full_select_accuracy = 0, full_test_accuracy = 0;  // at L
  double expected_latency_ms = 0;       // vision + prefill(l) + n_answer_tokens * decode(l); 0 without latency
  double full_latency_ms = 0;
  std::string detail;            // e.g. "UCB(loss) at 5 = 0.018 <= 0.02" or "no layer reaches 0.85"
};

SelectionResult select_exit(const Profile& p, std::string_view task_id, const SelectionOptions& options);

// Latency of exit l from the profile's measurements, linearly interpolated between measured layers (and
// extrapolated through the origin-free line of the two nearest); 0 when the profile has none.
double expected_latency_ms(const Profile& p, double exit_layer, int n_answer_tokens);

// The rules on bare numbers (the unit tests' level): correct[l-1] of n samples at exit l.
int paper_exit(std::span<const int64_t> correct, int64_t n);
int tolerance_exit(std::span<const int64_t> correct, int64_t n, double epsilon);
// losses[l-1]: samples right at L and wrong at l, of n calibration samples.
int risk_exit(std::span<const int64_t> losses, int64_t n, double epsilon, double delta);
int fraction_exit(int n_layers, double fraction);
// One-sided Clopper-Pearson upper confidence bound for a binomial rate: P(rate > bound) <= delta.
double binomial_upper_bound(int64_t k, int64_t n, double delta);

}  // namespace navee
