#pragma once
// Each message's field list, written once, in wire order, with the ROS field names. The codec's encoder,
// decoder, minimum-size bound and ros2msg printer are visitors over these lists (src/ros/codec.cpp); so is
// anything else that walks a message generically (the tests turn messages into JSON this way).
//
// A visitor V is called as v(name, member) for every field, with the member of a const or non-const message.
// The members are primitives (bool, [u]int8..64, float, double), std::string, std::vector<E>,
// std::array<E, N> or another message. Three optional calls carry what only a .msg printer needs; a
// visitor that does not define them gets the plain v(name, member) (or nothing, for constants):
//   v.with_default(name, member, text)     a field with a declared default ("float64 w 1")
//   v.constant(name, value)                a constant line ("uint8 RED=1", "string LOCAL=\"Local\"")
//   v.wrapped<W>(name, member)             a one-field message flattened into its parent (LaneletRoute's
//                                          unique_identifier_msgs/UUID): W::ros_type, W::field
// Fields that depend on the Autoware release are visited only when MessageOptions says they exist.

#include <navee/ros/codec.hpp>
#include <navee/ros/messages.hpp>

#include <string_view>

namespace navee::ros {

template <class T>
struct MessageFields;  // specialised below, one per message type

template <class T>
concept HasFields = requires { MessageFields<T>::ros_type; };

namespace fields {
template <class V, class M>
void with_default(V& v, std::string_view name, M& member, std::string_view ros_default) {
  if constexpr (requires { v.with_default(name, member, ros_default); }) {
    v.with_default(name, member, ros_default);
  } else {
    v(name, member);
  }
}
template <class V, class C>
void constant(V& v, std::string_view name, const C& value) {
  if constexpr (requires { v.constant(name, value); }) v.constant(name, value);
}
template <class W, class V, class M>
void wrapped(V& v, std::string_view name, M& member) {
  if constexpr (requires { v.template wrapped<W>(name, member); }) {
    v.template wrapped<W>(name, member);
  } else {
    v(name, member);
  }
}
// unique_identifier_msgs/msg/UUID, flattened into LaneletRoute::uuid.
struct Uuid {
  static constexpr std::string_view ros_type = "unique_identifier_msgs/msg/UUID";
  static constexpr std::string_view field = "uuid";
};
}  // namespace fields

// ---- builtin_interfaces ----

template <>
struct MessageFields<Time> {
  static constexpr std::string_view ros_type = "builtin_interfaces/msg/Time";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("sec", m.sec);
    v("nanosec", m.nanosec);
  }
};

template <>
struct MessageFields<Duration> {
  static constexpr std::string_view ros_type = "builtin_interfaces/msg/Duration";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("sec", m.sec);
    v("nanosec", m.nanosec);
  }
};

// ---- std_msgs ----

template <>
struct MessageFields<Header> {
  static constexpr std::string_view ros_type = "std_msgs/msg/Header";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("stamp", m.stamp);
    v("frame_id", m.frame_id);
  }
};

// ---- geometry_msgs ----

template <>
struct MessageFields<Point> {
  static constexpr std::string_view ros_type = "geometry_msgs/msg/Point";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("x", m.x);
    v("y", m.y);
    v("z", m.z);
  }
};

template <>
struct MessageFields<Quaternion> {
  static constexpr std::string_view ros_type = "geometry_msgs/msg/Quaternion";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    fields::with_default(v, "x", m.x, "0");
    fields::with_default(v, "y", m.y, "0");
    fields::with_default(v, "z", m.z, "0");
    fields::with_default(v, "w", m.w, "1");
  }
};

template <>
struct MessageFields<Pose> {
  static constexpr std::string_view ros_type = "geometry_msgs/msg/Pose";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("position", m.position);
    v("orientation", m.orientation);
  }
};

template <>
struct MessageFields<Vector3> {
  static constexpr std::string_view ros_type = "geometry_msgs/msg/Vector3";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("x", m.x);
    v("y", m.y);
    v("z", m.z);
  }
};

