// `navee autoware`: the online runtime as a node beside Autoware.Universe, over Cyclone DDS without ROS.
// Follows the planner's route and the kinematic state over the map folder Autoware loads, answers camera
// frames at the exit layers the scene context calls for, and publishes each frame's result on
// /navee/results (navee_msgs/NaveeFrameResult) and the traffic-light answer as Autoware's
// TrafficLightGroupArray on the arbiter's external input. Logs topics that are missing or stale; stops
// cleanly on SIGINT/SIGTERM (writing frames.jsonl and report.html with --out). docs/autoware.md.

#include "commands.hpp"

#ifdef NAVEE_HAVE_DDS

#include "drive_output.hpp"
#include "nav_commands.hpp"
#include "runtime_setup.hpp"
#include "stop_signal.hpp"

#include <navee/autoware/inputs.hpp>
#include <navee/autoware/outputs.hpp>
#include <navee/autoware/topics.hpp>
#include <navee/core/error.hpp>
#include <navee/dds/endpoints.hpp>
#include <navee/nav/events.hpp>
#include <navee/nav/projection.hpp>
#include <navee/ros/codec.hpp>

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

namespace navee::cli {
namespace {


struct AutowareArgs {
  std::string map_dir;
  RuntimeArgs runtime;
  autoware::AutowareTopics topics;
  std::optional<int> domain;
  std::string out;
  std::string light_task = "traffic_light_state";
  double light_horizon_m = 150;
  double stale_s = 2.0;
  int64_t max_frames = 0;
};

using Clock = std::chrono::steady_clock;

// One subscription with what the node knows about it, for the missing/stale log.
struct Input {
  std::unique_ptr<dds::Reader> reader;
  bool needed = true;  // logged when missing
  std::optional<Clock::time_point> last;
  uint64_t count = 0;
  uint64_t errors = 0;
  bool stale_logged = false;  // logged once when it goes stale, once when it comes back
};

// The projector_type spelling of Autoware's MapProjectorInfo for a map_projector_info.yaml.
std::string autoware_projector_name(nav::ProjectorType t) {
  switch (t) {
    case nav::ProjectorType::mgrs: return "MGRS";
    case nav::ProjectorType::local_cartesian_utm: return "LocalCartesianUTM";
    case nav::ProjectorType::local_cartesian: return "LocalCartesian";
    case nav::ProjectorType::transverse_mercator: return "TransverseMercator";
    case nav::ProjectorType::local: return "Local";
    case nav::ProjectorType::utm: return "(Lanelet2 UTM)";
  }
  return "?";
}

void log(const std::string& text) {
  std::fprintf(stderr, "navee autoware: %s\n", text.c_str());
  std::fflush(stderr);
}

class Node {
 public:
  explicit Node(const AutowareArgs& a) : a_(a) {
    map_options_.map = (std::filesystem::path(a.map_dir) / "lanelet2_map.osm").string();
    map_options_.projector_info = (std::filesystem::path(a.map_dir) / "map_projector_info.yaml").string();
    for (const auto& f : {map_options_.map, map_options_.projector_info})
      if (!std::filesystem::is_regular_file(f)) fail("--map-dir {}: {} not found (Autoware's map folder holds lanelet2_map.osm and map_projector_info.yaml)", a.map_dir, f);
    map_ = std::make_unique<nav::LaneletMap>(load_map(map_options_));
    setup_ = build_runtime(a.runtime, *map_, "autoware");
    participant_ = std::make_unique<dds::Participant>(dds::ParticipantOptions{a.domain});

    using dds::Qos;
    for (const auto& r : a.topics.routes)
      add(routes_, r, ros::dds_type_name<ros::LaneletRoute>(), Qos::latched, false);
    add_one(pose_, a.topics.kinematic_state, ros::dds_type_name<ros::Odometry>(), Qos::state);
    camera_topic_ = a.topics.camera_topic();
    add_one(camera_, camera_topic_,
            a.topics.compressed ? ros::dds_type_name<ros::CompressedImage>() : ros::dds_type_name<ros::Image>(),
            Qos::sensor_data);
    add_one(projector_, a.topics.projector_info, ros::dds_type_name<ros::MapProjectorInfo>(), Qos::latched);
    projector_.needed = false;
    add_one(vector_map_, a.topics.vector_map, ros::dds_type_name<ros::LaneletMapBin>(), Qos::latched);
    vector_map_.needed = false;
    results_ = std::make_unique<dds::Writer>(*participant_, a.topics.results, ros::dds_type_name<ros::NaveeFrameResult>(), Qos::reliable);
    signals_ = std::make_unique<dds::Writer>(*participant_, a.topics.traffic_signals,
                                             ros::dds_type_name<ros::TrafficLightGroupArray>(), Qos::state);
    waitset_ = std::make_unique<dds::WaitSet>(*participant_);
    for (auto* in : all()) waitset_->attach(*in->reader);
    log(fmt::format("domain {}, autoware_msgs {}; following {} + {}, camera {}; publishing {} and {}",
                    participant_->domain_id(), NAVEE_AUTOWARE_MSGS_TEXT, fmt::join(a.topics.routes, " | "),
                    a.topics.kinematic_state, camera_topic_, a.topics.results, a.topics.traffic_signals));
  }

