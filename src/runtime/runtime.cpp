#include <navee/core/error.hpp>
#include <navee/core/stopwatch.hpp>
#include <navee/io/image_decode.hpp>
#include <navee/runtime/frame_image.hpp>
#include <navee/runtime/runtime.hpp>

#include <fmt/format.h>

#include <chrono>

namespace navee::runtime {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

NavEeRuntime::NavEeRuntime(std::unique_ptr<MultiTaskRunner> runner, ExitPlanner planner, NavigationTracker& navigation,
                           const RuntimeOptions& options)
    : runner_(std::move(runner)),
      planner_(std::move(planner)),
      navigation_(&navigation),
      options_(options),
      prefetcher_(runner_->model_ptr()) {
  if (runner_->model().n_layer() != planner_.n_layers())
    fail("the exit planner is for {} blocks, the model has {}", planner_.n_layers(), runner_->model().n_layer());
}

void NavEeRuntime::on_route(std::vector<nav::Id> lanelets, double t_s) { navigation_->set_route(std::move(lanelets), t_s); }

NavigationSnapshot NavEeRuntime::on_pose(double t_s, double x, double y, double yaw, std::optional<double> speed_mps) {
  const NavigationSnapshot s = navigation_->on_pose(t_s, x, y, yaw, speed_mps);
  preswitch(s);
  return s;
}

void NavEeRuntime::preswitch(const NavigationSnapshot& s) {
  if (!options_.preswitch) return;
  // The current context's blocks (at start-up nothing has run yet), the announced next one's, and the
  // default context's: the lookahead announces only triggered contexts, and the default (open road) is
  // where every one of them ends.
  int depth = planner_.plan_fresh(s.context).deepest_exit();
  if (s.next_context) depth = std::max(depth, planner_.plan_fresh(*s.next_context).deepest_exit());
  depth = std::max(depth, planner_.plan_fresh(navigation_->default_context()).deepest_exit());
  scheduled_since_frame_ += prefetcher_.request(depth);
  int seen = announced_depth_.load();
  while (depth > seen && !announced_depth_.compare_exchange_weak(seen, depth)) {
  }
}

double NavEeRuntime::prepare() {
  const int depth = announced_depth_.load();
  return depth > 0 ? runner_->prepare_system_text(depth) : 0.0;
}

std::vector<TaskRequest> NavEeRuntime::requests_for(const ExitPlan& plan, const CameraFrame& frame,
                                                    std::vector<TaskResult>& skipped) const {
  std::vector<TaskRequest> out;
  const int L = planner_.n_layers();
  for (const PlannedTask& p : plan.tasks) {
    const TaskDefinition& t = runner_->task(p.task);
    if (t.crop.mode != CropPolicy::Mode::Box) {
      out.push_back({p.task, p.exit_layer, std::nullopt, p.fallback, p.reason});
      continue;
    }
    bool any = false;
    for (const TaskRoi& roi : frame.rois) {
      if (roi.task != p.task) continue;
      out.push_back({p.task, p.exit_layer, roi.box, p.fallback, p.reason});
      any = true;
    }
    if (any) continue;
    TaskRequest r{p.task, L, std::nullopt, p.fallback, p.reason};
    const char* why = "the task crops to a detector's box and the frame has no ROI for it";
    if (planner_.config().no_roi_skip) {
      TaskResult s;
      s.task = p.task;
      s.planned_exit = p.exit_layer;
      s.fallback = p.fallback;
      s.fallback_reason = p.reason;
      fallback::append(s.fallback, s.fallback_reason, fallback::kNoRoi, fmt::format("{}: skipped", why));
      skipped.push_back(std::move(s));
      continue;
    }
    fallback::append(r.fallback, r.fallback_reason, fallback::kNoRoi,
                     fmt::format("{}: whole frame at full depth ({})", why, L));
    out.push_back(std::move(r));
  }
  return out;
}

FrameResult NavEeRuntime::run(const CameraFrame& frame, const ExitPlan& plan, const NavigationSnapshot* nav) {
  const auto t0 = Clock::now();
  FrameResult r;
  r.t_s = frame.t_s;
  r.index = frame.index;
  r.image = frame.image;
  r.camera = frame.camera;
  r.context = plan.context;
  if (nav != nullptr) {
    r.next_context = nav->next_context;
    r.next_distance_m = nav->next_distance_m;
    if (nav->pose_t_s) r.pose_age_s = std::max(0.0, frame.t_s - *nav->pose_t_s);
    r.arc_position_m = nav->arc_position_m;
    r.x = nav->x;
    r.y = nav->y;
  }
  const auto td = Clock::now();
  ImageRGB8 image;
  try {
    image = decode_frame_image(frame);
  } catch (const Error& e) {
    // One unreadable camera frame must not stop the node: it is recorded as dropped, with the reason.
    r.dropped = true;
    r.drop_reason = fmt::format("the image could not be read: {}", e.what());
    r.latency.total_ms = ms_since(t0);
    return r;
  }
  r.latency.decode_ms = ms_since(td);
  std::vector<TaskResult> skipped;
  const std::vector<TaskRequest> requests = requests_for(plan, frame, skipped);
  MultiTaskOutput out = runner_->run(image, requests);
  r.tasks = std::move(out.tasks);
  r.tasks.insert(r.tasks.end(), skipped.begin(), skipped.end());
  r.latency.preprocess_ms = out.preprocess_ms;
  r.latency.vision_ms = out.vision_ms;
  r.latency.prefill_ms = out.prefill_ms;
  r.latency.tasks_ms = out.tasks_ms;
  r.deepest_exit = out.deepest_exit;
  prefetcher_.note_used(runner_->touched_depth());
  r.latency.total_ms = ms_since(t0);
  return r;
}

FrameResult NavEeRuntime::process(const CameraFrame& frame) {
  const NavigationSnapshot nav = navigation_->snapshot();
  const ExitPlan plan = planner_.plan(nav.context, navigation_->freshness(frame.t_s));
  FrameResult r = run(frame, plan, &nav);
  r.prefetched_for_next = scheduled_since_frame_.exchange(0) > 0;
  return r;
}

FrameResult NavEeRuntime::process_with_plan(const CameraFrame& frame, const ExitPlan& plan) { return run(frame, plan, nullptr); }

FrameResult NavEeRuntime::process_full_depth(const CameraFrame& frame, const FrameResult& like) {
  ExitPlan plan;
  plan.context = like.context;
  for (const TaskResult& t : like.tasks) {
    bool seen = false;
    for (const auto& p : plan.tasks) seen = seen || p.task == t.task;
    if (!seen) plan.tasks.push_back({t.task, planner_.n_layers(), "", ""});
  }
  return run(frame, plan, nullptr);
}

}  // namespace navee::runtime
