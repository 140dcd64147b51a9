#include "ee/report_charts.hpp"

#include <navee/core/svg_chart.hpp>

#include <fmt/format.h>

#include <array>
#include <map>

namespace navee::report {

namespace {

// One colour per split, kept across every task's chart so that the eye learns them once.
constexpr const char* kTrainColor = "#1f77b4";
constexpr const char* kCalibrationColor = "#d62728";
constexpr const char* kTestColor = "#2ca02c";
constexpr const char* kConfidenceColor = "#9a9a9a";
constexpr const char* kNaveeColor = "#111111";
constexpr const char* kFractionColor = "#e07b00";

struct SplitStyle {
  SplitSelection split;
  const char* name;
  const char* color;
};
constexpr std::array<SplitStyle, 3> kSplits = {{{SplitSelection::Train, "train", kTrainColor},
                                                {SplitSelection::Calibration, "calibration", kCalibrationColor},
                                                {SplitSelection::Test, "test", kTestColor}}};

SplitSelection split_read_by(const SelectionResult& r) {
  if (r.selected_on == "train") return SplitSelection::Train;
  if (r.selected_on == "calibration") return SplitSelection::Calibration;
  return SplitSelection::All;
}

const char* color_of(SplitSelection s) {
  for (const auto& style : kSplits)
    if (style.split == s) return style.color;
  return "#555555";
}

bool has_label_probabilities(const Profile& p, const std::string& task) {
  for (const auto& s : p.samples)
    if (s.task == task && !s.label_probs.empty()) return true;
  return false;
}

std::vector<double> layers(int n_layers) {
  std::vector<double> x;
  for (int l = 1; l <= n_layers; ++l) x.push_back(l);
  return x;
}

}  // namespace

std::string accuracy_chart_svg(const Profile& p, const TaskComparison& c) {
  const int L = p.n_layers;
  const auto x = layers(L);
  std::vector<ChartSeries> series;
  for (const auto& style : kSplits) {
    const LayerCounts counts = count_layers(p, c.task, style.split);
    if (counts.n == 0) continue;
    ChartSeries s;
    s.name = fmt::format("{} (n = {})", style.name, counts.n);
    s.color = style.color;
    s.x = x;
    for (int l = 1; l <= L; ++l) s.y.push_back(100.0 * counts.accuracy(l));
    series.push_back(std::move(s));
  }

  // The paper's reference line: the full model's accuracy on the split the rule compared against.
  SplitSelection ref = split_read_by(c.navee);
  LayerCounts ref_counts = count_layers(p, c.task, ref);
  if (ref_counts.n == 0) ref = SplitSelection::All, ref_counts = count_layers(p, c.task, ref);
  if (ref_counts.n > 0 && L > 0) {
    ChartSeries full;
    full.name = fmt::format("full depth, {}", split_selection_name(ref));
    full.color = color_of(ref);
    full.dashed = true;
    full.markers = false;
    full.x = {1.0, static_cast<double>(L)};
    full.y = {100.0 * ref_counts.accuracy(L), 100.0 * ref_counts.accuracy(L)};
    series.push_back(std::move(full));
  }

  if (has_label_probabilities(p, c.task)) {
    const LayerCounts all = count_layers(p, c.task, SplitSelection::All);
    ChartSeries conf;
    conf.name = "mean true-label prob.";
    conf.color = kConfidenceColor;
    conf.markers = false;
    conf.x = x;
    for (int l = 1; l <= L; ++l) conf.y.push_back(100.0 * all.mean_confidence(l));
    series.push_back(std::move(conf));
  }

  ChartSpec spec;
  spec.title = fmt::format("{}: accuracy against exit layer", c.task);
  spec.x_label = "exit layer l (decoder blocks run)";
  spec.y_label = "accuracy";
  spec.y_unit = std::string(1, '%');  // (assigning the literal "%" trips GCC 12 -Wrestrict)
  spec.y_min = 0;
  spec.y_max = 100;
  spec.integer_x = true;
  spec.width = 880;
  spec.height = 380;
  if (c.navee.exit_layer >= 1)
    spec.x_markers.push_back({static_cast<double>(c.navee.exit_layer),
                              fmt::format("Nav-EE ({}): {}", selection_policy_name(c.navee.policy), c.navee.exit_layer),
                              kNaveeColor, false});
  if (c.fraction.exit_layer >= 1)
    spec.x_markers.push_back(
        {static_cast<double>(c.fraction.exit_layer), fmt::format("General-EE: {}", c.fraction.exit_layer),
         kFractionColor, true});
  return svg_line_chart(spec, series);
}

std::string latency_chart_svg(const Profile& p, const std::vector<TaskComparison>& tasks, int n_answer_tokens) {
  if (p.latency.empty()) return {};
  ChartSeries vision{"vision", {}, {}, false, true, "#9467bd"};
  ChartSeries prefill{"prefill", {}, {}, false, true, "#1f77b4"};
  ChartSeries decode{"decode / token", {}, {}, false, true, "#2ca02c"};
  ChartSeries total{fmt::format("total ({} token{})", n_answer_tokens, n_answer_tokens == 1 ? "" : "s"), {}, {}, false,
                    true, "#111111"};
  for (const auto& row : p.latency) {
    const double l = row.exit_layer;
    vision.x.push_back(l), vision.y.push_back(row.vision_ms);
    prefill.x.push_back(l), prefill.y.push_back(row.prefill_ms);
    decode.x.push_back(l), decode.y.push_back(row.decode_ms);
    total.x.push_back(l), total.y.push_back(row.vision_ms + row.prefill_ms + n_answer_tokens * row.decode_ms);
  }

  ChartSpec spec;
  spec.title = "Latency against exit layer";
  spec.x_label = "exit layer l (decoder blocks run)";
  spec.y_label = "latency (ms)";
  spec.integer_x = true;
  spec.width = 880;
  spec.height = 400;
  // One marker per exit layer, naming every task that exits there (tasks often share an exit).
  std::map<int, std::string> exits;
  for (const auto& c : tasks)
    if (c.navee.exit_layer >= 1) {
      auto& names = exits[c.navee.exit_layer];
      names += (names.empty() ? "" : ", ") + c.task;
    }
  for (const auto& [layer, names] : exits)
    spec.x_markers.push_back({static_cast<double>(layer), fmt::format("{}: {}", layer, names), "#555555", true});
  return svg_line_chart(spec, {vision, prefill, decode, total});
}

}  // namespace navee::report
