#pragma once
// The report's SVG figures, built on core's svg_line_chart.

#include <navee/ee/report.hpp>

#include <string>
#include <vector>

namespace navee::report {

// Accuracy against exit layer 1..L for one task: a curve per split that has samples, the full-depth
// accuracy on the split the Nav-EE rule read as a dashed horizontal line, the mean true-label confidence
// (when the task has label probabilities) and vertical markers at the Nav-EE and General-EE exits.
std::string accuracy_chart_svg(const Profile& p, const TaskComparison& c);

// Lat(l) from the profile: vision, prefill, decode per token and the total for `n_answer_tokens`
// decode steps, with each task's Nav-EE exit marked. Empty when the profile has no latency.
std::string latency_chart_svg(const Profile& p, const std::vector<TaskComparison>& tasks, int n_answer_tokens);

}  // namespace navee::report