template <>
struct MessageFields<Twist> {
  static constexpr std::string_view ros_type = "geometry_msgs/msg/Twist";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("linear", m.linear);
    v("angular", m.angular);
  }
};

template <>
struct MessageFields<PoseWithCovariance> {
  static constexpr std::string_view ros_type = "geometry_msgs/msg/PoseWithCovariance";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("pose", m.pose);
    v("covariance", m.covariance);
  }
};

template <>
struct MessageFields<TwistWithCovariance> {
  static constexpr std::string_view ros_type = "geometry_msgs/msg/TwistWithCovariance";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("twist", m.twist);
    v("covariance", m.covariance);
  }
};

// ---- nav_msgs ----

template <>
struct MessageFields<Odometry> {
  static constexpr std::string_view ros_type = "nav_msgs/msg/Odometry";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("header", m.header);
    v("child_frame_id", m.child_frame_id);
    v("pose", m.pose);
    v("twist", m.twist);
  }
};

// ---- sensor_msgs ----

template <>
struct MessageFields<Image> {
  static constexpr std::string_view ros_type = "sensor_msgs/msg/Image";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("header", m.header);
    v("height", m.height);
    v("width", m.width);
    v("encoding", m.encoding);
    v("is_bigendian", m.is_bigendian);
    v("step", m.step);
    v("data", m.data);
  }
};

template <>
struct MessageFields<CompressedImage> {
  static constexpr std::string_view ros_type = "sensor_msgs/msg/CompressedImage";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("header", m.header);
    v("format", m.format);
    v("data", m.data);
  }
};

template <>
struct MessageFields<RegionOfInterest> {
  static constexpr std::string_view ros_type = "sensor_msgs/msg/RegionOfInterest";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("x_offset", m.x_offset);
    v("y_offset", m.y_offset);
    v("height", m.height);
    v("width", m.width);
    v("do_rectify", m.do_rectify);
  }
};

template <>
struct MessageFields<CameraInfo> {
  static constexpr std::string_view ros_type = "sensor_msgs/msg/CameraInfo";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("header", m.header);
    v("height", m.height);
    v("width", m.width);
    v("distortion_model", m.distortion_model);
    v("d", m.d);
    v("k", m.k);
    v("r", m.r);
    v("p", m.p);
    v("binning_x", m.binning_x);
    v("binning_y", m.binning_y);
    v("roi", m.roi);
  }
};

// ---- geographic_msgs ----

template <>
struct MessageFields<GeoPoint> {
  static constexpr std::string_view ros_type = "geographic_msgs/msg/GeoPoint";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("latitude", m.latitude);
    v("longitude", m.longitude);
    v("altitude", m.altitude);
  }
};

// ---- autoware_planning_msgs ----

template <>
struct MessageFields<LaneletPrimitive> {
  static constexpr std::string_view ros_type = "autoware_planning_msgs/msg/LaneletPrimitive";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("id", m.id);
    v("primitive_type", m.primitive_type);
  }
};

template <>
struct MessageFields<LaneletSegment> {
  static constexpr std::string_view ros_type = "autoware_planning_msgs/msg/LaneletSegment";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("preferred_primitive", m.preferred_primitive);
    v("primitives", m.primitives);
  }
};

template <>
struct MessageFields<LaneletRoute> {
  static constexpr std::string_view ros_type = "autoware_planning_msgs/msg/LaneletRoute";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("header", m.header);
    v("start_pose", m.start_pose);
    v("goal_pose", m.goal_pose);
    v("segments", m.segments);
    fields::wrapped<fields::Uuid>(v, "uuid", m.uuid);
    v("allow_modification", m.allow_modification);
  }
};

