// DIR/report.html of `navee drive`: one file that opens anywhere (inline CSS and SVG, no scripts, nothing
// fetched), so that a drive can be looked at, mailed and archived next to its frames.jsonl. The charts
// share the drive's clock: the context bands tell which exits the other charts should show.

#include <navee/core/html.hpp>
#include <navee/core/svg_chart.hpp>
#include <navee/nav/map_svg.hpp>
#include <navee/runtime/drive_report.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

namespace navee::runtime {
namespace {

constexpr size_t kMaxTableRows = 500;  // a long drive's table would dwarf the charts it explains
constexpr const char* kFallbackRed = "#e00000";
constexpr const char* kLateOrange = "#e67e22";
constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"};

using html::esc;
using html::kv_row;
using html::td;
using html::td_num;
using html::th;

// The report's own table rules, on top of the style both HTML reports share.
constexpr const char* kTableStyle = R"(table.kv th { width: 170px; }
tr.all td { font-weight: bold; background: #fafafa; }
tr.dropped td { color: #888; }
tr.fallback td.fb { color: #b00000; }
)";

// The colour of a context in every chart: the map's colours when there are rules, else a palette in order
// of first appearance.
class ContextColours {
 public:
  ContextColours(const nav::SceneContextRules* rules, std::span<const FrameResult> frames) : rules_(rules) {
    for (const FrameResult& f : frames) {
      if (std::find(order_.begin(), order_.end(), f.context) == order_.end()) order_.push_back(f.context);
    }
  }
  [[nodiscard]] std::string operator()(const std::string& context) const {
    if (rules_ != nullptr) return nav::context_colour(*rules_, context);
    const auto it = std::find(order_.begin(), order_.end(), context);
    const auto k = static_cast<size_t>(it - order_.begin());
    return kPalette[k % std::size(kPalette)];
  }
  [[nodiscard]] const std::vector<std::string>& contexts() const { return order_; }

 private:
  const nav::SceneContextRules* rules_;
  std::vector<std::string> order_;
};

bool has_fallback(const FrameResult& f) {
  return std::any_of(f.tasks.begin(), f.tasks.end(), [](const TaskResult& t) { return !t.fallback.empty(); });
}

bool escalated(const TaskResult& t) { return !t.escalation_path.empty() || t.exit_layer > t.planned_exit; }

std::string fallbacks_of(const FrameResult& f) {
  std::string out;
  for (const TaskResult& t : f.tasks) {
    if (!t.fallback.empty()) out += fmt::format("{}{}: {}", out.empty() ? "" : "; ", t.task, t.fallback);
  }
  return out;
}

std::string header_section(const DriveReportInput& in) {
  std::string h = "<header>\n<h1>" + esc(in.title.empty() ? "navee drive" : in.title) + "</h1>\n";
  h += "<table class=\"kv\">\n";
  for (const auto& [what, path] : in.sources) h += kv_row(what, "<code>" + esc(path) + "</code>");
  h += kv_row("frames", fmt::format("{}", in.frames.size()));
  h += kv_row("decoder layers L", fmt::format("{}", in.n_layers));
  return h + "</table>\n</header>\n";
}

std::string summary_section(const DriveSummary& s) {
  std::string h = "<section id=\"summary\">\n<h2>Summary</h2>\n";
  h += "<p>Latency of processed frames (dropped ones never ran); saving and agreement against the full-depth "
       "pass on the same frames.</p>\n<table>\n<thead><tr>";
  for (const char* c : {"context", "frames", "dropped", "late", "p50 ms", "p95 ms", "max ms", "full-depth p50 ms",
                        "saving", "agreement", "exits used"})
    h += th(c);
  h += "</tr></thead>\n<tbody>\n";
  std::vector<const ContextSummary*> rows;
  for (const ContextSummary& c : s.contexts) rows.push_back(&c);
  rows.push_back(&s.overall);
  for (const ContextSummary* c : rows) {
    const bool ran = c->frames > 0;
    const auto ms = [&](double v, bool present) { return present ? fmt::format("{:.1f}", v) : std::string("-"); };
    std::string exits;
    for (const auto& [task, layer] : c->exits) exits += fmt::format("{}{}@{}", exits.empty() ? "" : " ", task, layer);
    h += c == &s.overall ? "<tr class=\"all\">" : "<tr>";
    h += td(c == &s.overall ? c->context : context_display_name(c->context)) + td_num(fmt::format("{}", c->frames)) +
         td_num(fmt::format("{}", c->dropped)) + td_num(fmt::format("{}", c->late)) + td_num(ms(c->p50_ms, ran)) +
         td_num(ms(c->p95_ms, ran)) + td_num(ms(c->max_ms, ran)) +
         td_num(ms(c->full_p50_ms.value_or(0), c->full_p50_ms.has_value())) +
         td_num(c->saving ? fmt::format("{:.1f}%", 100.0 * *c->saving) : "-") +
         td_num(c->agreement ? fmt::format("{:.1f}%", 100.0 * *c->agreement) : "-") + td(exits.empty() ? "-" : exits) +
         "</tr>\n";
  }
  h += "</tbody>\n</table>\n";
  if (s.overall.fallbacks.empty()) {
    h += "<p>No task took a fallback.</p>\n";
  } else {
    h += "<table>\n<thead><tr>" + th("fallback") + th("task runs") + th("by context") + "</tr></thead>\n<tbody>\n";
    for (const auto& [name, n] : s.overall.fallbacks) {
      std::string by_context;
      for (const ContextSummary& c : s.contexts) {
        if (const auto it = c.fallbacks.find(name); it != c.fallbacks.end())
          by_context +=
              fmt::format("{}{} {}", by_context.empty() ? "" : ", ", context_display_name(c.context), it->second);
      }
      h += "<tr>" + td(name) + td_num(fmt::format("{}", n)) + td(by_context) + "</tr>\n";
    }
    h += "</tbody>\n</table>\n";
  }
  return h + "</section>\n";
}

// Chart 1, drawn here (svg_line_chart has no bands): the context as coloured bands along the time axis, a
// tick per processed frame under them, fallbacks as red triangles over them, drops and late frames in a
// lane of their own.
std::string context_bands_svg(std::span<const FrameResult> frames, const ContextColours& colour) {
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (const FrameResult& f : frames) t0 = std::min(t0, f.t_s), t1 = std::max(t1, f.t_s);
  if (!(t0 <= t1)) t0 = 0, t1 = 1;
  if (t1 <= t0) t1 = t0 + 1;
  const double width = 1000, left = 70, right = 30, top = 40;
  const double pw = width - left - right;
  const auto px = [&](double t) { return left + (t - t0) / (t1 - t0) * pw; };
  const double fb_y = top, band_y = top + 18, band_h = 44, tick_y = band_y + band_h + 4, lane_y = tick_y + 22,
               axis_y = lane_y + 14;
  const std::vector<std::string>& contexts = colour.contexts();
  const double legend_y = axis_y + 46;
  const double height = legend_y + 20.0 * std::ceil(static_cast<double>(contexts.size() + 4) / 4.0) + 10;

  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} {1:.0f}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      width, height);
  svg += fmt::format("<text x=\"{}\" y=\"22\" font-size=\"15\" font-weight=\"bold\">scene context over time</text>\n", left);

  // Bands: runs of consecutive frames under one context, each reaching to the next run's first frame.
  svg += "<g id=\"bands\">\n";
  for (size_t i = 0; i < frames.size();) {
    size_t j = i;
    while (j < frames.size() && frames[j].context == frames[i].context) ++j;
    const double a = frames[i].t_s;
    const double b = j < frames.size() ? frames[j].t_s : t1;
    const double x = px(a);
    const double w = std::max(px(b) - x, 1.5);
    svg += fmt::format(
        "<rect data-context=\"{}\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\">"
        "<title>{} {:.2f}-{:.2f} s ({} frames)</title></rect>\n",
        esc(frames[i].context), x, band_y, w, band_h, esc(colour(frames[i].context)),
        esc(context_display_name(frames[i].context)), a, b, j - i);
    i = j;
  }
  svg += "</g>\n<g id=\"frame_ticks\" stroke=\"#444\" stroke-width=\"1\">\n";
  for (const FrameResult& f : frames) {
    if (f.dropped) continue;
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\"/>\n", px(f.t_s), tick_y, tick_y + 8);
  }
  svg += fmt::format("</g>\n<g id=\"fallbacks\" fill=\"{}\">\n", kFallbackRed);
  for (const FrameResult& f : frames) {
    if (!has_fallback(f)) continue;
    const double x = px(f.t_s);
    svg += fmt::format("<polygon points=\"{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}\"><title>t={:.3f} s: {}</title></polygon>\n",
                       x - 5, fb_y, x + 5, fb_y, x, fb_y + 10, f.t_s, esc(fallbacks_of(f)));
  }
  svg += "</g>\n<g id=\"drops\">\n";
  for (const FrameResult& f : frames) {
    const double x = px(f.t_s);
    if (f.dropped) {
      svg += fmt::format(
          "<path d=\"M{:.1f},{:.1f} l8,8 m0,-8 l-8,8\" stroke=\"#555\" stroke-width=\"1.5\"><title>t={:.3f} s: dropped{}{}</title></path>\n",
          x - 4, lane_y - 4, f.t_s, f.drop_reason.empty() ? "" : ": ", esc(f.drop_reason));
    } else if (f.late) {
      svg += fmt::format(
          "<polygon points=\"{0:.1f},{1:.1f} {2:.1f},{3:.1f} {0:.1f},{4:.1f} {5:.1f},{3:.1f}\" fill=\"{6}\"><title>t={7:.3f} s: late ({8:.1f} ms)</title></polygon>\n",
          x, lane_y - 5, x + 5, lane_y, lane_y + 5, x - 5, kLateOrange, f.t_s, f.latency.total_ms);
    }
  }
  svg += "</g>\n";

