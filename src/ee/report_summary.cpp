// The terminal summary: one row per task, the numbers a user checks before opening the HTML report.

#include <navee/core/error.hpp>
#include <navee/ee/report.hpp>

#include "ee/report_format.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>

namespace navee {

namespace {

constexpr size_t kColumns = 6;
using Row = std::array<std::string, kColumns>;

std::string arrow(const std::string& from, const std::string& to) { return from + " -> " + to; }

}  // namespace

std::string render_report_summary(const ReportInput& input) {
  if (input.profile == nullptr) fail("render_report_summary: the report input has no profile");
  const Profile& p = *input.profile;

  std::vector<Row> rows;
  rows.push_back({"task", "policy", "exit", "accuracy full -> nav-ee", "latency full -> nav-ee", "saving"});
  bool any_not_held_out = false;
  for (const auto& c : input.tasks) {
    const auto& r = c.navee;
    const auto acc = report::shown_accuracy(r);
    std::string acc_text = "n/a (no samples)";
    if (acc.available) {
      acc_text = arrow(report::percent(acc.at_full), report::percent(acc.at_exit));
      if (!acc.held_out) acc_text += " *", any_not_held_out = true;
    }
    const std::string lat_text = r.full_latency_ms > 0
                                     ? arrow(report::milliseconds(r.full_latency_ms),
                                             report::milliseconds(r.expected_latency_ms))
                                     : "n/a";
    rows.push_back({c.task, std::string(selection_policy_name(r.policy)),
                    fmt::format("{}/{}", r.exit_layer, p.n_layers), acc_text, lat_text,
                    report::saving(r.full_latency_ms, r.expected_latency_ms)});
  }

  std::array<size_t, kColumns> width{};
  for (const auto& row : rows)
    for (size_t i = 0; i < kColumns; ++i) width[i] = std::max(width[i], row[i].size());

  std::string out = fmt::format("{}: {} ({}, L = {}), {} samples\n", input.title,
                                p.model.name.empty() ? p.model.model_path : p.model.name, p.model.architecture,
                                p.n_layers, p.samples.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    std::string line;
    for (size_t i = 0; i < kColumns; ++i) {
      // Text columns left-aligned, numeric ones right-aligned; the last column needs no padding.
      const bool numeric = i >= 2;
      if (i > 0) line += "  ";
      line += numeric ? fmt::format("{:>{}}", rows[k][i], width[i]) : fmt::format("{:<{}}", rows[k][i], width[i]);
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
    if (k == 0) {
      size_t total = 0;
      for (size_t w : width) total += w;
      out += std::string(total + 2 * (kColumns - 1), '-') + "\n";
    }
  }
  if (input.tasks.empty()) out += "(no tasks)\n";
  out += "accuracy on the test split";
  if (any_not_held_out) out += "; * on the selection split (the task has no test samples)";
  out += "\n";
  return out;
}

}  // namespace navee
