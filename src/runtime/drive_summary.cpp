// The numbers `navee drive` ends with: per scene context, how fast the frames were, what early exit saved
// against full depth on the same frames, and how often it still gave the full model's answer.

#include <navee/core/error.hpp>
#include <navee/runtime/drive_report.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace navee::runtime {
namespace {

// Everything of one context (or of the whole drive) collected before the statistics are taken.
struct Tally {
  ContextSummary s;
  std::vector<double> total, full;
  double sum_total = 0.0, sum_full = 0.0;  // frames that have both
  bool any_full = false;
  int64_t answers = 0, agreed = 0;
  int64_t truth_answers = 0, truth_correct = 0, truth_full_answers = 0, truth_full_correct = 0;
  std::map<std::string, std::map<int, int64_t>> exit_counts;  // task -> exit layer -> results
};

void add_frame(Tally& t, const FrameResult& f) {
  if (f.late) ++t.s.late;
  if (f.dropped) {
    ++t.s.dropped;  // never ran: no latency, no answers
    return;
  }
  ++t.s.frames;
  t.total.push_back(f.latency.total_ms);
  if (f.full_depth_total_ms) {
    t.full.push_back(*f.full_depth_total_ms);
    t.sum_total += f.latency.total_ms;
    t.sum_full += *f.full_depth_total_ms;
    t.any_full = true;
  }
  std::map<std::string, int> seen;  // task -> results of it so far in this frame
  for (const TaskResult& r : f.tasks) {
    const int k = seen[r.task]++;
    const std::string key = k == 0 ? r.task : fmt::format("{}#{}", r.task, k);
    // A skipped task (exit 0: the no_roi fallback's skip) gave no answer and ran no block: only its
    // fallback is counted.
    const bool ran = r.exit_layer > 0;
    if (const auto it = f.full_depth_labels.find(key); ran && it != f.full_depth_labels.end()) {
      ++t.answers;
      if (it->second == r.label) ++t.agreed;
    }
    if (const auto truth = f.truth_labels.find(key); ran && truth != f.truth_labels.end()) {
      ++t.truth_answers;
      if (truth->second == r.label) ++t.truth_correct;
      if (const auto full = f.full_depth_labels.find(key); full != f.full_depth_labels.end()) {
        ++t.truth_full_answers;
        if (truth->second == full->second) ++t.truth_full_correct;
      }
    }
    if (ran) ++t.exit_counts[r.task][r.exit_layer];
    std::string_view rest = r.fallback;
    while (!rest.empty()) {
      const size_t plus = rest.find('+');
      const std::string_view name = rest.substr(0, plus);
      if (!name.empty()) ++t.s.fallbacks[std::string(name)];
      rest = plus == std::string_view::npos ? std::string_view() : rest.substr(plus + 1);
    }
  }
}

ContextSummary finish(Tally t) {
  ContextSummary s = std::move(t.s);
  s.p50_ms = percentile(t.total, 50);
  s.p95_ms = percentile(t.total, 95);
  s.max_ms = percentile(t.total, 100);
  if (!t.full.empty()) {
    s.full_p50_ms = percentile(t.full, 50);
    s.full_p95_ms = percentile(t.full, 95);
    s.full_max_ms = percentile(t.full, 100);
  }
  if (t.any_full && t.sum_full > 0.0) s.saving = 1.0 - t.sum_total / t.sum_full;
  if (t.answers > 0) s.agreement = static_cast<double>(t.agreed) / static_cast<double>(t.answers);
  s.truth_answers = t.truth_answers;
  if (t.truth_answers > 0) s.accuracy = static_cast<double>(t.truth_correct) / static_cast<double>(t.truth_answers);
  if (t.truth_full_answers > 0)
    s.full_depth_accuracy = static_cast<double>(t.truth_full_correct) / static_cast<double>(t.truth_full_answers);
  for (const auto& [task, counts] : t.exit_counts) {
    // Most frequent; a tie goes to the shallower exit (the map is ordered, so the first maximum).
    const auto best = std::max_element(counts.begin(), counts.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    s.exits[task] = best->first;
  }
  return s;
}

std::string ms_cell(double v, bool present) { return present ? fmt::format("{:.1f}", v) : "-"; }

std::string exits_cell(const ContextSummary& c) {
  std::string out;
  for (const auto& [task, layer] : c.exits) out += fmt::format("{}{}@{}", out.empty() ? "" : " ", task, layer);
  return out.empty() ? "-" : out;
}

}  // namespace

double percentile(std::vector<double> values, double p) {
  if (!(p >= 0.0 && p <= 100.0)) fail("percentile: p = {} is outside [0, 100]", p);
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  // Nearest rank: the smallest value with at least p% of the values at or below it. The epsilon keeps
  // p * n / 100 that is a whole number in exact arithmetic from rounding up to the next rank.
  const double n = static_cast<double>(values.size());
  const double rank = std::ceil(p * n / 100.0 - 1e-9);
  const size_t k = static_cast<size_t>(std::clamp(rank, 1.0, n));
  return values[k - 1];
}

DriveSummary summarize_drive(std::span<const FrameResult> frames, int n_layers) {
  std::vector<Tally> per_context;
  Tally all;
  all.s.context = "all";
  for (const FrameResult& f : frames) {
    auto it = std::find_if(per_context.begin(), per_context.end(), [&](const Tally& t) { return t.s.context == f.context; });
    if (it == per_context.end()) {
      per_context.emplace_back();
      per_context.back().s.context = f.context;
      it = per_context.end() - 1;
    }
    add_frame(*it, f);
    add_frame(all, f);
  }
  DriveSummary s;
  s.n_layers = n_layers;
  for (Tally& t : per_context) s.contexts.push_back(finish(std::move(t)));
  s.overall = finish(std::move(all));
  return s;
}

std::string drive_summary_text(const DriveSummary& s) {
  const std::vector<std::string> header{"context", "frames", "dropped", "late",    "p50 ms",
                                        "p95 ms",  "max ms", "full p50 ms", "saving", "exits"};
  std::vector<std::vector<std::string>> rows{header};
  std::vector<const ContextSummary*> all;
  for (const ContextSummary& c : s.contexts) all.push_back(&c);
  all.push_back(&s.overall);
  for (const ContextSummary* c : all) {
    const bool ran = c->frames > 0;
    rows.push_back({context_display_name(c->context), fmt::format("{}", c->frames), fmt::format("{}", c->dropped),
                    fmt::format("{}", c->late), ms_cell(c->p50_ms, ran), ms_cell(c->p95_ms, ran),
                    ms_cell(c->max_ms, ran), ms_cell(c->full_p50_ms.value_or(0), c->full_p50_ms.has_value()),
                    c->saving ? fmt::format("{:.1f}%", 100.0 * *c->saving) : "-", exits_cell(*c)});
  }
  std::vector<size_t> width(header.size(), 0);
  for (const auto& row : rows)
    for (size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (size_t i = 0; i < row.size(); ++i) {
      // Names left-aligned, numbers right-aligned so that their decimal points line up.
      const bool left = i == 0 || i + 1 == row.size();
      line += (i == 0 ? "" : "  ") + (left ? fmt::format("{:<{}}", row[i], width[i]) : fmt::format("{:>{}}", row[i], width[i]));
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  }
  if (s.overall.fallbacks.empty()) out += "fallbacks: none\n";
  for (const auto& [name, n] : s.overall.fallbacks) {
    std::string by_context;
    for (const ContextSummary& c : s.contexts) {
      if (const auto it = c.fallbacks.find(name); it != c.fallbacks.end()) {
        by_context +=
            fmt::format("{}{} {}", by_context.empty() ? "" : ", ", context_display_name(c.context), it->second);
      }
    }
    out += fmt::format("fallback {}: {} task run{} ({})\n", name, n, n == 1 ? "" : "s", by_context);
  }
  if (!s.overall.agreement) {
    out += "agreement with full depth: not measured\n";
  } else {
    std::string by_context;
    for (const ContextSummary& c : s.contexts) {
      if (!c.agreement) continue;
      by_context += fmt::format("{}{} {:.1f}%", by_context.empty() ? "" : ", ", context_display_name(c.context),
                                100.0 * *c.agreement);
    }
    out += fmt::format("agreement with full depth: {:.1f}% of answers ({})\n", 100.0 * *s.overall.agreement, by_context);
  }
  if (s.overall.accuracy) {
    std::string by_context;
    for (const ContextSummary& c : s.contexts) {
      if (!c.accuracy) continue;
      by_context += fmt::format("{}{} {:.1f}%", by_context.empty() ? "" : ", ", context_display_name(c.context),
                                100.0 * *c.accuracy);
      if (c.full_depth_accuracy) by_context += fmt::format(" (full {:.1f}%)", 100.0 * *c.full_depth_accuracy);
    }
    out += fmt::format("accuracy against ground truth: {:.1f}% of {} answers at the exits, {} at full depth ({})\n",
                       100.0 * *s.overall.accuracy, s.overall.truth_answers,
                       s.overall.full_depth_accuracy ? fmt::format("{:.1f}%", 100.0 * *s.overall.full_depth_accuracy)
                                                     : std::string("not measured"),
                       by_context);
  }
  return out;
}

std::string context_display_name(const std::string& context) { return context.empty() ? "(none)" : context; }

}  // namespace navee::runtime