  // Time axis.
  const double step = nice_tick_step(t1 - t0, 10);
  svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#444\"/>\n", left, axis_y,
                     left + pw, axis_y);
  for (double v = std::ceil(t0 / step) * step; v <= t1 + step * 1e-9; v += step) {
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#444\"/>", px(v), axis_y,
                       axis_y + 5);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{:g}</text>\n", px(v), axis_y + 18,
                       std::round(v / step) * step);
  }
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">t (s)</text>\n", left + pw / 2, axis_y + 34);

  // Legend: contexts, then the marks.
  svg += "<g id=\"legend\">\n";
  size_t slot = 0;
  const auto at = [&](size_t k) { return std::pair{left + 230.0 * static_cast<double>(k % 4), legend_y + 20.0 * static_cast<double>(k / 4)}; };
  for (const std::string& c : contexts) {
    const auto [x, y] = at(slot++);
    svg += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"22\" height=\"12\" fill=\"{}\"/><text x=\"{:.1f}\" "
        "y=\"{:.1f}\">{}</text>\n",
        x, y - 10, esc(colour(c)), x + 28, y, esc(context_display_name(c)));
  }
  auto [x, y] = at(slot++);
  svg += fmt::format("<polygon points=\"{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}\" fill=\"{}\"/><text x=\"{:.1f}\" y=\"{:.1f}\">fallback</text>\n",
                     x + 6, y - 10, x + 16, y - 10, x + 11, y, kFallbackRed, x + 28, y);
  std::tie(x, y) = at(slot++);
  svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#444\"/><text x=\"{3:.1f}\" y=\"{2:.1f}\">frame processed</text>\n",
                     x + 11, y - 10, y, x + 28);
  std::tie(x, y) = at(slot++);
  svg += fmt::format("<path d=\"M{:.1f},{:.1f} l8,8 m0,-8 l-8,8\" stroke=\"#555\" stroke-width=\"1.5\"/><text x=\"{:.1f}\" y=\"{:.1f}\">dropped</text>\n",
                     x + 7, y - 9, x + 28, y);
  std::tie(x, y) = at(slot++);
  svg += fmt::format("<polygon points=\"{0:.1f},{1:.1f} {2:.1f},{3:.1f} {0:.1f},{4:.1f} {5:.1f},{3:.1f}\" fill=\"{6}\"/><text x=\"{7:.1f}\" y=\"{4:.1f}\">late</text>\n",
                     x + 11, y - 10, x + 16, y - 5, y, x + 6, kLateOrange, x + 28);
  svg += "</g>\n</svg>\n";
  return svg;
}

