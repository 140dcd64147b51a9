#pragma once
// What `navee drive` shows after a drive: a terminal summary per scene context (frames, p50/p95/max
// latency, the saving against full depth measured on the same frames, fallbacks, drops, lateness) and
// DIR/report.html (context bands, exit layer and latency over time, the map with the route and where each
// frame was taken, fallbacks marked). Self-contained HTML with inline SVG, no scripts.

#include <navee/nav/lookahead.hpp>
#include <navee/nav/map.hpp>
#include <navee/nav/scene_context.hpp>
#include <navee/nav/trajectory.hpp>
#include <navee/runtime/frame_result.hpp>

#include <map>
#include <span>
#include <string>
#include <vector>

namespace navee::runtime {

struct ContextSummary {
  std::string context;
  int64_t frames = 0;        // processed (not dropped)
  int64_t dropped = 0;
  int64_t late = 0;
  double p50_ms = 0, p95_ms = 0, max_ms = 0;       // total frame latency, processed frames
  std::optional<double> full_p50_ms, full_p95_ms, full_max_ms;  // the full-depth baseline on the same frames
  std::optional<double> saving;  // 1 - sum(total) / sum(full-depth total), on frames that have both
  std::map<std::string, int64_t> fallbacks;  // fallback name -> task runs that took it
  std::map<std::string, int> exits;          // task -> exit layer used most often here
  // Share of task answers equal to the full-depth answer, over the answers that have one. A frame's
  // results are matched to FrameResult::full_depth_labels by key: the task id for the first result of a
  // task in the frame, "task#1", "task#2", ... for its later ones (one per ROI, in the order of `tasks`).
  std::optional<double> agreement;
  // Against ground truth (FrameResult::truth_labels), over the answers that have one: the early answers'
  // accuracy, and the full-depth answers' on the same keys (when the baseline ran): accuracy kept.
  int64_t truth_answers = 0;
  std::optional<double> accuracy, full_depth_accuracy;
};

struct DriveSummary {
  std::vector<ContextSummary> contexts;  // in order of first appearance
  ContextSummary overall;                // context "all"
  int n_layers = 0;
};

// Percentiles by nearest rank on the sorted values (p in [0, 100]); 0 for no values.
double percentile(std::vector<double> values, double p);

// A frame's context as tables and the report show it: "(none)" for frames outside every context.
std::string context_display_name(const std::string& context);

// Contexts in order of first appearance, then "all". Dropped frames count in `dropped` (and `late`) only:
// they have no latency and no answers. `exits` breaks ties towards the shallower exit.
DriveSummary summarize_drive(std::span<const FrameResult> frames, int n_layers);
// A fixed-width table, one row per context and one for all frames, then the fallbacks.
std::string drive_summary_text(const DriveSummary& s);

struct DriveReportInput {
  std::span<const FrameResult> frames;
  const nav::LaneletMap* map = nullptr;
  const nav::RouteLookahead* lookahead = nullptr;
  const nav::ReplayResult* replay = nullptr;  // the trajectory through the lookahead (the map picture)
  const nav::SceneContextRules* rules = nullptr;
  int n_layers = 0;
  std::string title;
  std::vector<std::pair<std::string, std::string>> sources;  // ("map", path), ("model", path), ...
};

std::string drive_report_html(const DriveReportInput& in);

}  // namespace navee::runtime
