// `navee drive`: a recorded drive through the online runtime, from files (map, route, trajectory, camera
// frames) or from a rosbag2 recording of Autoware (--bag: route, kinematic state and camera topics,
// decoded by the same code as the live node). Writes DIR/frames.jsonl (one result per frame, time order)
// and DIR/report.html, prints the context switches with the exit layers used as they happen, and a
// summary per context against full depth.

#include "commands.hpp"
#include "drive_output.hpp"
#include "nav_commands.hpp"
#include "runtime_setup.hpp"

#include <navee/autoware/bag_drive.hpp>
#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/nav/route_io.hpp>
#include <navee/nav/trajectory.hpp>
#include <navee/runtime/drive.hpp>
#include <navee/runtime/drive_io.hpp>

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace navee::cli {
namespace {

struct DriveArgs {
  MapOptions map;
  RuntimeArgs runtime;
  std::string route, trajectory, frames, truth, out;
  std::string bag, camera_topic, autoware_msgs = "1.12.0";
  bool compressed = false;
  bool realtime = false, no_baseline = false;
  double deadline_ms = 0;
};

// The drive's inputs from the files, or from the bag.
runtime::DriveInput load_input(const DriveArgs& a, const nav::LaneletMap& map, std::string& what) {
  if (!a.bag.empty()) {
    if (!a.route.empty() || !a.trajectory.empty() || !a.frames.empty())
      fail("--bag replaces --route, --trajectory and --frames (the bag holds all three)");
    autoware::BagDriveOptions o;
    if (!a.camera_topic.empty()) o.topics.camera = a.camera_topic;
    o.topics.compressed = a.compressed;
    o.messages.autoware = ros::AutowareMsgsVersion::parse(a.autoware_msgs);
    autoware::BagDrive d = autoware::load_bag_drive(a.bag, map, o);
    for (const auto& n : d.notes) std::fprintf(stderr, "navee drive: %s: %s\n", a.bag.c_str(), n.c_str());
    what = fmt::format("bag {} ({}, autoware_msgs {})", a.bag, o.topics.camera_topic(), o.messages.autoware.str());
    return std::move(d.input);
  }
  if (a.route.empty() || a.trajectory.empty() || a.frames.empty())
    fail("give --route, --trajectory and --frames, or --bag");
  runtime::DriveInput input;
  input.poses = nav::load_trajectory_csv(a.trajectory);
  input.frames = runtime::load_frames_csv(a.frames);
  // Every image must be there before hours of replay start (an unreadable one is dropped, not fatal).
  for (const auto& f : input.frames)
    if (!std::filesystem::is_regular_file(f.image))
      fail("{}: frame {} (t={} s): image {} not found", a.frames, f.index, f.t_s, f.image.string());
  input.route = nav::load_route_json(a.route).lanelets;
  what = fmt::format("{}", std::filesystem::path(a.frames).filename().string());
  return input;
}

void run_drive(const DriveArgs& a) {
  if (a.deadline_ms < 0) fail("--deadline-ms {} must be >= 0", a.deadline_ms);
  const nav::LaneletMap map = load_map(a.map);
  std::string what;
  const runtime::DriveInput input = load_input(a, map, what);
  RuntimeSetup s = build_runtime(a.runtime, map, "drive");
  runtime::NavEeRuntime& rt = *s.runtime;

  std::fprintf(stderr, "navee drive: %zu frames, %zu poses, route of %zu lanelets; model %s (%d blocks)%s\n",
               input.frames.size(), input.poses.size(), input.route.size(), a.runtime.model.c_str(),
               s.model->n_layer(), a.realtime ? "; realtime" : "");
  runtime::DriveOptions o;
  o.realtime = a.realtime;
  o.deadline_ms = a.deadline_ms;
  o.full_depth_baseline = false;  // measured below, with its own progress line
  runtime::DriveOutput out;
  {
    Progress progress("drive", static_cast<int64_t>(input.frames.size()), "frames");
    o.progress = &progress;
    out = runtime::replay_drive(rt, input, o);
  }
  if (!a.no_baseline) {
    Progress progress("full-depth baseline", static_cast<int64_t>(input.frames.size()), "frames");
    runtime::measure_full_depth(rt, input, out.frames, &progress);
  }
  if (!a.truth.empty()) {
    const auto truth = runtime::load_drive_truth(a.truth, input.frames);
    for (auto& f : out.frames)
      if (const auto it = truth.find(f.index); it != truth.end()) f.truth_labels = it->second;
    std::fprintf(stderr, "navee drive: ground truth for %zu of %zu frames from %s\n", truth.size(), out.frames.size(),
                 a.truth.c_str());
  }

  DriveOutputInput d;
  d.dir = a.out;
  d.frames = std::move(out.frames);
  d.map = &map;
  d.route = input.route;
  d.poses = input.poses;
  d.rules = &s.rules;
  d.title = "navee drive - " + what;
  d.sources = {{"map", a.map.map}, {"exit table", a.runtime.exit_table}, {"model", a.runtime.model},
               {"mmproj", a.runtime.mmproj}, {"fallbacks", s.fallbacks.source}, {"rules", s.rules.source}};
  if (!a.bag.empty()) {
    d.sources.insert(d.sources.begin() + 1, {"bag", a.bag});
  } else {
    d.sources.insert(d.sources.begin() + 1, {{"route", a.route}, {"trajectory", a.trajectory}, {"frames", a.frames}});
  }
  d.realtime = a.realtime;
  d.max_queue = out.max_queue;
  write_drive_outputs(rt, d);
}

}  // namespace

void register_drive(CLI::App& app) {
  auto a = std::make_shared<DriveArgs>();
  CLI::App* cmd = app.add_subcommand("drive", "replay a drive through the online Nav-EE runtime (context -> tasks -> exits)");
  add_map_options(*cmd, a->map);
  cmd->add_option("--route", a->route, "route JSON (navee nav route)")->check(CLI::ExistingFile);
  cmd->add_option("--trajectory", a->trajectory, "poses CSV t,x,y,yaw[,speed] (the format nav replay reads)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--frames", a->frames, "camera frames CSV t,image[,camera[,rois]] (paths relative to the CSV)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--bag", a->bag,
                  "rosbag2 recording of Autoware (.db3, .mcap or the bag folder) instead of route/trajectory/frames")
      ->check(CLI::ExistingPath);
  cmd->add_option("--camera-topic", a->camera_topic, "camera topic in the bag (default /sensing/camera/traffic_light/image_raw)");
  cmd->add_flag("--compressed", a->compressed, "the camera is sensor_msgs/CompressedImage on <camera-topic>/compressed");
  cmd->add_option("--autoware-msgs", a->autoware_msgs, "autoware_msgs release the bag was recorded with")->capture_default_str();
  cmd->add_option("--truth", a->truth,
                  "ground truth per frame (JSON Lines: image, labels {task or task#roi: label}; navee-demo-drive "
                  "writes it): the summary adds accuracy at the exits and at full depth")
      ->check(CLI::ExistingFile);
  add_runtime_options(*cmd, a->runtime);
  cmd->add_option("--out,-o", a->out, "output directory: frames.jsonl, report.html")->required();
  cmd->add_flag("--realtime", a->realtime, "pace inputs by their timestamps; frames queue, drop and run late as live");
  cmd->add_option("--deadline-ms", a->deadline_ms, "per-frame deadline (default: the fallbacks' deadline.deadline_ms)");
  cmd->add_flag("--no-baseline", a->no_baseline, "skip the full-depth pass over the same frames");
  cmd->callback([a] { run_drive(*a); });
}

}  // namespace navee::cli