std::string contexts_section(const DriveReportInput& in, const ContextColours& colour) {
  std::string h = "<section id=\"contexts\">\n<h2>Scene context over time</h2>\n<figure>\n";
  h += context_bands_svg(in.frames, colour);
  h += "<figcaption>The context each frame ran under; red triangles: a task of the frame took a safety fallback "
       "(its tooltip says which); crosses: dropped frames; orange diamonds: late frames.</figcaption>\n</figure>\n";
  return h + "</section>\n";
}

// Chart 2, one small chart per task (tasks often share an exit, and one chart would hide all but one):
// the exit used, the exit planned, and full depth; escalations as red vertical lines.
std::string exits_section(const DriveReportInput& in) {
  std::vector<std::string> tasks;
  for (const FrameResult& f : in.frames)
    for (const TaskResult& t : f.tasks)
      if (std::find(tasks.begin(), tasks.end(), t.task) == tasks.end()) tasks.push_back(t.task);
  std::string h = "<section id=\"exits\">\n<h2>Exit layer over time</h2>\n";
  if (tasks.empty()) return h + "<p class=\"muted\">No task ran.</p>\n</section>\n";
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (const FrameResult& f : in.frames) t0 = std::min(t0, f.t_s), t1 = std::max(t1, f.t_s);
  for (const std::string& task : tasks) {
    ChartSeries used{"exit used", {}, {}, false, true, ""};
    ChartSeries planned{"planned", {}, {}, true, false, "#7f7f7f"};
    ChartSpec spec;
    spec.title = "exit layer: " + task;
    spec.x_label = "t (s)";
    spec.y_label = "exit layer";
    spec.width = 1000;
    spec.height = 240;
    spec.y_min = 0;
    int deepest = in.n_layers;
    for (const FrameResult& f : in.frames) {
      for (const TaskResult& t : f.tasks) {
        if (t.task != task) continue;
        used.x.push_back(f.t_s);
        used.y.push_back(t.exit_layer);
        planned.x.push_back(f.t_s);
        planned.y.push_back(t.planned_exit);
        deepest = std::max(deepest, t.exit_layer);
        if (escalated(t)) spec.x_markers.push_back(ChartMarker{f.t_s, "", kFallbackRed, false});
      }
    }
    used.markers = used.x.size() <= 400;
    spec.y_max = std::max(deepest, 1);
    std::vector<ChartSeries> series{used, planned};
    if (in.n_layers > 0) {
      series.push_back(ChartSeries{fmt::format("full depth (L = {})", in.n_layers), {t0, t1},
                                   {static_cast<double>(in.n_layers), static_cast<double>(in.n_layers)}, true, false,
                                   "#222222"});
    }
    h += "<figure>\n" + svg_line_chart(spec, series) + "</figure>\n";
  }
  h += "<p class=\"muted\">Red vertical lines: results escalated deeper than planned (low confidence).</p>\n";
  return h + "</section>\n";
}

