#pragma once
// ROS 2 messages <-> XCDR1 bytes (the payload of a DDS sample or of a rosbag2 message), and the type facts a
// DDS participant or a bag writer needs: the ROS type name, the DDS type name, and the ros2msg definition
// text an MCAP schema carries. One field list per message (fields.hpp) serves all of them.
//
//   std::vector<uint8_t> bytes = encode(odometry);
//   Odometry back = decode<Odometry>(bytes, "rt/localization/kinematic_state sample");
//
// The Autoware message layouts are pinned to autoware_msgs 1.12.0; MessageOptions::autoware selects an older
// release where a field was added since (docs/ros-messages.md lists the switches).

#include <navee/ros/messages.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

namespace navee::ros {

// A release of autoware_msgs (github.com/autowarefoundation/autoware_msgs tags), compared field by field.
struct AutowareMsgsVersion {
  int major = 1;
  int minor = 12;
  int patch = 0;

  // "1.12.0" (also "1.12", "v1.12.0"); throws navee::Error naming the text and the expected form.
  static AutowareMsgsVersion parse(std::string_view text);
  std::string str() const;

  // autoware_map_msgs/MapProjectorInfo.scale_factor (#121, first in 1.5.0).
  bool has_projector_scale_factor() const { return *this >= AutowareMsgsVersion{1, 5, 0}; }
  // autoware_perception_msgs/TrafficLightGroup.predictions (#134, first in 1.8.0).
  bool has_light_predictions() const { return *this >= AutowareMsgsVersion{1, 8, 0}; }

  auto operator<=>(const AutowareMsgsVersion&) const = default;
};

struct MessageOptions {
  AutowareMsgsVersion autoware{1, 12, 0};
};

// Every message type the codec handles, in no particular order (tests and the fuzzer iterate it).
using MessageTypes =
    std::tuple<Time, Duration, Header, Point, Quaternion, Pose, Vector3, Twist, PoseWithCovariance,
               TwistWithCovariance, Odometry, Image, CompressedImage, RegionOfInterest, CameraInfo, LaneletPrimitive,
               LaneletSegment, LaneletRoute, RouteState, LaneletMapBin, GeoPoint, MapProjectorInfo,
               Tier4MapProjectorInfo, TrafficLightElement, PredictedTrafficLightState, TrafficLightGroup,
               TrafficLightGroupArray, NaveeTaskResult, NaveeFrameResult>;

namespace detail {
template <class T, class Tuple>
struct in_tuple;
template <class T, class... Ts>
struct in_tuple<T, std::tuple<Ts...>> : std::bool_constant<(std::is_same_v<T, Ts> || ...)> {};
}  // namespace detail

template <class T>
concept Message = detail::in_tuple<T, MessageTypes>::value;

// ---- encode: the XCDR1 little-endian message, header included, padded to 4 bytes ----
std::vector<uint8_t> encode(const Time& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const Duration& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const Header& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const Point& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const Quaternion& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const Pose& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const Vector3& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const Twist& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const PoseWithCovariance& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const TwistWithCovariance& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const Odometry& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const Image& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const CompressedImage& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const RegionOfInterest& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const CameraInfo& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const LaneletPrimitive& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const LaneletSegment& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const LaneletRoute& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const RouteState& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const LaneletMapBin& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const GeoPoint& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const MapProjectorInfo& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const Tier4MapProjectorInfo& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const TrafficLightElement& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const PredictedTrafficLightState& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const TrafficLightGroup& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const TrafficLightGroupArray& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const NaveeTaskResult& message, const MessageOptions& options = {});
std::vector<uint8_t> encode(const NaveeFrameResult& message, const MessageOptions& options = {});

// ---- decode: CDR_LE or CDR_BE ----
// source names the bytes in errors ("rt/localization/kinematic_state sample", "bag.db3 message 17"). Every
// read is bounds-checked; a malformed message throws navee::Error naming the source, the field path, the
// byte offset and what was expected. Bytes after the last field are accepted and ignored, as rmw_cyclonedds
// does (the 4-byte padding, and whatever a newer publisher appended).
template <Message T>
T decode(std::span<const uint8_t> bytes, std::string_view source, const MessageOptions& options = {});

// ---- type facts ----
// "nav_msgs/msg/Odometry"
template <Message T>
std::string_view ros_type_name();
// "nav_msgs::msg::dds_::Odometry_" (the DDS topic type rmw_cyclonedds registers)
std::string dds_type_name(std::string_view ros_type_name);
template <Message T>
std::string dds_type_name() {
  return dds_type_name(ros_type_name<T>());
}
// The complete ros2msg definition rosbag2 stores for the type (MCAP schema, encoding "ros2msg"): the type's
// own fields (and constants), then for each type it depends on, once, a line of 80 '=', "MSG: pkg/Type" and
// that type's fields - in the order rosbag2's LocalMessageDefinitionSource writes them (dependencies
// sorted by name, depth first). Comments of the upstream .msg files are not reproduced. Fields that the
// options' Autoware release lacks are left out.
template <Message T>
std::string message_definition(const MessageOptions& options = {});

}  // namespace navee::ros
