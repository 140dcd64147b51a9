#pragma once
// Replaying a recorded drive through the runtime: the route, the trajectory's poses and the camera frames
// merged in time order.
//
// Reproducible mode (default): before each frame, every pose up to its time is fed; every frame is
// processed; the output depends only on the inputs (not on the thread count or the machine's speed).
// Realtime mode: a feeder thread releases poses and frames at their timestamps on the wall clock (t0 =
// the first input), frames go through the bounded queue (frame_queue.hpp: the newest frame wins) and
// the runtime takes them as fast as it can; displaced frames are recorded as dropped, frames past their
// deadline as late (or dropped, per the fallbacks' start_late). Afterwards an optional full-depth pass
// runs every processed frame's tasks at L on the same frames: the saving the summary reports.

#include <navee/nav/trajectory.hpp>
#include <navee/runtime/frame_result.hpp>
#include <navee/runtime/runtime.hpp>

#include <vector>

namespace navee {
class Progress;
}

namespace navee::runtime {

struct DriveInput {
  std::vector<nav::Id> route;
  std::vector<nav::TrajectoryPoint> poses;
  std::vector<CameraFrame> frames;
};

struct DriveOptions {
  bool realtime = false;
  double deadline_ms = 0;      // 0: the fallbacks' deadline.deadline_ms
  bool full_depth_baseline = true;
  Progress* progress = nullptr;          // advanced per frame
  Progress* baseline_progress = nullptr; // advanced per baseline frame
};

struct DriveOutput {
  std::vector<FrameResult> frames;  // every input frame, in time order (dropped ones included)
  size_t max_queue = 0;             // the largest the input queue ever was (realtime)
  std::vector<nav::ContextChange> timeline;
};

DriveOutput replay_drive(NavEeRuntime& runtime, const DriveInput& input, const DriveOptions& options);

// The baseline pass alone: every processed frame of `frames` again, same tasks and ROIs, at full depth;
// fills full_depth_total_ms and full_depth_labels (task, then task#1, task#2 for a task's later ROIs).
void measure_full_depth(NavEeRuntime& runtime, const DriveInput& input, std::vector<FrameResult>& frames,
                        Progress* progress = nullptr);

}  // namespace navee::runtime