// Chart 3: wall time per frame, and the full-depth pass on the same frame where it was measured.
std::string latency_section(const DriveReportInput& in) {
  ChartSeries total{"total", {}, {}, false, true, "#1f77b4"};
  ChartSeries full{"full depth", {}, {}, true, true, "#222222"};
  for (const FrameResult& f : in.frames) {
    if (f.dropped) continue;
    total.x.push_back(f.t_s);
    total.y.push_back(f.latency.total_ms);
    if (f.full_depth_total_ms) {
      full.x.push_back(f.t_s);
      full.y.push_back(*f.full_depth_total_ms);
    }
  }
  total.markers = total.x.size() <= 400;
  full.markers = full.x.size() <= 400;
  ChartSpec spec;
  spec.title = "latency over time";
  spec.x_label = "t (s)";
  spec.y_label = "frame latency (ms)";
  spec.width = 1000;
  spec.height = 360;
  std::vector<ChartSeries> series{total};
  if (!full.x.empty()) series.push_back(full);
  std::string h = "<section id=\"latency\">\n<h2>Latency over time</h2>\n";
  if (total.x.empty()) return h + "<p class=\"muted\">No frame was processed.</p>\n</section>\n";
  return h + "<figure>\n" + svg_line_chart(spec, series) + "</figure>\n</section>\n";
}

