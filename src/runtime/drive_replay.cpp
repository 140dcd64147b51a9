#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/runtime/drive.hpp>
#include <navee/runtime/frame_queue.hpp>

#include <algorithm>
#include <chrono>
#include <thread>

namespace navee::runtime {

namespace {

using Clock = std::chrono::steady_clock;

FrameResult dropped_frame(const CameraFrame& f, const std::string& context, const std::string& reason) {
  FrameResult r;
  r.t_s = f.t_s;
  r.index = f.index;
  r.image = f.image;
  r.camera = f.camera;
  r.context = context;
  r.dropped = true;
  r.drop_reason = reason;
  return r;
}

void feed(NavEeRuntime& rt, const nav::TrajectoryPoint& p) { rt.on_pose(p.t_s, p.x, p.y, p.yaw, p.speed_mps); }

void mark_late(FrameResult& r, double deadline_ms) {
  if (deadline_ms > 0 && r.queue_wait_ms + r.latency.total_ms > deadline_ms) r.late = true;
}

std::vector<FrameResult> reproducible(NavEeRuntime& rt, const DriveInput& in, const DriveOptions& o, double deadline_ms) {
  std::vector<FrameResult> out;
  size_t next_pose = 0;
  for (const CameraFrame& f : in.frames) {
    while (next_pose < in.poses.size() && in.poses[next_pose].t_s <= f.t_s) feed(rt, in.poses[next_pose++]);
    rt.prepare();  // the idle time before the frame, as a live node has it between camera frames
    out.push_back(rt.process(f));
    mark_late(out.back(), deadline_ms);
    if (o.progress != nullptr) o.progress->advance();
  }
  return out;
}

struct Arrival {
  CameraFrame frame;
  Clock::time_point at;
};

std::vector<FrameResult> realtime(NavEeRuntime& rt, const DriveInput& in, const DriveOptions& o, double deadline_ms,
                                  size_t& max_queue) {
  LatestFrameQueue<Arrival> queue(static_cast<size_t>(rt.planner().config().queue_capacity));
  std::vector<FrameResult> out;
  std::mutex out_mutex;
  const auto record = [&](FrameResult r) {
    std::lock_guard lock(out_mutex);
    out.push_back(std::move(r));
  };
  double t0 = in.frames.empty() ? 0.0 : in.frames.front().t_s;
  if (!in.poses.empty()) t0 = std::min(t0, in.poses.front().t_s);
  const Clock::time_point wall0 = Clock::now();
  const auto wall = [&](double t) {
    return wall0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t - t0));
  };
  std::exception_ptr feeder_error;
  std::thread feeder([&] {
    try {
      size_t next_pose = 0;
      for (const CameraFrame& f : in.frames) {
        while (next_pose < in.poses.size() && in.poses[next_pose].t_s <= f.t_s) {
          std::this_thread::sleep_until(wall(in.poses[next_pose].t_s));
          feed(rt, in.poses[next_pose++]);
        }
        std::this_thread::sleep_until(wall(f.t_s));
        if (auto displaced = queue.push(Arrival{f, Clock::now()}))
          record(dropped_frame(displaced->frame, rt.navigation().snapshot().context,
                               "displaced from the input queue by a newer frame"));
      }
    } catch (...) {
      feeder_error = std::current_exception();
    }
    queue.close();
  });
  try {
    for (;;) {
      if (queue.size() == 0) rt.prepare();  // idle: nothing waiting
      auto a = queue.pop();
      if (!a) break;
      const double waited = std::chrono::duration<double, std::milli>(Clock::now() - a->at).count();
      if (deadline_ms > 0 && waited > deadline_ms && rt.planner().config().drop_if_started_late) {
        record(dropped_frame(a->frame, rt.navigation().snapshot().context,
                             fmt::format("waited {:.1f} ms, past its {:.1f} ms deadline, before it could start", waited,
                                         deadline_ms)));
        continue;
      }
      FrameResult r = rt.process(a->frame);
      r.queue_wait_ms = waited;
      mark_late(r, deadline_ms);
      record(std::move(r));
      if (o.progress != nullptr) o.progress->advance();
    }
  } catch (...) {
    queue.close();
    feeder.join();
    throw;
  }
  feeder.join();
  if (feeder_error) std::rethrow_exception(feeder_error);
  max_queue = queue.max_size_seen();
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  return out;
}

}  // namespace

DriveOutput replay_drive(NavEeRuntime& rt, const DriveInput& in, const DriveOptions& o) {
  if (in.route.empty()) fail("drive: the route has no lanelets");
  const double deadline_ms = o.deadline_ms > 0 ? o.deadline_ms : rt.planner().config().deadline_ms;
  // The route is known when the drive starts (the planner published it before the car moved).
  double t_route = in.frames.empty() ? 0.0 : in.frames.front().t_s;
  if (!in.poses.empty()) t_route = in.frames.empty() ? in.poses.front().t_s : std::min(t_route, in.poses.front().t_s);
  rt.on_route(in.route, t_route);
  DriveOutput out;
  out.frames = o.realtime ? realtime(rt, in, o, deadline_ms, out.max_queue) : reproducible(rt, in, o, deadline_ms);
  out.timeline = rt.navigation().timeline();
  if (o.full_depth_baseline) measure_full_depth(rt, in, out.frames, o.baseline_progress);
  return out;
}

void measure_full_depth(NavEeRuntime& rt, const DriveInput& in, std::vector<FrameResult>& frames, Progress* progress) {
  std::vector<const CameraFrame*> by_index(in.frames.size());
  for (const CameraFrame& f : in.frames)
    if (f.index >= 0 && static_cast<size_t>(f.index) < by_index.size()) by_index[static_cast<size_t>(f.index)] = &f;
  for (FrameResult& r : frames) {
    if (r.dropped || r.index < 0 || static_cast<size_t>(r.index) >= by_index.size() || !by_index[static_cast<size_t>(r.index)])
      continue;
    const FrameResult full = rt.process_full_depth(*by_index[static_cast<size_t>(r.index)], r);
    r.full_depth_total_ms = full.latency.total_ms;
    std::map<std::string, int> seen;
    for (const TaskResult& t : full.tasks) {
      const int k = seen[t.task]++;
      r.full_depth_labels[k == 0 ? t.task : fmt::format("{}#{}", t.task, k)] = t.label;
    }
    if (progress != nullptr) progress->advance();
  }
}

}  // namespace navee::runtime
