#pragma once
// The Nav-EE report: one self-contained HTML file (inline SVG, no scripts, no external resources) that
// opens in any browser, and a short terminal summary.
//
// Sections: the run (model identity, manifest, sample counts per task and split); layer-wise accuracy per
// task with the full-depth accuracy as a dashed line and the selected exit marked (the paper's layer-wise
// accuracy figure); the selected-exit table; full vs Nav-EE vs fraction vs confidence accuracy and latency
// per task (the paper's result tables); latency against exit layer (vision, prefill, decode).

#include <navee/ee/profile.hpp>
#include <navee/ee/selection.hpp>

#include <optional>
#include <string>
#include <vector>

namespace navee {

struct TaskComparison {
  std::string task;
  SelectionResult navee;       // the policy the exit table uses
  SelectionResult fraction;    // General-EE baseline
  SelectionResult confidence;  // confidence baseline; exit_layer 0 (and `detail` saying why) when skipped
};

// True when the confidence baseline could not run for this task (see compare_policies).
bool confidence_skipped(const TaskComparison& c);

struct ReportInput {
  const Profile* profile = nullptr;
  std::vector<TaskComparison> tasks;
  std::string title = "Nav-EE profile report";
  std::string generated_by;  // command line, shown in the header
  // The options compare_policies was given: the notes state the policies' parameters from them. Without
  // them the notes list each selection's own detail only.
  std::optional<SelectionOptions> options;
};

// Selections for every task of the profile: `navee_policy` for the Nav-EE column, plus the two baselines
// with their options (fraction, tau) from `navee_policy`. The confidence baseline needs label
// probabilities: for a task scored in generate mode (or without samples carrying them) it is skipped, not an
// error: its result then has exit_layer 0, policy Confidence and a `detail` that says so.
std::vector<TaskComparison> compare_policies(const Profile& p, const SelectionOptions& navee_policy);

std::string render_report_html(const ReportInput& input);
std::string render_report_summary(const ReportInput& input);  // plain text for terminals

}  // namespace navee
