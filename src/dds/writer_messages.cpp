// navee's message structs into the idlc-generated C samples Cyclone serializes. The C sample borrows the
// struct's strings and buffers (sequences with _release = false): dds_write serializes before returning,
// so nothing outlives the call. Nested sequences of structs are built into vectors held by `Keep`.

#include <navee/dds/endpoints.hpp>
#include <navee/ros/codec.hpp>

extern "C" {
#include "autoware_map_msgs.h"
#include "autoware_perception_msgs.h"
#include "autoware_planning_msgs.h"
#include "nav_msgs.h"
#include "navee_msgs.h"
#include "sensor_msgs.h"
}

#include <algorithm>
#include <deque>
#include <vector>

namespace navee::dds {
namespace {

// Storage for the C arrays a sample points into, alive for one write.
struct Keep {
  std::deque<std::vector<autoware_planning_msgs_msg_dds__LaneletPrimitive_>> primitives;
  std::vector<autoware_planning_msgs_msg_dds__LaneletSegment_> segments;
  std::deque<std::vector<autoware_perception_msgs_msg_dds__TrafficLightElement_>> elements;
  std::deque<std::vector<autoware_perception_msgs_msg_dds__PredictedTrafficLightState_>> predictions;
  std::vector<autoware_perception_msgs_msg_dds__TrafficLightGroup_> groups;
  std::deque<std::vector<char*>> strings;
  std::vector<navee_msgs_msg_dds__NaveeTaskResult_> tasks;
};

// Cyclone's C types take char* where they only read.
char* c_str(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <class Seq, class T>
Seq borrow(T* data, size_t n) {
  Seq seq{};
  seq._maximum = seq._length = uint32_t(n);
  seq._buffer = n == 0 ? nullptr : data;
  seq._release = false;
  return seq;
}

template <class Seq, class T>
Seq borrow(const std::vector<T>& v) {
  return borrow<Seq>(const_cast<T*>(v.data()), v.size());
}

builtin_interfaces_msg_dds__Time_ to_c(const ros::Time& t) { return {t.sec, t.nanosec}; }
std_msgs_msg_dds__Header_ to_c(const ros::Header& h) { return {to_c(h.stamp), c_str(h.frame_id)}; }
geometry_msgs_msg_dds__Point_ to_c(const ros::Point& p) { return {p.x, p.y, p.z}; }
geometry_msgs_msg_dds__Quaternion_ to_c(const ros::Quaternion& q) { return {q.x, q.y, q.z, q.w}; }
geometry_msgs_msg_dds__Pose_ to_c(const ros::Pose& p) { return {to_c(p.position), to_c(p.orientation)}; }
geometry_msgs_msg_dds__Vector3_ to_c(const ros::Vector3& v) { return {v.x, v.y, v.z}; }

sensor_msgs_msg_dds__RegionOfInterest_ to_c(const ros::RegionOfInterest& r) {
  return {r.x_offset, r.y_offset, r.height, r.width, r.do_rectify};
}

autoware_planning_msgs_msg_dds__LaneletPrimitive_ to_c(const ros::LaneletPrimitive& p) {
  return {p.id, c_str(p.primitive_type)};
}

autoware_perception_msgs_msg_dds__TrafficLightElement_ to_c(const ros::TrafficLightElement& e) {
  return {e.color, e.shape, e.status, e.confidence};
}

dds_sequence_autoware_perception_msgs_msg_dds__TrafficLightElement_ elements_to_c(
    const std::vector<ros::TrafficLightElement>& in, Keep& keep) {
  auto& out = keep.elements.emplace_back();
  for (const auto& e : in) out.push_back(to_c(e));
  return borrow<dds_sequence_autoware_perception_msgs_msg_dds__TrafficLightElement_>(out);
}

}  // namespace

void Writer::write(const ros::Odometry& m) {
  nav_msgs_msg_dds__Odometry_ c{};
  c.header = to_c(m.header);
  c.child_frame_id = c_str(m.child_frame_id);
  c.pose.pose = to_c(m.pose.pose);
  std::copy(m.pose.covariance.begin(), m.pose.covariance.end(), c.pose.covariance);
  c.twist.twist = {to_c(m.twist.twist.linear), to_c(m.twist.twist.angular)};
  std::copy(m.twist.covariance.begin(), m.twist.covariance.end(), c.twist.covariance);
  write_sample(ros::dds_type_name<ros::Odometry>(), &c);
}

void Writer::write(const ros::Image& m) {
  sensor_msgs_msg_dds__Image_ c{};
  c.header = to_c(m.header);
  c.height = m.height;
  c.width = m.width;
  c.encoding = c_str(m.encoding);
  c.is_bigendian = m.is_bigendian;
  c.step = m.step;
  c.data = borrow<dds_sequence_uint8>(m.data);
  write_sample(ros::dds_type_name<ros::Image>(), &c);
}

void Writer::write(const ros::CompressedImage& m) {
  sensor_msgs_msg_dds__CompressedImage_ c{};
  c.header = to_c(m.header);
  c.format = c_str(m.format);
  c.data = borrow<dds_sequence_uint8>(m.data);
  write_sample(ros::dds_type_name<ros::CompressedImage>(), &c);
}

void Writer::write(const ros::LaneletRoute& m) {
  Keep keep;
  for (const auto& s : m.segments) {
    auto& prims = keep.primitives.emplace_back();
    for (const auto& p : s.primitives) prims.push_back(to_c(p));
    keep.segments.push_back(
        {to_c(s.preferred_primitive), borrow<dds_sequence_autoware_planning_msgs_msg_dds__LaneletPrimitive_>(prims)});
  }
  autoware_planning_msgs_msg_dds__LaneletRoute_ c{};
  c.header = to_c(m.header);
  c.start_pose = to_c(m.start_pose);
  c.goal_pose = to_c(m.goal_pose);
  c.segments = borrow<dds_sequence_autoware_planning_msgs_msg_dds__LaneletSegment_>(keep.segments);
  std::copy(m.uuid.begin(), m.uuid.end(), c.uuid.uuid);
  c.allow_modification = m.allow_modification;
  write_sample(ros::dds_type_name<ros::LaneletRoute>(), &c);
}

void Writer::write(const ros::LaneletMapBin& m) {
  autoware_map_msgs_msg_dds__LaneletMapBin_ c{};
  c.header = to_c(m.header);
  c.version_map_format = c_str(m.version_map_format);
  c.version_map = c_str(m.version_map);
  c.name_map = c_str(m.name_map);
  c.data = borrow<dds_sequence_uint8>(m.data);
  write_sample(ros::dds_type_name<ros::LaneletMapBin>(), &c);
}

void Writer::write(const ros::MapProjectorInfo& m) {
  autoware_map_msgs_msg_dds__MapProjectorInfo_ c{};
  c.projector_type = c_str(m.projector_type);
  c.vertical_datum = c_str(m.vertical_datum);
  c.mgrs_grid = c_str(m.mgrs_grid);
  c.map_origin = {m.map_origin.latitude, m.map_origin.longitude, m.map_origin.altitude};
#if NAVEE_AUTOWARE_MSGS_VERSION >= 10500
  c.scale_factor = m.scale_factor;
#endif
  write_sample(ros::dds_type_name<ros::MapProjectorInfo>(), &c);
}

void Writer::write(const ros::TrafficLightGroupArray& m) {
  Keep keep;
  for (const auto& g : m.traffic_light_groups) {
    autoware_perception_msgs_msg_dds__TrafficLightGroup_ cg{};
    cg.traffic_light_group_id = g.traffic_light_group_id;
    cg.elements = elements_to_c(g.elements, keep);
#if NAVEE_AUTOWARE_MSGS_VERSION >= 10800
    auto& preds = keep.predictions.emplace_back();
    for (const auto& p : g.predictions)
      preds.push_back({to_c(p.predicted_stamp), elements_to_c(p.simultaneous_elements, keep), p.reliability,
                       c_str(p.information_source)});
    cg.predictions = borrow<dds_sequence_autoware_perception_msgs_msg_dds__PredictedTrafficLightState_>(preds);
#endif
    keep.groups.push_back(cg);
  }
  autoware_perception_msgs_msg_dds__TrafficLightGroupArray_ c{};
  c.stamp = to_c(m.stamp);
  c.traffic_light_groups = borrow<dds_sequence_autoware_perception_msgs_msg_dds__TrafficLightGroup_>(keep.groups);
  write_sample(ros::dds_type_name<ros::TrafficLightGroupArray>(), &c);
}

void Writer::write(const ros::NaveeFrameResult& m) {
  Keep keep;
  for (const auto& t : m.tasks) {
    auto& labels = keep.strings.emplace_back();
    for (const auto& l : t.labels) labels.push_back(c_str(l));
    navee_msgs_msg_dds__NaveeTaskResult_ ct{};
    ct.task = c_str(t.task);
    ct.planned_exit = t.planned_exit;
    ct.exit_layer = t.exit_layer;
    ct.label = c_str(t.label);
    ct.labels = borrow<dds_sequence_string>(labels);
    ct.probabilities = borrow<dds_sequence_float>(t.probabilities);
    ct.confidence = t.confidence;
    ct.fallback = c_str(t.fallback);
    ct.fallback_reason = c_str(t.fallback_reason);
    ct.has_roi = t.has_roi;
    ct.roi = to_c(t.roi);
    ct.ms = t.ms;
    keep.tasks.push_back(ct);
  }
  navee_msgs_msg_dds__NaveeFrameResult_ c{};
  c.header = to_c(m.header);
  c.context = c_str(m.context);
  c.next_context = c_str(m.next_context);
  c.next_distance_m = m.next_distance_m;
  c.pose_age_s = m.pose_age_s;
  c.tasks = borrow<dds_sequence_navee_msgs_msg_dds__NaveeTaskResult_>(keep.tasks);
  c.deepest_exit = m.deepest_exit;
  c.late = m.late;
  c.decode_ms = m.decode_ms;
  c.preprocess_ms = m.preprocess_ms;
  c.vision_ms = m.vision_ms;
  c.prefill_ms = m.prefill_ms;
  c.tasks_ms = m.tasks_ms;
  c.total_ms = m.total_ms;
  write_sample(ros::dds_type_name<ros::NaveeFrameResult>(), &c);
}

}  // namespace navee::dds
