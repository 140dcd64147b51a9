// The exit rules on bare counts: correct[l-1] (or losses[l-1]) of n samples at exit l = 1..L.

#include <navee/core/error.hpp>
#include <navee/ee/selection.hpp>

#include <algorithm>
#include <cmath>

namespace navee {

namespace {

// Accuracies are shares of the same n, so rules compare counts. Shares given by the user (epsilon) are
// scaled to counts with a little slack, so that a gap of exactly epsilon (83 of 100 against 85 with
// epsilon 0.02) counts as within it despite 0.85 - 0.02 rounding below 0.83.
constexpr double kCountSlack = 1e-9;

void check_counts(std::span<const int64_t> counts, int64_t n, const char* rule, const char* what) {
  if (counts.empty()) fail("{} exit: no layers", rule);
  if (n < 0) fail("{} exit: n = {}, expected >= 0", rule, n);
  for (size_t i = 0; i < counts.size(); ++i)
    if (counts[i] < 0 || counts[i] > n)
      fail("{} exit: {} at layer {} is {}, expected 0..n = {}", rule, what, i + 1, counts[i], n);
}

void check_share(double v, const char* rule, const char* name) {
  if (!(v >= 0.0 && v <= 1.0)) fail("{} exit: {} = {}, expected 0 <= {} <= 1", rule, name, v, name);
}

}  // namespace

int paper_exit(std::span<const int64_t> correct, int64_t n) {
  check_counts(correct, n, "paper", "correct");
  const auto n_layers = static_cast<int>(correct.size());
  if (n == 0) return n_layers;  // nothing measured: no evidence for an early exit
  for (int l = 1; l <= n_layers; ++l)
    if (correct[static_cast<size_t>(l - 1)] >= correct.back()) return l;
  return n_layers;
}

int tolerance_exit(std::span<const int64_t> correct, int64_t n, double epsilon) {
  check_counts(correct, n, "tolerance", "correct");
  check_share(epsilon, "tolerance", "epsilon");
  const auto n_layers = static_cast<int>(correct.size());
  if (n == 0) return n_layers;
  const double allowed_gap = epsilon * static_cast<double>(n) + kCountSlack;
  for (int l = 1; l <= n_layers; ++l)
    if (static_cast<double>(correct.back() - correct[static_cast<size_t>(l - 1)]) <= allowed_gap) return l;
  return n_layers;
}

int risk_exit(std::span<const int64_t> losses, int64_t n, double epsilon, double delta) {
  check_counts(losses, n, "risk", "losses");
  check_share(epsilon, "risk", "epsilon");
  if (!(delta > 0.0 && delta < 1.0)) fail("risk exit: delta = {}, expected 0 < delta < 1", delta);
  const auto n_layers = static_cast<int>(losses.size());
  // Fixed-sequence testing: each null hypothesis is tested at the full level delta, in a fixed order from
  // deep (most likely safe) to shallow, stopping at the first one not rejected. The family-wise error
  // stays at delta without a Bonferroni split because no layer is tested unless all deeper ones passed.
  int chosen = n_layers;
  for (int l = n_layers - 1; l >= 1; --l) {
    if (binomial_upper_bound(losses[static_cast<size_t>(l - 1)], n, delta) > epsilon) break;
    chosen = l;
  }
  return chosen;
}

int fraction_exit(int n_layers, double fraction) {
  if (n_layers < 1) fail("fraction exit: n_layers = {}, expected >= 1", n_layers);
  if (!(fraction >= 0.0 && fraction <= 1.0)) fail("fraction exit: fraction = {}, expected 0..1", fraction);
  // The slack keeps 0.1 * 30 = 3.0000000000000004 from rounding up to 4.
  const auto l = static_cast<int>(std::ceil(fraction * n_layers - kCountSlack));
  return std::clamp(l, 1, n_layers);
}

}  // namespace navee