  void run() {
    const auto start = Clock::now();
    auto last_log = start;
    while (!stop_requested().load() && (a_.max_frames == 0 || processed_ < a_.max_frames)) {
      waitset_->wait(0.2);
      take_routes();
      take_map_and_projector();
      take_poses();
      if (!take_camera()) setup_.runtime->prepare();  // idle: the pre-switch work that needs the session
      const auto now = Clock::now();
      log_stale(now, start);
      if (now - last_log > std::chrono::seconds(10)) {
        last_log = now;
        bool any_route = false;
        for (const auto& r : routes_) any_route = any_route || r.count > 0;
        if (!any_route) log(fmt::format("no route yet on {}", fmt::join(a_.topics.routes, " or ")));
      }
    }
    log(fmt::format("stopping: {} frames answered, {} superseded by newer frames before they ran", processed_, superseded_));
  }

  void write_outputs() {
    if (a_.out.empty()) return;
    DriveOutputInput d;
    d.dir = a_.out;
    d.frames = frames_;
    d.map = map_.get();
    d.route = route_;
    d.poses = poses_;
    d.rules = &setup_.rules;
    d.title = fmt::format("navee autoware - {} on domain {}", camera_topic_, participant_->domain_id());
    d.sources = {{"map", map_options_.map}, {"exit table", a_.runtime.exit_table}, {"model", a_.runtime.model},
                 {"mmproj", a_.runtime.mmproj}, {"fallbacks", setup_.fallbacks.source}, {"rules", setup_.rules.source}};
    d.realtime = true;
    write_drive_outputs(*setup_.runtime, d);
  }

 private:
  void add(std::vector<Input>& list, const std::string& topic, const std::string& type, dds::Qos qos, bool needed) {
    Input in;
    in.reader = std::make_unique<dds::Reader>(*participant_, topic, type, qos);
    in.needed = needed;
    list.push_back(std::move(in));
  }
  void add_one(Input& in, const std::string& topic, const std::string& type, dds::Qos qos) {
    in.reader = std::make_unique<dds::Reader>(*participant_, topic, type, qos);
  }
  std::vector<Input*> all() {
    std::vector<Input*> v;
    for (auto& r : routes_) v.push_back(&r);
    for (Input* in : {&pose_, &camera_, &projector_, &vector_map_}) v.push_back(in);
    return v;
  }

  // Decodes every new sample of `in` with `handle`; a bad one is logged (first few) and skipped.
  template <class T, class F>
  void take(Input& in, F&& handle) {
    auto samples = in.reader->take();
    for (auto& s : samples) {
      const std::string source = fmt::format("{} sample {}", in.reader->ros_topic(), in.count++);
      came_back(in);
      try {
        handle(ros::decode<T>(s.cdr, source, messages_));
      } catch (const Error& e) {
        if (in.errors++ < 5) log(fmt::format("skipped: {}", e.what()));
      }
    }
  }

  void take_routes() {
    for (auto& in : routes_)
      take<ros::LaneletRoute>(in, [&](ros::LaneletRoute r) {
        route_ = autoware::route_lanelets(r, in.reader->ros_topic(), map_.get());
        route_t_s_ = r.header.stamp.to_seconds();
        setup_.runtime->on_route(route_, route_t_s_);
        log(fmt::format("route from {}: {} lanelets ({} -> {})", in.reader->ros_topic(), route_.size(), route_.front(), route_.back()));
      });
  }

