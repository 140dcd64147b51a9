#pragma once
// The online Nav-EE runtime (the paper's second stage): poses and the route drive the scene context;
// the context selects the tasks and their exit layers (exit table + fallbacks); each camera frame runs
// them with shared vision and prefix (multi_task.hpp); the next context's deeper blocks are paged in
// before arrival (block_prefetch.hpp). The same object serves `navee drive` on a log and a live node:
// inputs come in through on_route / on_pose / process, from any thread for the first two.

#include <navee/core/image.hpp>
#include <navee/runtime/block_prefetch.hpp>
#include <navee/runtime/exit_plan.hpp>
#include <navee/runtime/frame_result.hpp>
#include <navee/runtime/multi_task.hpp>
#include <navee/runtime/navigation.hpp>

#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

namespace navee::runtime {

struct RuntimeOptions {
  bool preswitch = true;  // page in the announced next context's blocks ahead of time
};

class NavEeRuntime {
 public:
  // The runner's tasks must define every task the planner can name (checked by the planner's caller).
  NavEeRuntime(std::unique_ptr<MultiTaskRunner> runner, ExitPlanner planner, NavigationTracker& navigation,
               const RuntimeOptions& options = {});

  void on_route(std::vector<nav::Id> lanelets, double t_s);
  NavigationSnapshot on_pose(double t_s, double x, double y, double yaw, std::optional<double> speed_mps = std::nullopt);

  // Between frames (call it when idle, from the thread that calls process): the pre-switch work that needs
  // the session — the kept system text deepened to the deepest exit announced so far. Returns the ms spent.
  double prepare();
  // Decodes the frame's image, plans from the navigation state at the frame's time, runs the tasks. A
  // frame whose image cannot be read comes back dropped, with the decoder's message as drop_reason.
  FrameResult process(const CameraFrame& frame);
  // The same frame with a given plan (no navigation): the full-depth baseline and tests use it.
  FrameResult process_with_plan(const CameraFrame& frame, const ExitPlan& plan);
  // The frame's tasks as a previous result ran them (same tasks, same ROIs), all at full depth.
  FrameResult process_full_depth(const CameraFrame& frame, const FrameResult& like);

  // The task requests a plan turns into on a frame: box tasks once per ROI the frame carries for them
  // (none: the whole frame at full depth, or skipped, by the no_roi fallback), frame tasks once.
  std::vector<TaskRequest> requests_for(const ExitPlan& plan, const CameraFrame& frame,
                                        std::vector<TaskResult>& skipped) const;

  const ExitPlanner& planner() const { return planner_; }
  MultiTaskRunner& runner() { return *runner_; }
  BlockPrefetcher& prefetcher() { return prefetcher_; }
  NavigationTracker& navigation() { return *navigation_; }
  // A new map (Autoware's "map (re)loaded"): navigation continues on a tracker over it. Call from the
  // thread that calls process, between frames; the tracker must outlive the runtime or the next call.
  void set_navigation(NavigationTracker& navigation) { navigation_ = &navigation; }
  int n_layers() const { return planner_.n_layers(); }

 private:
  void preswitch(const NavigationSnapshot& s);
  FrameResult run(const CameraFrame& frame, const ExitPlan& plan, const NavigationSnapshot* nav);

  std::unique_ptr<MultiTaskRunner> runner_;
  ExitPlanner planner_;
  NavigationTracker* navigation_;
  RuntimeOptions options_;
  BlockPrefetcher prefetcher_;
  std::atomic<int> scheduled_since_frame_{0};
  std::atomic<int> announced_depth_{0};  // the deepest exit pre-switching has asked for
};

}  // namespace navee::runtime