template <>
struct MessageFields<RouteState> {
  static constexpr std::string_view ros_type = "autoware_planning_msgs/msg/RouteState";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    fields::constant(v, "UNKNOWN", RouteState::UNKNOWN);
    fields::constant(v, "INITIALIZING", RouteState::INITIALIZING);
    fields::constant(v, "UNSET", RouteState::UNSET);
    fields::constant(v, "ROUTING", RouteState::ROUTING);
    fields::constant(v, "SET", RouteState::SET);
    fields::constant(v, "REROUTING", RouteState::REROUTING);
    fields::constant(v, "ARRIVED", RouteState::ARRIVED);
    fields::constant(v, "ABORTED", RouteState::ABORTED);
    fields::constant(v, "INTERRUPTED", RouteState::INTERRUPTED);
    v("stamp", m.stamp);
    v("state", m.state);
  }
};

// ---- autoware_map_msgs / tier4_map_msgs ----

template <>
struct MessageFields<LaneletMapBin> {
  static constexpr std::string_view ros_type = "autoware_map_msgs/msg/LaneletMapBin";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("header", m.header);
    v("version_map_format", m.version_map_format);
    v("version_map", m.version_map);
    v("name_map", m.name_map);
    v("data", m.data);
  }
};

template <>
struct MessageFields<MapProjectorInfo> {
  static constexpr std::string_view ros_type = "autoware_map_msgs/msg/MapProjectorInfo";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions& o) {
    fields::constant(v, "LOCAL", MapProjectorInfo::LOCAL);
    fields::constant(v, "LOCAL_CARTESIAN_UTM", MapProjectorInfo::LOCAL_CARTESIAN_UTM);
    if (o.autoware >= AutowareMsgsVersion{1, 4, 0}) {  // #118, first in 1.4.0
      fields::constant(v, "LOCAL_CARTESIAN", MapProjectorInfo::LOCAL_CARTESIAN);
    }
    fields::constant(v, "MGRS", MapProjectorInfo::MGRS);
    fields::constant(v, "TRANSVERSE_MERCATOR", MapProjectorInfo::TRANSVERSE_MERCATOR);
    v("projector_type", m.projector_type);
    fields::constant(v, "WGS84", MapProjectorInfo::WGS84);
    fields::constant(v, "EGM2008", MapProjectorInfo::EGM2008);
    v("vertical_datum", m.vertical_datum);
    v("mgrs_grid", m.mgrs_grid);
    v("map_origin", m.map_origin);
    if (o.autoware.has_projector_scale_factor()) v("scale_factor", m.scale_factor);
  }
};

template <>
struct MessageFields<Tier4MapProjectorInfo> {
  static constexpr std::string_view ros_type = "tier4_map_msgs/msg/MapProjectorInfo";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    // The .msg declares no constants (its comments name "MGRS, local, etc").
    v("projector_type", m.projector_type);
    v("vertical_datum", m.vertical_datum);
    v("mgrs_grid", m.mgrs_grid);
    v("map_origin", m.map_origin);
  }
};

// ---- autoware_perception_msgs ----

template <>
struct MessageFields<TrafficLightElement> {
  static constexpr std::string_view ros_type = "autoware_perception_msgs/msg/TrafficLightElement";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    using E = TrafficLightElement;
    fields::constant(v, "UNKNOWN", E::UNKNOWN);
    fields::constant(v, "RED", E::RED);
    fields::constant(v, "AMBER", E::AMBER);
    fields::constant(v, "GREEN", E::GREEN);
    fields::constant(v, "WHITE", E::WHITE);
    fields::constant(v, "CIRCLE", E::CIRCLE);
    fields::constant(v, "LEFT_ARROW", E::LEFT_ARROW);
    fields::constant(v, "RIGHT_ARROW", E::RIGHT_ARROW);
    fields::constant(v, "UP_ARROW", E::UP_ARROW);
    fields::constant(v, "UP_LEFT_ARROW", E::UP_LEFT_ARROW);
    fields::constant(v, "UP_RIGHT_ARROW", E::UP_RIGHT_ARROW);
    fields::constant(v, "DOWN_ARROW", E::DOWN_ARROW);
    fields::constant(v, "DOWN_LEFT_ARROW", E::DOWN_LEFT_ARROW);
    fields::constant(v, "DOWN_RIGHT_ARROW", E::DOWN_RIGHT_ARROW);
    fields::constant(v, "CROSS", E::CROSS);
    fields::constant(v, "SOLID_OFF", E::SOLID_OFF);
    fields::constant(v, "SOLID_ON", E::SOLID_ON);
    fields::constant(v, "FLASHING", E::FLASHING);
    v("color", m.color);
    v("shape", m.shape);
    v("status", m.status);
    v("confidence", m.confidence);
  }
};

