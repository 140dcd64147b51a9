// navee-ros-play: plays a rosbag2 recording onto DDS the way Autoware publishes it (ROS 2 names and types,
// Autoware's QoS: route/map/projector latched), so that `navee autoware` can be run without Autoware.
//
//   navee-ros-play BAG [--domain N] [--lockstep] [--wait-s S] [--rate R]
//
// Latched topics (route, map, projector) are published as they come and stay available to late joiners
// (transient-local); poses and frames wait until a subscriber matched. With --lockstep, each camera frame
// waits for the node's answer on /navee/results before the next one is sent: a deterministic live run.

#include <navee/core/error.hpp>
#include <navee/dds/endpoints.hpp>
#include <navee/ros/bag.hpp>
#include <navee/ros/codec.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>

namespace {

using namespace navee;
using Clock = std::chrono::steady_clock;

bool latched(std::string_view type) {
  return type == ros::ros_type_name<ros::LaneletRoute>() || type == ros::ros_type_name<ros::LaneletMapBin>() ||
         type == ros::ros_type_name<ros::MapProjectorInfo>();
}

// Decodes a recorded message and writes it with the typed writer (Cyclone serializes it again).
void publish(dds::Writer& w, std::string_view type, const std::vector<uint8_t>& bytes, const std::string& source,
             const ros::MessageOptions& o) {
  if (type == ros::ros_type_name<ros::Odometry>()) w.write(ros::decode<ros::Odometry>(bytes, source, o));
  else if (type == ros::ros_type_name<ros::Image>()) w.write(ros::decode<ros::Image>(bytes, source, o));
  else if (type == ros::ros_type_name<ros::CompressedImage>()) w.write(ros::decode<ros::CompressedImage>(bytes, source, o));
  else if (type == ros::ros_type_name<ros::LaneletRoute>()) w.write(ros::decode<ros::LaneletRoute>(bytes, source, o));
  else if (type == ros::ros_type_name<ros::LaneletMapBin>()) w.write(ros::decode<ros::LaneletMapBin>(bytes, source, o));
  else if (type == ros::ros_type_name<ros::MapProjectorInfo>()) w.write(ros::decode<ros::MapProjectorInfo>(bytes, source, o));
  else fail("{}: type {} is not one navee-ros-play publishes", source, type);
}

bool is_camera(std::string_view type) {
  return type == ros::ros_type_name<ros::Image>() || type == ros::ros_type_name<ros::CompressedImage>();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"play a rosbag2 recording onto DDS as Autoware publishes it"};
  std::string bag, results_topic = "/navee/results";
  std::optional<int> domain;
  bool lockstep = false;
  std::string echo_signals;
  double wait_s = 60, rate = 0, settle_ms = 20;
  app.add_option("bag", bag, ".db3, .mcap or bag folder")->required()->check(CLI::ExistingPath);
  app.add_option("--domain", domain, "DDS domain id (default: $ROS_DOMAIN_ID, else 0)");
  app.add_flag("--lockstep", lockstep, "after each camera frame, wait for the node's answer on --results-topic");
  app.add_option("--results-topic", results_topic, "where the node answers")->capture_default_str();
  app.add_option("--wait-s", wait_s, "give up after this long without a subscriber or an answer")->capture_default_str();
  app.add_option("--echo-signals", echo_signals, "print every TrafficLightGroupArray received on this topic");
  app.add_option("--rate", rate, "playback speed against the log times (0: as fast as allowed)")->capture_default_str();
  app.add_option("--settle-ms", settle_ms, "pause before each camera frame so earlier poses arrive first")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    auto reader = ros::BagReader::open(bag);
    dds::Participant participant({domain});
    std::map<std::string, std::unique_ptr<dds::Writer>> writers;
    for (const auto& t : reader->topics()) {
      if (!dds::has_dds_type(ros::dds_type_name(t.type))) {
        std::fprintf(stderr, "navee-ros-play: skipping %s (%s): no DDS type for it\n", t.name.c_str(), t.type.c_str());
        continue;
      }
      const dds::Qos qos = latched(t.type) ? dds::Qos::latched : dds::Qos::reliable;
      writers[t.name] = std::make_unique<dds::Writer>(participant, t.name, ros::dds_type_name(t.type), qos);
    }
    std::unique_ptr<dds::Reader> results;
    if (lockstep)
      results = std::make_unique<dds::Reader>(participant, results_topic, ros::dds_type_name<ros::NaveeFrameResult>(),
                                              dds::Qos::reliable);
    std::unique_ptr<dds::Reader> signals;
    if (!echo_signals.empty())
      signals = std::make_unique<dds::Reader>(participant, echo_signals, ros::dds_type_name<ros::TrafficLightGroupArray>(),
                                              dds::Qos::state);
    uint64_t n_signals = 0;
    // Prints what the node said about the traffic lights ahead (the arbiter's external input).
    auto echo = [&] {
      if (!signals) return;
      for (const auto& s : signals->take()) {
        const auto a = ros::decode<ros::TrafficLightGroupArray>(s.cdr, echo_signals);
        std::string groups;
        for (const auto& g : a.traffic_light_groups)
          for (const auto& e : g.elements)
            groups += fmt::format(" {}:color={},status={},confidence={:.2f}", g.traffic_light_group_id, int(e.color),
                                  int(e.status), e.confidence);
        std::printf("traffic_signals t=%.3f%s\n", a.stamp.to_seconds(), groups.c_str());
        ++n_signals;
      }
    };
    const ros::MessageOptions options;
    ros::BagMessage m;
    bool waited = false;
    int64_t first_log = 0;
    const auto start = Clock::now();
    uint64_t sent = 0, frames = 0;
    while (reader->next(m)) {
      auto it = writers.find(m.topic->name);
      if (it == writers.end()) continue;
      dds::Writer& w = *it->second;
      if (!latched(m.topic->type) && !waited) {
        // The latched topics are out; the rest is only useful with someone listening.
        const auto until = Clock::now() + std::chrono::duration<double>(wait_s);
        while (w.subscriber_count() == 0 && (!results || results->publisher_count() == 0)) {
          if (Clock::now() > until) fail("no subscriber on {} after {} s", m.topic->name, wait_s);
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the other topics match too
        waited = true;
      }
      if (rate > 0) {
        if (sent == 0) first_log = m.log_time_ns;
        const auto due = start + std::chrono::nanoseconds(int64_t(double(m.log_time_ns - first_log) / rate));
        std::this_thread::sleep_until(due);
      }
      if (is_camera(m.topic->type) && settle_ms > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(settle_ms));
      publish(w, m.topic->type, m.data, fmt::format("{}: {} message {}", bag, m.topic->name, m.sequence), options);
      ++sent;
      if (is_camera(m.topic->type)) {
        ++frames;
        if (results) {
          const auto until = Clock::now() + std::chrono::duration<double>(wait_s);
          for (;;) {
            echo();
            if (!results->take().empty()) break;
            if (Clock::now() > until) fail("no answer on {} for frame {} after {} s", results_topic, frames, wait_s);
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
          }
        }
      }
    }
    std::printf("navee-ros-play: %llu messages (%llu camera frames) from %s on domain %d\n", (unsigned long long)sent,
                (unsigned long long)frames, bag.c_str(), participant.domain_id());
    // Latched samples stay with the writer: linger briefly so a reliable reader gets the last ones.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    echo();
    if (signals) std::printf("navee-ros-play: %llu traffic-signal messages on %s\n", (unsigned long long)n_signals, echo_signals.c_str());
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "navee-ros-play: %s\n", e.what());
    return 1;
  }
  return 0;
}
