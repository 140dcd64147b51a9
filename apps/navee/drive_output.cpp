#include "drive_output.hpp"

#include <navee/core/atomic_file.hpp>
#include <navee/core/error.hpp>
#include <navee/nav/trajectory.hpp>
#include <navee/runtime/drive_io.hpp>
#include <navee/runtime/drive_report.hpp>

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <optional>

namespace navee::cli {

std::string plan_text(const runtime::FrameResult& r) {
  std::string s;
  for (const auto& t : r.tasks) {
    s += t.exit_layer > 0 ? fmt::format("{}{}@{}", s.empty() ? "" : " ", t.task, t.exit_layer)
                          : fmt::format("{}{}(skipped)", s.empty() ? "" : " ", t.task);
    if (!t.fallback.empty()) s += fmt::format("[{}]", t.fallback);
  }
  return s.empty() ? "(no tasks)" : s;
}

void write_drive_outputs(runtime::NavEeRuntime& rt, const DriveOutputInput& in) {
  std::error_code ec;
  std::filesystem::create_directories(in.dir, ec);
  if (ec) fail("{}: cannot create output directory: {}", in.dir.string(), ec.message());
  std::string lines;
  for (const auto& r : in.frames) lines += runtime::frame_result_json(r) + "\n";
  write_text_file_atomically(in.dir / "frames.jsonl", lines);

  // The switches as the runtime saw them: the first frame under each new context, with its exits.
  std::printf("context switches (frame time -> context: task@exit[fallback] ...):\n");
  std::string last;
  for (const auto& r : in.frames) {
    if (r.dropped || r.context == last) continue;
    last = r.context;
    std::printf("  t = %6.2f s  %-20s %s\n", r.t_s, r.context.c_str(), plan_text(r).c_str());
  }
  const runtime::DriveSummary summary = runtime::summarize_drive(in.frames, rt.n_layers());
  std::printf("\n%s", runtime::drive_summary_text(summary).c_str());
  if (in.realtime) std::printf("input queue: capacity %d, largest %zu\n", rt.planner().config().queue_capacity, in.max_queue);
  const auto paged = rt.prefetcher().paged_blocks();
  if (!paged.empty()) {
    std::string list;
    for (int b : paged) list += fmt::format("{}{}", list.empty() ? "" : ",", b);
    std::printf("pre-switching paged in blocks %s ahead of the contexts that needed them\n", list.c_str());
  }

  runtime::DriveReportInput ri;
  ri.frames = in.frames;
  ri.map = in.map;
  std::unique_ptr<nav::RouteLookahead> lookahead;
  std::optional<nav::ReplayResult> replay;
  if (!in.route.empty()) {
    lookahead = std::make_unique<nav::RouteLookahead>(*in.map, in.route);
    replay = nav::replay_trajectory(*lookahead, in.poses, *in.rules);
    ri.lookahead = lookahead.get();
    ri.replay = &*replay;
  }
  ri.rules = in.rules;
  ri.n_layers = rt.n_layers();
  ri.title = in.title;
  ri.sources = in.sources;
  write_text_file_atomically(in.dir / "report.html", runtime::drive_report_html(ri));
  std::printf("\nframes: %s   report: %s\n", (in.dir / "frames.jsonl").string().c_str(), (in.dir / "report.html").string().c_str());
}

}  // namespace navee::cli
