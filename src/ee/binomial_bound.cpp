// One-sided Clopper-Pearson upper bound for a binomial rate: the largest rate p under which seeing k or
// fewer events in n trials still has probability at least delta. The binomial tail is the regularized
// incomplete beta function, P(X <= k | n, p) = I_{1-p}(n-k, k+1), evaluated by its continued fraction
// (Abramowitz & Stegun 26.5.8) with a log-gamma prefactor, so that it stays accurate for n up to 1e6 and
// beyond, where summing probability terms would underflow and take n steps.

#include <navee/core/error.hpp>
#include <navee/ee/selection.hpp>

#include <cmath>

namespace navee {

namespace {

// The continued fraction of I_x(a, b) (without its prefactor), by the modified Lentz method. It converges
// quickly for x < (a+1)/(a+b+2); the caller uses the symmetry I_x(a,b) = 1 - I_{1-x}(b,a) otherwise.
double beta_continued_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEpsilon = 1e-15;
  const auto guard = [&](double v) { return std::fabs(v) < kTiny ? kTiny : v; };
  // Convergence takes O(sqrt(max(a, b))) terms; the cap only keeps a pathological input from spinning.
  const int max_terms = 1000 + static_cast<int>(20.0 * std::sqrt(a + b));
  double c = 1.0;
  double d = 1.0 / guard(1.0 - (a + b) * x / (a + 1.0));
  double h = d;
  for (int m = 1; m <= max_terms; ++m) {
    const double md = m;
    const double even = md * (b - md) * x / ((a + 2 * md - 1) * (a + 2 * md));
    d = 1.0 / guard(1.0 + even * d);
    c = guard(1.0 + even / c);
    h *= d * c;
    const double odd = -(a + md) * (a + b + md) * x / ((a + 2 * md) * (a + 2 * md + 1));
    d = 1.0 / guard(1.0 + odd * d);
    c = guard(1.0 + odd / c);
    const double step = d * c;
    h *= step;
    if (std::fabs(step - 1.0) < kEpsilon) break;
  }
  return h;
}

// I_x(a, b) for a, b > 0.
double regularized_incomplete_beta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(log_front);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_continued_fraction(a, b, x) / a;
  return 1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b;
}

// P(X <= k) for X ~ Binomial(n, p), 0 <= k < n.
double binomial_cdf(int64_t k, int64_t n, double p) {
  return regularized_incomplete_beta(static_cast<double>(n - k), static_cast<double>(k + 1), 1.0 - p);
}

}  // namespace

double binomial_upper_bound(int64_t k, int64_t n, double delta) {
  if (!(delta > 0.0 && delta < 1.0)) fail("binomial upper bound: delta = {}, expected 0 < delta < 1", delta);
  if (n < 0 || k < 0 || k > n) fail("binomial upper bound: k = {} of n = {}, expected 0 <= k <= n", k, n);
  if (n == 0 || k == n) return 1.0;  // no evidence against any rate
  // Closed form of (1-u)^n = delta; expm1 keeps it exact for tiny bounds.
  if (k == 0) return -std::expm1(std::log(delta) / static_cast<double>(n));

  // The tail falls monotonically in p: bisect for the rate where it crosses delta. The upper end of the
  // final bracket is returned, so that rounding never makes the bound anti-conservative.
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;  // the bracket is down to adjacent doubles
    if (binomial_cdf(k, n, mid) > delta)
      lo = mid;
    else
      hi = mid;
  }
  return hi;
}

}  // namespace navee
