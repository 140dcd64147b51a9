// The HTML report: one file that opens anywhere (inline CSS and SVG, no scripts, no fonts or images
// fetched), so that it can be mailed, archived next to the exit table and opened years later.

#include <navee/core/error.hpp>
#include <navee/core/html.hpp>
#include <navee/ee/report.hpp>

#include "ee/report_charts.hpp"
#include "ee/report_format.hpp"

#include <fmt/format.h>

#include <array>

namespace navee {

namespace {

using report::milliseconds;
using report::percent;

using html::esc;
using html::kv_row;
using html::td;
using html::td_num;
using html::th;

// The report's own table rules, on top of the style both HTML reports share.
constexpr const char* kTableStyle = R"(td.nowrap { white-space: nowrap; }
tr.group td { background: #fafafa; font-weight: bold; }
tr.navee td { background: #eef6ee; }
table.kv th { width: 170px; }
)";

std::string file_cell(const std::string& path, const std::string& sha) {
  if (path.empty()) return "<span class=\"muted\">(none)</span>";
  return fmt::format("<code>{}</code> <span class=\"muted\">sha256 {}</span>", esc(path), esc(report::sha_prefix(sha)));
}

std::string run_section(const ReportInput& in) {
  const Profile& p = *in.profile;
  std::string h = "<section id=\"run\">\n<h2>Run</h2>\n<table class=\"kv\">\n";
  h += kv_row("model", file_cell(p.model.model_path, p.model.model_sha256));
  h += kv_row("mmproj", file_cell(p.model.mmproj_path, p.model.mmproj_sha256));
  h += kv_row("architecture", esc(p.model.architecture) +
                                  (p.model.name.empty() ? "" : " <span class=\"muted\">(" + esc(p.model.name) + ")</span>"));
  h += kv_row("decoder layers L", fmt::format("{}", p.n_layers));
  h += kv_row("manifest", file_cell(p.manifest_path, p.manifest_sha256));
  h += kv_row("prompt template", esc(p.prompt_template));
  std::string shards;
  for (const auto& s : p.shards) shards += fmt::format("{}{}/{}", shards.empty() ? "" : ", ", s.index, s.count);
  h += kv_row("records / profiled", fmt::format("{} / {} samples{}", p.records_total, p.samples.size(),
                                                shards.empty() ? "" : esc(" (shards " + shards + ")")));
  h += "</table>\n";

  h += "<h3>Samples per task and split</h3>\n<table>\n<thead><tr>";
  for (const char* c : {"task", "labels", "scoring", "train", "calibration", "test", "total"}) h += th(c);
  h += "</tr></thead>\n<tbody>\n";
  for (const auto& t : p.tasks) {
    std::array<int64_t, 3> n{};
    for (const auto& s : p.samples) {
      const auto k = static_cast<size_t>(s.split);
      if (s.task == t.id && k < n.size()) ++n[k];  // a profile made in memory is not validated
    }
    std::string labels;
    for (const auto& l : t.labels) labels += (labels.empty() ? "" : ", ") + l;
    h += "<tr>" + td(t.id) + td(labels) + td(t.scoring);
    for (int64_t k : n) h += td_num(fmt::format("{}", k));
    h += td_num(fmt::format("{}", n[0] + n[1] + n[2])) + "</tr>\n";
  }
  h += "</tbody>\n</table>\n</section>\n";
  return h;
}

std::string layers_section(const ReportInput& in) {
  std::string h = "<section id=\"layers\">\n<h2>Layer-wise accuracy</h2>\n";
  h += "<p>Accuracy of the label prediction when the model exits after l decoder blocks, per split. The dashed "
       "line is the full model's accuracy (l = L) on the split the Nav-EE rule read; the solid vertical line is "
       "the selected Nav-EE exit, the dashed orange one the General-EE (fixed fraction) exit.</p>\n";
  for (const auto& c : in.tasks) {
    if (count_layers(*in.profile, c.task, SplitSelection::All).n == 0) {
      h += fmt::format("<p class=\"muted\">{}: no samples were profiled, so there is nothing to plot.</p>\n",
                       esc(c.task));
      continue;
    }
    h += "<figure>\n" + report::accuracy_chart_svg(*in.profile, c);
    h += fmt::format("<figcaption>{}: Nav-EE exit {} of {} ({}).</figcaption>\n</figure>\n", esc(c.task),
                     c.navee.exit_layer, in.profile->n_layers, esc(c.navee.detail.empty() ? "no detail" : c.navee.detail));
  }
  if (in.tasks.empty()) h += "<p class=\"muted\">No tasks were selected.</p>\n";
  return h + "</section>\n";
}

std::string selected_section(const ReportInput& in) {
  const int L = in.profile->n_layers;
  std::string h = "<section id=\"selected\">\n<h2>Selected exits</h2>\n<table>\n<thead><tr>";
  for (const char* c : {"task", "policy", "exit layer", "share of L", "selected on", "select acc.", "test acc.",
                        "full acc. (test)", "expected latency", "full latency", "saving"})
    h += th(c);
  h += "</tr></thead>\n<tbody>\n";
  for (const auto& c : in.tasks) {
    const auto& r = c.navee;
    h += "<tr>" + td(c.task) + td(selection_policy_name(r.policy)) + td_num(fmt::format("{} / {}", r.exit_layer, L)) +
         td_num(L > 0 ? percent(static_cast<double>(r.exit_layer) / L) : "n/a") +
         "<td class=\"nowrap\">" + esc(fmt::format("{} (n = {})", r.selected_on, r.n_select)) + "</td>" +
         td_num(r.n_select > 0 ? percent(r.select_accuracy) : "n/a") +
         td_num(r.n_test > 0 ? percent(r.test_accuracy) : "n/a") +
         td_num(r.n_test > 0 ? percent(r.full_test_accuracy) : "n/a") + td_num(milliseconds(r.expected_latency_ms)) +
         td_num(milliseconds(r.full_latency_ms)) + td_num(report::saving(r.full_latency_ms, r.expected_latency_ms)) +
         "</tr>\n";
  }
  return h + "</tbody>\n</table>\n</section>\n";
}

std::string comparison_rows(const TaskComparison& c, int L) {
  struct Method {
    std::string name, exit;
    const SelectionResult* result;  // nullptr: the full model
    bool skipped = false;
  };
  const Method methods[] = {
      {"Full model", fmt::format("{}", L), nullptr},
      {"Nav-EE (" + std::string(selection_policy_name(c.navee.policy)) + ")", report::exit_text(c.navee), &c.navee},
      {"General-EE (fraction)", report::exit_text(c.fraction), &c.fraction},
      {"Confidence", confidence_skipped(c) ? "n/a" : report::exit_text(c.confidence), &c.confidence,
       confidence_skipped(c)},
  };
  const auto full_acc = report::shown_accuracy(c.navee);
  std::string h = fmt::format("<tr class=\"group\"><td colspan=\"6\">{}</td></tr>\n", esc(c.task));
  for (const auto& m : methods) {
    h += m.result == &c.navee ? "<tr class=\"navee\">" : "<tr>";
    h += td(m.name) + td_num(m.exit);
    if (m.skipped) {
      h += fmt::format("<td colspan=\"4\" class=\"muted\">{}</td></tr>\n", esc(m.result->detail));
      continue;
    }
    const SelectionResult& r = m.result ? *m.result : c.navee;
    const auto acc = report::shown_accuracy(r);
    const double a = m.result ? acc.at_exit : acc.at_full;
    const double lat = m.result ? r.expected_latency_ms : r.full_latency_ms;
    std::string acc_text = acc.available ? percent(a) + (acc.held_out ? "" : " *") : "n/a";
    h += td_num(acc_text);
    h += td_num(acc.available && full_acc.available && m.result ? report::percent_points(a - full_acc.at_full) : "");
    h += td_num(milliseconds(lat));
    h += td_num(m.result ? report::saving(c.navee.full_latency_ms, lat) : "") + "</tr>\n";
  }
  return h;
}

std::string comparison_section(const ReportInput& in) {
  std::string h = "<section id=\"comparison\">\n<h2>Full model vs Nav-EE vs baselines</h2>\n";
  h += "<p>Accuracy on the test split (held out from every rule; * marks the selection split where a task has no "
       "test samples), its change against the full model in percentage points, the expected latency of one "
       "answer and the saving against the full model.</p>\n<table>\n<thead><tr>";
  for (const char* c : {"method", "exit layer", "accuracy", "vs full", "latency", "saving"}) h += th(c);
  h += "</tr></thead>\n<tbody>\n";
  for (const auto& c : in.tasks) h += comparison_rows(c, in.profile->n_layers);
  return h + "</tbody>\n</table>\n</section>\n";
}

int answer_tokens(const ReportInput& in) { return in.options ? in.options->n_answer_tokens : 1; }

std::string latency_section(const ReportInput& in) {
  std::string h = "<section id=\"latency\">\n<h2>Latency against exit layer</h2>\n";
  const std::string svg = report::latency_chart_svg(*in.profile, in.tasks, answer_tokens(in));
  if (svg.empty())
    return h + "<p class=\"muted\">The profile has no latency measurements (run <code>navee bench-exits</code> and "
               "profile with them), so expected latencies and savings are not available.</p>\n</section>\n";
  h += "<p>Measured Lat(l): the vision encoder does not depend on l; prefill covers the whole prompt including the "
       "image rows; decode is per generated token. Dashed vertical lines mark each task's Nav-EE exit.</p>\n";
  return h + "<figure>\n" + svg + "</figure>\n</section>\n";
}

std::string policy_parameters(const SelectionOptions& o) {
  std::string navee = fmt::format("Nav-EE policy <code>{}</code>", esc(selection_policy_name(o.policy)));
  switch (o.policy) {
    case SelectionPolicy::Paper: navee += ": the earliest l with Acc_train(l) &gt;= Acc_train(L)"; break;
    case SelectionPolicy::Tolerance:
      navee += fmt::format(": the earliest l with Acc_train(l) &gt;= Acc_train(L) - {}", o.epsilon);
      break;
    case SelectionPolicy::Risk:
      navee += fmt::format(
          ": Learn-then-Test on the calibration split; the chosen exit loses more than epsilon = {} accuracy with "
          "probability at most delta = {}",
          o.epsilon, o.delta);
      break;
    case SelectionPolicy::Fraction: navee += fmt::format(": ceil({} L)", o.fraction); break;
    case SelectionPolicy::Confidence: navee += fmt::format(": per sample, tau = {}", o.tau); break;
  }
  std::string h = "<li>" + navee + ".</li>\n";
  h += fmt::format("<li>General-EE (the paper's fixed-fraction baseline): l = ceil({} L).</li>\n", o.fraction);
  h += fmt::format(
      "<li>Confidence baseline: per sample, the first layer whose top label probability reaches tau = {} (else L); "
      "the table shows the mean exit layer.</li>\n",
      o.tau);
  return h;
}

std::string notes_section(const ReportInput& in) {
  std::string h = "<section id=\"notes\">\n<h2>Notes</h2>\n<ul>\n";
  h += "<li>Exit layer l means decoder blocks 0..l-1 run, then the model's own final norm and head; l = L is the "
       "full model.</li>\n";
  if (in.options) h += policy_parameters(*in.options);
  const int n = answer_tokens(in);
  h += fmt::format(
      "<li>Expected latency = vision + prefill(l) + {} x decode(l) (decode steps per answer), from the profile's "
      "measurements (interpolated between measured layers); saving = 1 - latency / full-model latency.</li>\n",
      n);
  h += "<li>A confidence baseline marked n/a was skipped, for the reason given in its row: it thresholds label "
       "probabilities, which generate-mode tasks do not record.</li>\n";
  h += "</ul>\n<h3>Per-task details</h3>\n<ul>\n";
  for (const auto& c : in.tasks) {
    h += fmt::format("<li>{}: Nav-EE: {}; General-EE: {}; confidence: {}</li>\n", esc(c.task),
                     esc(c.navee.detail.empty() ? "-" : c.navee.detail),
                     esc(c.fraction.detail.empty() ? "-" : c.fraction.detail),
                     esc(c.confidence.detail.empty() ? "-" : c.confidence.detail));
  }
  return h + "</ul>\n</section>\n";
}

}  // namespace

std::string render_report_html(const ReportInput& input) {
  if (input.profile == nullptr) fail("render_report_html: the report input has no profile");
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  h += "<title>" + esc(input.title) + "</title>\n<style>" + html::report_style(1000, kTableStyle) +
       "</style>\n</head>\n<body>\n";
  h += "<header>\n<h1>" + esc(input.title) + "</h1>\n";
  if (!input.generated_by.empty()) h += "<p class=\"muted\">Generated by <code>" + esc(input.generated_by) + "</code></p>\n";
  h += "</header>\n";
  h += run_section(input);
  h += layers_section(input);
  h += selected_section(input);
  h += comparison_section(input);
  h += latency_section(input);
  h += notes_section(input);
  h += "</body>\n</html>\n";
  return h;
}

}  // namespace navee
