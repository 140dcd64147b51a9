#pragma once
// Readers and writers of ROS 2 topics over Cyclone DDS, as rmw_cyclonedds makes them: topic "rt" + the ROS
// name, the DDS type name pkg::msg::dds_::Type_, keyless, XCDR1, and the QoS profiles Autoware uses.
// Types come from the IDL files in idl/ (compiled by idlc at build time); readers hand out the serialized
// sample (CDR with its 4-byte encapsulation header) so that live samples and rosbag2 records are decoded
// by the same code (navee/ros/codec.hpp); writers take navee's message structs.

#include <navee/dds/participant.hpp>
#include <navee/ros/messages.hpp>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace navee::dds {

// Autoware's QoS profiles (docs/autoware.md has the sources):
enum class Qos {
  latched,      // map, projector info, route: reliable, transient-local, keep last 1 (late joiners get it)
  state,        // kinematic state, results: reliable, volatile, keep last 1
  sensor_data,  // camera images: best effort, volatile, keep last 5 (matches reliable and best-effort writers)
  reliable,     // reliable, volatile, keep last 10 (navee's results, traffic signals)
};
const char* qos_name(Qos qos);

// "rt" + the ROS topic name ("/planning/route" -> "rt/planning/route"); the name is checked the way ROS
// checks it (absolute, no empty or numeric-first tokens) so that a typo is an error, not a silent miss.
std::string dds_topic_name(std::string_view ros_topic);

// The DDS type names navee has IDL for (every type of navee/ros/messages.hpp that travels on a topic).
bool has_dds_type(std::string_view dds_type_name);

struct RawSample {
  std::vector<uint8_t> cdr;      // encapsulation header + XCDR1 body, as on the wire and in rosbag2
  int64_t source_time_ns = 0;    // the writer's source timestamp
};

class Reader {
 public:
  Reader(Participant& participant, std::string ros_topic, std::string dds_type_name, Qos qos);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Every sample that arrived since the last call, oldest first (dispose/unregister notices skipped).
  std::vector<RawSample> take();
  int publisher_count() const;  // matched writers right now
  const std::string& ros_topic() const { return ros_topic_; }
  const std::string& dds_type_name() const { return dds_type_name_; }
  int handle() const { return handle_; }

 private:
  std::string ros_topic_, dds_type_name_;
  int topic_ = 0, handle_ = 0;
};

class Writer {
 public:
  Writer(Participant& participant, std::string ros_topic, std::string dds_type_name, Qos qos);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Each overload checks that the message type is the writer's type (navee::Error otherwise).
  void write(const ros::Odometry& m);
  void write(const ros::Image& m);
  void write(const ros::CompressedImage& m);
  void write(const ros::LaneletRoute& m);
  void write(const ros::LaneletMapBin& m);
  void write(const ros::MapProjectorInfo& m);
  void write(const ros::TrafficLightGroupArray& m);
  void write(const ros::NaveeFrameResult& m);

  int subscriber_count() const;  // matched readers right now
  const std::string& ros_topic() const { return ros_topic_; }
  int handle() const { return handle_; }

 private:
  void write_sample(std::string_view type, const void* sample);
  std::string ros_topic_, dds_type_name_;
  int topic_ = 0, handle_ = 0;
};

// Blocks until one of the readers has data, the timeout passes or wake() is called (from any thread or a
// signal handler's flag poller): the node's main loop.
class WaitSet {
 public:
  explicit WaitSet(Participant& participant);
  ~WaitSet();
  WaitSet(const WaitSet&) = delete;
  WaitSet& operator=(const WaitSet&) = delete;

  void attach(const Reader& reader);
  // true when something triggered (data or wake), false on timeout.
  bool wait(double timeout_s);
  void wake();

 private:
  int waitset_ = 0, guard_ = 0;
  std::vector<int> conditions_;
};

}  // namespace navee::dds