  void take_map_and_projector() {
    take<ros::MapProjectorInfo>(projector_, [&](ros::MapProjectorInfo p) {
      const nav::ProjectorInfo file = nav::load_projector_info(map_options_.projector_info);
      const std::string name = autoware_projector_name(file.type);
      if (p.projector_type != name || (p.projector_type == "MGRS" && p.mgrs_grid != file.mgrs_grid))
        log(fmt::format("WARNING: Autoware's projector is {} {}, {} says {} {}: poses and the map may not line up",
                        p.projector_type, p.mgrs_grid, map_options_.projector_info, name, file.mgrs_grid));
    });
    take<ros::LaneletMapBin>(vector_map_, [&](ros::LaneletMapBin m) {
      // The payload is a Boost archive of the map Autoware loaded: navee re-reads the same OSM file.
      log(fmt::format("map (re)loaded by Autoware (format {}, version {}): re-reading {}", m.version_map_format,
                      m.version_map, map_options_.map));
      auto map = std::make_unique<nav::LaneletMap>(load_map(map_options_));
      auto navigation = std::make_unique<runtime::NavigationTracker>(*map, setup_.rules);
      setup_.runtime->set_navigation(*navigation);
      // Nothing else points into the old map (answered frames hold values): the old tracker goes first,
      // then the map it referred to.
      setup_.navigation = std::move(navigation);
      map_ = std::move(map);
      if (!route_.empty()) setup_.runtime->on_route(route_, route_t_s_);
    });
  }

  void take_poses() {
    take<ros::Odometry>(pose_, [&](ros::Odometry o) {
      const nav::TrajectoryPoint p = autoware::pose_from_odometry(o);
      if (!poses_.empty() && p.t_s < poses_.back().t_s) return;  // a stale sample out of order: keep time forward
      poses_.push_back(p);
      const auto s = setup_.runtime->on_pose(p.t_s, p.x, p.y, p.yaw, p.speed_mps);
      if (s.changed)
        log(fmt::format("t = {:.2f} s: context {}{}", p.t_s, s.context,
                        s.next_context ? fmt::format(" (next {} in {:.0f} m)", *s.next_context, s.next_distance_m.value_or(0)) : ""));
    });
  }

  // The newest camera frame only (the others are superseded: a live node answers the present). False when
  // there was none.
  bool take_camera() {
    auto samples = camera_.reader->take();
    if (samples.empty()) return false;
    superseded_ += samples.size() - 1;
    const dds::RawSample& newest = samples.back();
    const std::string source = fmt::format("{} sample {}", camera_topic_, camera_.count);
    camera_.count += samples.size();
    came_back(camera_);
    runtime::CameraFrame frame;
    ros::Header header;
    try {
      if (a_.topics.compressed) {
        auto m = ros::decode<ros::CompressedImage>(newest.cdr, source, messages_);
        header = m.header;
        frame = autoware::frame_from_compressed(std::move(m), source, processed_);
      } else {
        auto m = ros::decode<ros::Image>(newest.cdr, source, messages_);
        header = m.header;
        frame = autoware::frame_from_image(std::move(m), source, processed_);
      }
    } catch (const Error& e) {
      if (camera_.errors++ < 5) log(fmt::format("skipped: {}", e.what()));
      return true;
    }
    runtime::FrameResult r = setup_.runtime->process(frame);
    ++processed_;
    results_->write(autoware::to_ros_result(r, header.stamp, header.frame_id));
    std::vector<int64_t> groups;
    for (const auto& e : setup_.navigation->upcoming(nav::EventKind::traffic_light, a_.light_horizon_m))
      if (e.event.element_id != 0) groups.push_back(e.event.element_id);
    if (auto signals = autoware::traffic_signals(r, a_.light_task, groups, header.stamp)) signals_->write(*signals);
    if (r.context != last_context_) {
      last_context_ = r.context;
      log(fmt::format("t = {:.2f} s: frame under {}: {}", r.t_s, r.context, plan_text(r)));
    }
    frames_.push_back(std::move(r));
    return true;
  }