template <>
struct MessageFields<PredictedTrafficLightState> {
  static constexpr std::string_view ros_type = "autoware_perception_msgs/msg/PredictedTrafficLightState";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    using S = PredictedTrafficLightState;
    fields::constant(v, "INFORMATION_SOURCE_V2N", S::INFORMATION_SOURCE_V2N);
    fields::constant(v, "INFORMATION_SOURCE_V2I", S::INFORMATION_SOURCE_V2I);
    fields::constant(v, "INFORMATION_SOURCE_V2V", S::INFORMATION_SOURCE_V2V);
    fields::constant(v, "INFORMATION_SOURCE_LOCAL_PERCEPTION", S::INFORMATION_SOURCE_LOCAL_PERCEPTION);
    fields::constant(v, "INFORMATION_SOURCE_MANUAL_OVERRIDE", S::INFORMATION_SOURCE_MANUAL_OVERRIDE);
    fields::constant(v, "INFORMATION_SOURCE_SIMULATION", S::INFORMATION_SOURCE_SIMULATION);
    fields::constant(v, "INFORMATION_SOURCE_INTERNAL_ESTIMATION", S::INFORMATION_SOURCE_INTERNAL_ESTIMATION);
    v("predicted_stamp", m.predicted_stamp);
    v("simultaneous_elements", m.simultaneous_elements);
    v("reliability", m.reliability);
    v("information_source", m.information_source);
  }
};

template <>
struct MessageFields<TrafficLightGroup> {
  static constexpr std::string_view ros_type = "autoware_perception_msgs/msg/TrafficLightGroup";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions& o) {
    v("traffic_light_group_id", m.traffic_light_group_id);
    v("elements", m.elements);
    if (o.autoware.has_light_predictions()) v("predictions", m.predictions);
  }
};

template <>
struct MessageFields<TrafficLightGroupArray> {
  static constexpr std::string_view ros_type = "autoware_perception_msgs/msg/TrafficLightGroupArray";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("stamp", m.stamp);
    v("traffic_light_groups", m.traffic_light_groups);
  }
};

// ---- navee_msgs (idl/navee_msgs/msg/*.msg) ----

template <>
struct MessageFields<NaveeTaskResult> {
  static constexpr std::string_view ros_type = "navee_msgs/msg/NaveeTaskResult";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("task", m.task);
    v("planned_exit", m.planned_exit);
    v("exit_layer", m.exit_layer);
    v("label", m.label);
    v("labels", m.labels);
    v("probabilities", m.probabilities);
    v("confidence", m.confidence);
    v("fallback", m.fallback);
    v("fallback_reason", m.fallback_reason);
    v("has_roi", m.has_roi);
    v("roi", m.roi);
    v("ms", m.ms);
  }
};

template <>
struct MessageFields<NaveeFrameResult> {
  static constexpr std::string_view ros_type = "navee_msgs/msg/NaveeFrameResult";
  template <class M, class V>
  static void visit(M& m, V& v, const MessageOptions&) {
    v("header", m.header);
    v("context", m.context);
    v("next_context", m.next_context);
    v("next_distance_m", m.next_distance_m);
    v("pose_age_s", m.pose_age_s);
    v("tasks", m.tasks);
    v("deepest_exit", m.deepest_exit);
    v("late", m.late);
    v("decode_ms", m.decode_ms);
    v("preprocess_ms", m.preprocess_ms);
    v("vision_ms", m.vision_ms);
    v("prefill_ms", m.prefill_ms);
    v("tasks_ms", m.tasks_ms);
    v("total_ms", m.total_ms);
  }
};

}  // namespace navee::ros
