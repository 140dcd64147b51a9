#pragma once
// Number formatting shared by the HTML report and the terminal summary, so both say the same thing the
// same way: accuracy in percent with one decimal, milliseconds with one decimal, "n/a" where a value
// was not measured (no samples on a split, no latency in the profile).

#include <navee/ee/selection.hpp>

#include <string>
#include <string_view>

namespace navee::report {

std::string percent(double fraction);                      // 0.853 -> "85.3%"
std::string percent_points(double delta_fraction);         // 0.012 -> "+1.2 pp"
std::string milliseconds(double ms);                       // 12.34 -> "12.3 ms"; <= 0 -> "n/a"
std::string saving(double full_ms, double ms);             // 1 - ms / full_ms in percent; "n/a" without latency
std::string sha_prefix(std::string_view sha256);           // the first 12 hex digits, "(none)" when empty

// The accuracy a table shows for a selection: on the test split when it has samples (honest: the rule
// never saw them), else on the split the rule read. `held_out` tells which.
struct ShownAccuracy {
  double at_exit = 0, at_full = 0;
  bool held_out = true;
  bool available = true;  // false: neither split has samples
};
ShownAccuracy shown_accuracy(const SelectionResult& r);

// "5" for a fixed exit, "5.3 (mean)" for the confidence baseline's per-sample exits.
std::string exit_text(const SelectionResult& r);

}  // namespace navee::report