  // A sample arrived: note the time, and say so if the topic had been reported stale.
  void came_back(Input& in) {
    const auto now = Clock::now();
    if (in.stale_logged)
      log(fmt::format("{} is back after {:.1f} s", in.reader->ros_topic(), std::chrono::duration<double>(now - *in.last).count()));
    in.stale_logged = false;
    in.last = now;
  }

  // A needed topic that has been silent for stale_s is logged once (until it comes back).
  void log_stale(Clock::time_point now, Clock::time_point start) {
    for (Input* in : {&pose_, &camera_}) {
      if (in->stale_logged) continue;
      const double age = std::chrono::duration<double>(now - in->last.value_or(start)).count();
      if (age < a_.stale_s) continue;
      in->stale_logged = true;
      if (!in->last) in->last = start;
      log(fmt::format("{} {} for {:.0f} s ({} publisher(s) matched)", in->count > 0 ? "nothing new on" : "no sample yet on",
                      in->reader->ros_topic(), age, in->reader->publisher_count()));
    }
  }

  const AutowareArgs& a_;
  ros::MessageOptions messages_{ros::AutowareMsgsVersion::parse(NAVEE_AUTOWARE_MSGS_TEXT)};
  MapOptions map_options_;
  std::unique_ptr<nav::LaneletMap> map_;
  RuntimeSetup setup_;
  std::unique_ptr<dds::Participant> participant_;
  std::vector<Input> routes_;
  Input pose_, camera_, projector_, vector_map_;
  std::string camera_topic_;
  std::unique_ptr<dds::Writer> results_, signals_;
  std::unique_ptr<dds::WaitSet> waitset_;
  std::vector<nav::Id> route_;
  double route_t_s_ = 0;
  std::vector<nav::TrajectoryPoint> poses_;
  std::vector<runtime::FrameResult> frames_;
  std::string last_context_;
  int64_t processed_ = 0;
  uint64_t superseded_ = 0;
};

void run_autoware(const AutowareArgs& a) {
  install_stop_handlers();
  Node node(a);
  node.run();
  node.write_outputs();
}

}  // namespace

void register_autoware(CLI::App& app) {
  auto a = std::make_shared<AutowareArgs>();
  CLI::App* cmd = app.add_subcommand("autoware", "run beside Autoware over Cyclone DDS: route + pose -> context -> exits; answers on /navee/results");
  cmd->add_option("--map-dir", a->map_dir, "Autoware's map folder (lanelet2_map.osm, map_projector_info.yaml)")
      ->required()
      ->check(CLI::ExistingDirectory);
  add_runtime_options(*cmd, a->runtime);
  cmd->add_option("--camera-topic", a->topics.camera, "camera topic (sensor_msgs/Image)")->capture_default_str();
  cmd->add_flag("--compressed", a->topics.compressed, "take sensor_msgs/CompressedImage from <camera-topic>/compressed");
  cmd->add_option("--domain", a->domain, "DDS domain id (default: $ROS_DOMAIN_ID, else 0)");
  cmd->add_option("--out,-o", a->out, "on shutdown, write frames.jsonl and report.html here");
  cmd->add_option("--light-task", a->light_task, "task whose answer becomes the TrafficLightGroupArray")->capture_default_str();
  cmd->add_option("--light-horizon-m", a->light_horizon_m, "traffic lights ahead within this distance get the answer")
      ->capture_default_str();
  cmd->add_option("--stale-s", a->stale_s, "log a needed topic after this long without a sample")->capture_default_str();
  cmd->add_option("--max-frames", a->max_frames, "stop after answering this many frames (0: run until SIGINT/SIGTERM)");
  cmd->callback([a] { run_autoware(*a); });
}

}  // namespace navee::cli

#else  // no Cyclone DDS at build time

#include <navee/core/error.hpp>

namespace navee::cli {

void register_autoware(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("autoware", "run beside Autoware over Cyclone DDS (not in this build)");
  cmd->allow_extras();
  cmd->callback([] {
    fail("navee autoware: this build has no Cyclone DDS; install cyclonedds-dev and cyclonedds-tools (scripts/setup "
         "does) and rebuild");
  });
}

}  // namespace navee::cli

#endif
