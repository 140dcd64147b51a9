#include "ee/report_format.hpp"

#include <fmt/format.h>

#include <cmath>

namespace navee::report {

std::string percent(double fraction) {
  if (!std::isfinite(fraction)) return "n/a";
  return fmt::format("{:.1f}%", 100.0 * fraction);
}

std::string percent_points(double delta_fraction) {
  if (!std::isfinite(delta_fraction)) return "n/a";
  const double pp = 100.0 * delta_fraction;
  // -0.04 pp would print as "-0.0 pp": a sign that says something the digits do not.
  if (std::fabs(pp) < 0.05) return "0.0 pp";
  return fmt::format("{:+.1f} pp", pp);
}

std::string milliseconds(double ms) {
  if (!std::isfinite(ms) || ms <= 0) return "n/a";
  return fmt::format("{:.1f} ms", ms);
}

std::string saving(double full_ms, double ms) {
  if (!std::isfinite(full_ms) || !std::isfinite(ms) || full_ms <= 0 || ms <= 0) return "n/a";
  return fmt::format("{:.1f}%", 100.0 * (1.0 - ms / full_ms));
}

std::string sha_prefix(std::string_view sha256) {
  if (sha256.empty()) return "(none)";
  return std::string(sha256.substr(0, 12));
}

ShownAccuracy shown_accuracy(const SelectionResult& r) {
  if (r.n_test > 0) return {r.test_accuracy, r.full_test_accuracy, true, true};
  if (r.n_select > 0) return {r.select_accuracy, r.full_select_accuracy, false, true};
  return {0, 0, false, false};
}

std::string exit_text(const SelectionResult& r) {
  if (r.policy == SelectionPolicy::Confidence) return fmt::format("{:.1f} (mean)", r.mean_exit_layer);
  return fmt::format("{}", r.exit_layer);
}

}  // namespace navee::report
