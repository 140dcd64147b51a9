#pragma once
// The ROS 2 messages navee reads from and writes to Autoware, as plain value types with the ROS field names
// (builtin_interfaces, std_msgs, geometry_msgs, nav_msgs, sensor_msgs, geographic_msgs, the Autoware
// map/planning/perception messages of autoware_msgs 1.12.0, and navee's own navee_msgs results).
// Field order is the wire order; include/navee/ros/fields.hpp lists each struct's fields once and
// include/navee/ros/codec.hpp turns them into XCDR1 bytes and back (docs/ros-messages.md).
//
// Constants keep their ROS spelling (TrafficLightElement::RED) so code reads like the .msg files.
// operator== compares field by field; a NaN float makes two otherwise equal messages unequal.

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace navee::ros {

// builtin_interfaces/msg/Time: seconds and nanoseconds since the epoch of the publisher's clock,
// nanosec in [0, 1e9).
struct Time {
  int32_t sec = 0;
  uint32_t nanosec = 0;

  int64_t to_ns() const { return int64_t{sec} * 1'000'000'000 + int64_t{nanosec}; }
  double to_seconds() const { return double(sec) + double(nanosec) * 1e-9; }
  // Negative times round towards minus infinity (sec = -1, nanosec = 999999999 for -1 ns), as rclcpp does.
  // Throws navee::Error when the seconds do not fit int32.
  static Time from_ns(int64_t ns);
  bool operator==(const Time&) const = default;
};

// builtin_interfaces/msg/Duration: same layout as Time.
struct Duration {
  int32_t sec = 0;
  uint32_t nanosec = 0;

  int64_t to_ns() const { return int64_t{sec} * 1'000'000'000 + int64_t{nanosec}; }
  double to_seconds() const { return double(sec) + double(nanosec) * 1e-9; }
  static Duration from_ns(int64_t ns);
  bool operator==(const Duration&) const = default;
};

// std_msgs/msg/Header
struct Header {
  Time stamp;
  std::string frame_id;
  bool operator==(const Header&) const = default;
};

// geometry_msgs/msg/Point
struct Point {
  double x = 0, y = 0, z = 0;
  bool operator==(const Point&) const = default;
};

// geometry_msgs/msg/Quaternion: the identity by default (w = 1), as the .msg declares.
struct Quaternion {
  double x = 0, y = 0, z = 0, w = 1;
  bool operator==(const Quaternion&) const = default;
};

// geometry_msgs/msg/Pose
struct Pose {
  Point position;
  Quaternion orientation;
  bool operator==(const Pose&) const = default;
};

// geometry_msgs/msg/Vector3
struct Vector3 {
  double x = 0, y = 0, z = 0;
  bool operator==(const Vector3&) const = default;
};

// geometry_msgs/msg/Twist
struct Twist {
  Vector3 linear;
  Vector3 angular;
  bool operator==(const Twist&) const = default;
};

// geometry_msgs/msg/PoseWithCovariance: row-major 6x6 over (x, y, z, rot x, rot y, rot z).
struct PoseWithCovariance {
  Pose pose;
  std::array<double, 36> covariance{};
  bool operator==(const PoseWithCovariance&) const = default;
};

// geometry_msgs/msg/TwistWithCovariance
struct TwistWithCovariance {
  Twist twist;
  std::array<double, 36> covariance{};
  bool operator==(const TwistWithCovariance&) const = default;
};

// nav_msgs/msg/Odometry: Autoware's /localization/kinematic_state (pose in header.frame_id, twist in
// child_frame_id).
struct Odometry {
  Header header;
  std::string child_frame_id;
  PoseWithCovariance pose;
  TwistWithCovariance twist;
  bool operator==(const Odometry&) const = default;
};

// sensor_msgs/msg/Image
struct Image {
  Header header;
  uint32_t height = 0;
  uint32_t width = 0;
  std::string encoding;  // "rgb8", "bgr8", "mono8", ...
  uint8_t is_bigendian = 0;
  uint32_t step = 0;  // bytes per row
  std::vector<uint8_t> data;
  bool operator==(const Image&) const = default;
};

// sensor_msgs/msg/CompressedImage: format "<raw encoding>; jpeg compressed <bgr8|rgb8>" (or legacy "jpeg").
struct CompressedImage {
  Header header;
  std::string format;
  std::vector<uint8_t> data;
  bool operator==(const CompressedImage&) const = default;
};

// sensor_msgs/msg/RegionOfInterest
struct RegionOfInterest {
  uint32_t x_offset = 0;
  uint32_t y_offset = 0;
  uint32_t height = 0;
  uint32_t width = 0;
  bool do_rectify = false;
  bool operator==(const RegionOfInterest&) const = default;
};

// sensor_msgs/msg/CameraInfo
struct CameraInfo {
  Header header;
  uint32_t height = 0;
  uint32_t width = 0;
  std::string distortion_model;  // "plumb_bob", "rational_polynomial", "equidistant"
  std::vector<double> d;
  std::array<double, 9> k{};   // intrinsics, row-major 3x3
  std::array<double, 9> r{};   // rectification, row-major 3x3
  std::array<double, 12> p{};  // projection, row-major 3x4
  uint32_t binning_x = 0;
  uint32_t binning_y = 0;
  RegionOfInterest roi;
  bool operator==(const CameraInfo&) const = default;
};

// autoware_planning_msgs/msg/LaneletPrimitive
struct LaneletPrimitive {
  int64_t id = 0;              // Lanelet2 lanelet id (= OSM relation id)
  std::string primitive_type;  // "lane"
  bool operator==(const LaneletPrimitive&) const = default;
};

// autoware_planning_msgs/msg/LaneletSegment: the lane to follow and its lane-changeable neighbours
// (the preferred one included).
struct LaneletSegment {
  LaneletPrimitive preferred_primitive;
  std::vector<LaneletPrimitive> primitives;
  bool operator==(const LaneletSegment&) const = default;
};

// autoware_planning_msgs/msg/LaneletRoute. uuid is unique_identifier_msgs/UUID on the wire (uint8[16], no
// prefix); it is flattened to its one field here.
struct LaneletRoute {
  Header header;
  Pose start_pose;
  Pose goal_pose;
  std::vector<LaneletSegment> segments;
  std::array<uint8_t, 16> uuid{};
  bool allow_modification = false;
  bool operator==(const LaneletRoute&) const = default;
};

// autoware_planning_msgs/msg/RouteState
struct RouteState {
  static constexpr uint8_t UNKNOWN = 0;
  static constexpr uint8_t INITIALIZING = 1;
  static constexpr uint8_t UNSET = 2;
  static constexpr uint8_t ROUTING = 3;
  static constexpr uint8_t SET = 4;
  static constexpr uint8_t REROUTING = 5;
  static constexpr uint8_t ARRIVED = 6;
  static constexpr uint8_t ABORTED = 7;
  static constexpr uint8_t INTERRUPTED = 8;

  Time stamp;
  uint8_t state = UNKNOWN;
  bool operator==(const RouteState&) const = default;
};

// autoware_map_msgs/msg/LaneletMapBin: data is a Boost binary archive of a Lanelet2 map (not decoded by
// navee; read the same lanelet2_map.osm instead).
struct LaneletMapBin {
  Header header;
  std::string version_map_format;
  std::string version_map;
  std::string name_map;
  std::vector<uint8_t> data;
  bool operator==(const LaneletMapBin&) const = default;
};

// geographic_msgs/msg/GeoPoint: WGS84 degrees and metres.
struct GeoPoint {
  double latitude = 0;
  double longitude = 0;
  double altitude = 0;
  bool operator==(const GeoPoint&) const = default;
};

// autoware_map_msgs/msg/MapProjectorInfo. scale_factor is on the wire from autoware_msgs 1.5.0 on
// (AutowareMsgsVersion::has_projector_scale_factor); decoding an older message leaves it at 1.
struct MapProjectorInfo {
  static constexpr std::string_view LOCAL = "Local";
  static constexpr std::string_view LOCAL_CARTESIAN_UTM = "LocalCartesianUTM";
  static constexpr std::string_view LOCAL_CARTESIAN = "LocalCartesian";
  static constexpr std::string_view MGRS = "MGRS";
  static constexpr std::string_view TRANSVERSE_MERCATOR = "TransverseMercator";
  static constexpr std::string_view WGS84 = "WGS84";
  static constexpr std::string_view EGM2008 = "EGM2008";

  std::string projector_type;
  std::string vertical_datum;
  std::string mgrs_grid;  // MGRS only
  GeoPoint map_origin;
  float scale_factor = 1.0f;
  bool operator==(const MapProjectorInfo&) const = default;
};

// tier4_map_msgs/msg/MapProjectorInfo: what Autoware published on /map/map_projector_info before
// autoware_map_msgs had the type (2024 and older). Same first four fields, no scale_factor, a different
// DDS type name, no constants in the .msg, and the local projector spelled "local".
struct Tier4MapProjectorInfo {
  static constexpr std::string_view LOCAL = "local";  // not in the .msg: the value Autoware's loader used

  std::string projector_type;
  std::string vertical_datum;
  std::string mgrs_grid;
  GeoPoint map_origin;
  bool operator==(const Tier4MapProjectorInfo&) const = default;
};

// autoware_perception_msgs/msg/TrafficLightElement (1.12.0 numbering: each of color, shape and status
// counts from 1, 0 = UNKNOWN for all three).
struct TrafficLightElement {
  static constexpr uint8_t UNKNOWN = 0;
  // color
  static constexpr uint8_t RED = 1;
  static constexpr uint8_t AMBER = 2;
  static constexpr uint8_t GREEN = 3;
  static constexpr uint8_t WHITE = 4;
  // shape
  static constexpr uint8_t CIRCLE = 1;
  static constexpr uint8_t LEFT_ARROW = 2;
  static constexpr uint8_t RIGHT_ARROW = 3;
  static constexpr uint8_t UP_ARROW = 4;
  static constexpr uint8_t UP_LEFT_ARROW = 5;
  static constexpr uint8_t UP_RIGHT_ARROW = 6;
  static constexpr uint8_t DOWN_ARROW = 7;
  static constexpr uint8_t DOWN_LEFT_ARROW = 8;
  static constexpr uint8_t DOWN_RIGHT_ARROW = 9;
  static constexpr uint8_t CROSS = 10;
  // status
  static constexpr uint8_t SOLID_OFF = 1;
  static constexpr uint8_t SOLID_ON = 2;
  static constexpr uint8_t FLASHING = 3;

  uint8_t color = UNKNOWN;
  uint8_t shape = UNKNOWN;
  uint8_t status = UNKNOWN;
  float confidence = 0.0f;  // 0..1
  bool operator==(const TrafficLightElement&) const = default;
};

// autoware_perception_msgs/msg/PredictedTrafficLightState (autoware_msgs 1.8.0 and later).
struct PredictedTrafficLightState {
  static constexpr std::string_view INFORMATION_SOURCE_V2N = "V2N";
  static constexpr std::string_view INFORMATION_SOURCE_V2I = "V2I";
  static constexpr std::string_view INFORMATION_SOURCE_V2V = "V2V";
  static constexpr std::string_view INFORMATION_SOURCE_LOCAL_PERCEPTION = "LOCAL_PERCEPTION";
  static constexpr std::string_view INFORMATION_SOURCE_MANUAL_OVERRIDE = "MANUAL_OVERRIDE";
  static constexpr std::string_view INFORMATION_SOURCE_SIMULATION = "SIMULATION";
  static constexpr std::string_view INFORMATION_SOURCE_INTERNAL_ESTIMATION = "INTERNAL_ESTIMATION";

  Time predicted_stamp;
  std::vector<TrafficLightElement> simultaneous_elements;
  float reliability = 0.0f;
  std::string information_source;
  bool operator==(const PredictedTrafficLightState&) const = default;
};

// autoware_perception_msgs/msg/TrafficLightGroup: the group id is the Lanelet2 traffic-light regulatory
// element id. predictions is on the wire from autoware_msgs 1.8.0 on (has_light_predictions); decoding an
// older message leaves it empty, encoding for an older release drops it.
struct TrafficLightGroup {
  int64_t traffic_light_group_id = 0;
  std::vector<TrafficLightElement> elements;
  std::vector<PredictedTrafficLightState> predictions;
  bool operator==(const TrafficLightGroup&) const = default;
};

// autoware_perception_msgs/msg/TrafficLightGroupArray
struct TrafficLightGroupArray {
  Time stamp;
  std::vector<TrafficLightGroup> traffic_light_groups;
  bool operator==(const TrafficLightGroupArray&) const = default;
};

// navee_msgs/msg/NaveeTaskResult: one task of one frame (idl/navee_msgs/msg/NaveeTaskResult.msg); the
// fields of navee::runtime::TaskResult with the probabilities as two parallel sequences.
struct NaveeTaskResult {
  std::string task;
  int32_t planned_exit = 0;
  int32_t exit_layer = 0;
  std::string label;
  std::vector<std::string> labels;
  std::vector<float> probabilities;  // parallel to labels
  float confidence = 0.0f;
  std::string fallback;
  std::string fallback_reason;
  bool has_roi = false;
  RegionOfInterest roi;  // meaningful when has_roi
  float ms = 0.0f;
  bool operator==(const NaveeTaskResult&) const = default;
};

// navee_msgs/msg/NaveeFrameResult: what navee publishes per camera frame
// (idl/navee_msgs/msg/NaveeFrameResult.msg).
struct NaveeFrameResult {
  Header header;  // stamp = the camera frame's stamp
  std::string context;
  std::string next_context;
  float next_distance_m = std::numeric_limits<float>::quiet_NaN();  // NaN when there is no next context
  float pose_age_s = std::numeric_limits<float>::quiet_NaN();       // NaN when there is no pose
  std::vector<NaveeTaskResult> tasks;
  int32_t deepest_exit = 0;
  bool late = false;
  float decode_ms = 0.0f;
  float preprocess_ms = 0.0f;
  float vision_ms = 0.0f;
  float prefill_ms = 0.0f;
  float tasks_ms = 0.0f;
  float total_ms = 0.0f;
  bool operator==(const NaveeFrameResult&) const = default;
};

}  // namespace navee::ros