// Chart 4: nav's map picture with a dot where each frame was taken.
std::string map_section(const DriveReportInput& in, const ContextColours& colour) {
  std::string h = "<section id=\"map\">\n<h2>Map</h2>\n";
  if (in.map == nullptr || in.lookahead == nullptr || in.replay == nullptr || in.rules == nullptr) {
    return h + "<p class=\"muted\">No map was given: the drive ran without a route.</p>\n</section>\n";
  }
  nav::MapSvgOptions options;
  options.title = in.title;
  for (const FrameResult& f : in.frames) {
    if (!f.x || !f.y) continue;
    std::string title = fmt::format("t={:.3f} s, {}", f.t_s, context_display_name(f.context));
    if (f.dropped) title += ", dropped";
    if (has_fallback(f)) title += ", " + fallbacks_of(f);
    options.markers.push_back(nav::MapSvgMarker{*f.x, *f.y, colour(f.context), has_fallback(f), title});
  }
  h += "<figure>\n" + nav::render_map_svg(*in.map, *in.lookahead, *in.replay, *in.rules, options);
  h += "<figcaption>Dots: where each frame was taken (the newest pose), in its context's colour; outlined red: a "
       "task of the frame took a fallback.</figcaption>\n</figure>\n";
  return h + "</section>\n";
}

std::string frames_section(std::span<const FrameResult> frames) {
  std::string h = "<section id=\"frames\">\n<h2>Frames</h2>\n<table>\n<thead><tr>";
  for (const char* c : {"t (s)", "context", "tasks (task@exit label (p))", "fallbacks", "total ms", "state"}) h += th(c);
  h += "</tr></thead>\n<tbody>\n";
  for (size_t i = 0; i < std::min(frames.size(), kMaxTableRows); ++i) {
    const FrameResult& f = frames[i];
    std::string tasks;
    for (const TaskResult& t : f.tasks) {
      tasks += fmt::format("{}{}@{} {} ({:.2f})", tasks.empty() ? "" : "; ", t.task, t.exit_layer,
                           t.label.empty() ? "?" : t.label, t.confidence);
    }
    std::string state = f.dropped ? "dropped" + (f.drop_reason.empty() ? "" : ": " + f.drop_reason) : "";
    if (f.late) state += state.empty() ? "late" : ", late";
    h += f.dropped ? "<tr class=\"dropped\">" : has_fallback(f) ? "<tr class=\"fallback\">" : "<tr>";
    h += td_num(fmt::format("{:.3f}", f.t_s)) + td(context_display_name(f.context)) + td(tasks) + "<td class=\"fb\">" +
         esc(fallbacks_of(f)) + "</td>" + td_num(f.dropped ? "-" : fmt::format("{:.1f}", f.latency.total_ms)) +
         td(state) + "</tr>\n";
  }
  h += "</tbody>\n</table>\n";
  if (frames.size() > kMaxTableRows) {
    h += fmt::format("<p class=\"muted\">The first {} of {} frames; frames.jsonl has them all.</p>\n", kMaxTableRows,
                     frames.size());
  }
  return h + "</section>\n";
}

}  // namespace

std::string drive_report_html(const DriveReportInput& in) {
  const DriveSummary summary = summarize_drive(in.frames, in.n_layers);
  const ContextColours colour(in.rules, in.frames);
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<title>" + esc(in.title.empty() ? "navee drive" : in.title) + "</title>\n<style>" +
       html::report_style(1100, kTableStyle) + "</style>\n</head>\n<body>\n";
  h += header_section(in);
  h += summary_section(summary);
  h += contexts_section(in, colour);
  h += exits_section(in);
  h += latency_section(in);
  h += map_section(in, colour);
  h += frames_section(in.frames);
  h += "</body>\n</html>\n";
  return h;
}

}  // namespace navee::runtime
