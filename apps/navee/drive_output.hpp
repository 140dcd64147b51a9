#pragma once
// What a drive leaves behind, for `navee drive` (a log) and `navee autoware` (a live run, at shutdown):
// DIR/frames.jsonl, the context switches with their exits, the per-context summary against full depth,
// and DIR/report.html.

#include <navee/nav/lookahead.hpp>
#include <navee/nav/map.hpp>
#include <navee/nav/scene_context.hpp>
#include <navee/nav/trajectory.hpp>
#include <navee/runtime/frame_result.hpp>
#include <navee/runtime/runtime.hpp>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace navee::cli {

struct DriveOutputInput {
  std::filesystem::path dir;
  std::vector<runtime::FrameResult> frames;
  const nav::LaneletMap* map = nullptr;
  std::vector<nav::Id> route;                  // empty: no route was known (the report then has no map track)
  std::vector<nav::TrajectoryPoint> poses;
  const nav::SceneContextRules* rules = nullptr;
  std::string title;
  std::vector<std::pair<std::string, std::string>> sources;
  bool realtime = false;
  size_t max_queue = 0;
};

// "task@exit[fallback] ..." of one frame, as the switch lines print it.
std::string plan_text(const runtime::FrameResult& r);

void write_drive_outputs(runtime::NavEeRuntime& rt, const DriveOutputInput& in);

}  // namespace navee::cli
