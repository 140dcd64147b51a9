#pragma once
// The message values the ROS codec tests share, written once: one non-trivial value per message type (odd
// string lengths so that alignment matters, empty and long sequences), and the Autoware types again for the
// older releases whose layout differs. Each case can encode itself with navee's codec, with the tests' own
// big-endian writer (a second, independent implementation of the XCDR1 rules), turn itself into JSON (the
// form tests/ros/foxglove_cdr.mjs and data/foxglove_golden.json use), and decode bytes back for comparison.
//
// JSON form: field names as in ROS; int64/uint64 as decimal strings (JavaScript numbers lose precision
// past 2^53); a non-finite float as "NaN", "Infinity" or "-Infinity"; uint8[] as an array of numbers.

#include <navee/ros/codec.hpp>
#include <navee/ros/fields.hpp>
#include <navee/ros/type_traits.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace navee::ros::test {

// ---- generic helpers over the field lists ----

template <class X>
nlohmann::json to_json(const X& value, const MessageOptions& options);

struct JsonVisitor {
  nlohmann::json& out;
  const MessageOptions& options;
  template <class X>
  void operator()(std::string_view name, const X& value) {
    out[std::string(name)] = to_json(value, options);
  }
  // A one-field message flattened into its parent (LaneletRoute::uuid) is still nested in ROS's JSON.
  template <class W, class X>
  void wrapped(std::string_view name, const X& value) {
    out[std::string(name)] = nlohmann::json{{std::string(W::field), to_json(value, options)}};
  }
};

template <class X>
nlohmann::json to_json(const X& value, const MessageOptions& options) {
  if constexpr (std::is_same_v<X, bool>) {
    return value;
  } else if constexpr (std::is_floating_point_v<X>) {
    if (std::isnan(value)) return "NaN";
    if (std::isinf(value)) return value > 0 ? "Infinity" : "-Infinity";
    return static_cast<double>(value);
  } else if constexpr (std::is_integral_v<X> && sizeof(X) == 8) {
    return std::to_string(value);
  } else if constexpr (std::is_integral_v<X>) {
    return static_cast<int64_t>(value);
  } else if constexpr (std::is_same_v<X, std::string>) {
    return value;
  } else if constexpr (is_vector<X>::value || is_array<X>::value) {
    nlohmann::json array = nlohmann::json::array();
    for (const auto& e : value) array.push_back(to_json(e, options));
    return array;
  } else {
    nlohmann::json object = nlohmann::json::object();
    JsonVisitor visitor{object, options};
    MessageFields<X>::visit(value, visitor, options);
    return object;
  }
}

// Big-endian XCDR1 (CDR_BE), element by element: the tests' own writer, independent of CdrWriter.
struct BigEndianWriter {
  const MessageOptions& options;
  std::vector<uint8_t> out{0x00, 0x00, 0x00, 0x00};

  void align(size_t alignment) {
    while ((out.size() - 4) % alignment != 0) out.push_back(0);
  }
  template <class X>
  void primitive(X value) {
    align(sizeof(X));
    unsigned char raw[sizeof(X)];
    std::memcpy(raw, &value, sizeof(X));
    if (std::endian::native == std::endian::little) {
      for (size_t i = sizeof(X); i-- > 0;) out.push_back(raw[i]);
    } else {
      for (size_t i = 0; i < sizeof(X); ++i) out.push_back(raw[i]);
    }
  }
  template <class X>
  void operator()(std::string_view, const X& value) {
    put(value);
  }
  template <class X>
  void put(const X& value) {
    if constexpr (std::is_same_v<X, bool>) {
      out.push_back(value ? 1 : 0);
    } else if constexpr (std::is_arithmetic_v<X>) {
      primitive(value);
    } else if constexpr (std::is_same_v<X, std::string>) {
      primitive(static_cast<uint32_t>(value.size() + 1));
      out.insert(out.end(), value.begin(), value.end());
      out.push_back(0);
    } else if constexpr (is_vector<X>::value) {
      primitive(static_cast<uint32_t>(value.size()));
      for (const auto& e : value) put(e);
    } else if constexpr (is_array<X>::value) {
      for (const auto& e : value) put(e);
    } else {
      MessageFields<X>::visit(value, *this, options);
    }
  }
};

template <class T>
std::vector<uint8_t> encode_big_endian(const T& message, const MessageOptions& options = {}) {
  BigEndianWriter writer{options};
  writer.put(message);
  writer.out.resize((writer.out.size() + 3) / 4 * 4, 0);
  return writer.out;
}

inline std::string to_hex(std::span<const uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(bytes.size() * 2);
  for (const uint8_t b : bytes) {
    out += kDigits[b >> 4];
    out += kDigits[b & 15];
  }
  return out;
}

inline std::vector<uint8_t> from_hex(std::string_view hex) {
  std::vector<uint8_t> out;
  auto digit = [](char c) { return c <= '9' ? c - '0' : c - 'a' + 10; };
  for (size_t i = 0; i + 1 < hex.size(); i += 2) out.push_back(static_cast<uint8_t>(digit(hex[i]) << 4 | digit(hex[i + 1])));
  return out;
}

// ---- one case ----

struct CdrCase {
  std::string name;      // "Odometry", "TrafficLightGroupArray@1.7.0", ...
  std::string ros_type;  // "nav_msgs/msg/Odometry"
  MessageOptions options;
  std::string definition;  // navee's ros2msg text for the type and options
  std::function<std::vector<uint8_t>()> encode;
  std::function<std::vector<uint8_t>()> encode_big_endian;
  std::function<nlohmann::json()> json;
  // Decodes bytes as this case's type (with its options) and returns the result as JSON, re-encoded bytes.
  std::function<std::pair<nlohmann::json, std::vector<uint8_t>>(std::span<const uint8_t>)> decode;
};

template <Message T>
CdrCase make_case(std::string name, T value, MessageOptions options = {}) {
  CdrCase c;
  c.name = std::move(name);
  c.ros_type = std::string(ros_type_name<T>());
  c.options = options;
  c.definition = message_definition<T>(options);
  c.encode = [value, options] { return navee::ros::encode(value, options); };
  c.encode_big_endian = [value, options] { return test::encode_big_endian(value, options); };
  c.json = [value, options] { return to_json(value, options); };
  c.decode = [options, name = c.name](std::span<const uint8_t> bytes) {
    const T back = navee::ros::decode<T>(bytes, name, options);
    return std::pair{to_json(back, options), navee::ros::encode(back, options)};
  };
  return c;
}

// ---- the values ----

inline Header sample_header(int32_t sec, std::string frame) {
  return Header{Time{sec, 500'000'001U}, std::move(frame)};
}

inline Pose sample_pose(double base) {
  return Pose{Point{base + 0.25, base - 1.5, base * 0.001}, Quaternion{0.0, 0.0, 0.38268343236509, 0.92387953251129}};
}

inline Odometry sample_odometry() {
  Odometry m;
  m.header = sample_header(1'700'000'123, "map");
  m.child_frame_id = "base_link";
  m.pose.pose = sample_pose(81234.5);
  m.twist.twist = Twist{Vector3{8.3, -0.02, 0.0}, Vector3{0.0, 0.0, 0.071}};
  for (size_t i = 0; i < 36; ++i) {
    m.pose.covariance[i] = i % 7 == 0 ? 0.01 * double(i + 1) : 0.0;
    m.twist.covariance[i] = i % 7 == 0 ? -0.5 * double(i) : 1e-9 * double(i);
  }
  return m;
}

inline LaneletRoute sample_route() {
  LaneletRoute m;
  m.header = sample_header(1'700'000'200, "map");
  m.start_pose = sample_pose(100.0);
  m.goal_pose = sample_pose(-250.0);
  m.segments = {
      LaneletSegment{LaneletPrimitive{1001, "lane"}, {LaneletPrimitive{1001, "lane"}, LaneletPrimitive{1002, "lane"}}},
      LaneletSegment{LaneletPrimitive{2001, "lane"}, {}},  // an empty sequence mid-message
      LaneletSegment{LaneletPrimitive{9007199254740993LL, "crosswalk"}, {LaneletPrimitive{-3, "x"}}},
  };
  for (size_t i = 0; i < 16; ++i) m.uuid[i] = static_cast<uint8_t>(0xa0 + i * 7);
  m.allow_modification = true;
  return m;
}

inline TrafficLightGroupArray sample_lights(bool with_predictions) {
  using E = TrafficLightElement;
  TrafficLightGroupArray m;
  m.stamp = Time{1'700'000'300, 42};
  TrafficLightGroup a;
  a.traffic_light_group_id = 4242;
  a.elements = {E{E::RED, E::CIRCLE, E::SOLID_ON, 0.875f}, E{E::GREEN, E::RIGHT_ARROW, E::FLASHING, 0.5f}};
  if (with_predictions) {
    a.predictions = {PredictedTrafficLightState{Time{1'700'000'305, 0}, {E{E::GREEN, E::CIRCLE, E::SOLID_ON, 1.0f}},
                                                0.75f, std::string(PredictedTrafficLightState::INFORMATION_SOURCE_V2I)},
                     PredictedTrafficLightState{Time{1'700'000'340, 7}, {}, 0.25f, "SIMULATION"}};
  }
  TrafficLightGroup b;
  b.traffic_light_group_id = -1;
  m.traffic_light_groups = {a, b};
  return m;
}

inline NaveeFrameResult sample_frame_result() {
  NaveeFrameResult m;
  m.header = sample_header(1'700'000'400, "camera6/camera_link");
  m.context = "intersection_approach";
  m.next_context = "intersection";
  m.next_distance_m = 37.5f;
  m.pose_age_s = 0.0125f;
  NaveeTaskResult light;
  light.task = "traffic_light_state";
  light.planned_exit = 12;
  light.exit_layer = 16;
  light.label = "red";
  light.labels = {"red", "amber", "green", "off"};
  light.probabilities = {0.61f, 0.2f, 0.09f, 0.1f};
  light.confidence = 0.61f;
  light.fallback = "low_confidence";
  light.fallback_reason = "top probability 0.52 < tau 0.6 at exit 12";
  light.has_roi = true;
  light.roi = RegionOfInterest{412, 88, 44, 18, false};
  light.ms = 21.25f;
  NaveeTaskResult ped;
  ped.task = "pedestrian";
  ped.planned_exit = 8;
  ped.exit_layer = 8;
  ped.label = "";
  ped.confidence = 0.0f;
  ped.fallback = "no_roi";
  ped.ms = 0.0f;
  m.tasks = {light, ped};
  m.deepest_exit = 16;
  m.late = true;
  m.decode_ms = 3.5f;
  m.preprocess_ms = 1.25f;
  m.vision_ms = 40.0f;
  m.prefill_ms = 12.5f;
  m.tasks_ms = 21.25f;
  m.total_ms = 78.75f;
  return m;
}

inline std::vector<CdrCase> all_cases() {
  const MessageOptions v1_7{AutowareMsgsVersion{1, 7, 0}};
  const MessageOptions v1_4{AutowareMsgsVersion{1, 4, 0}};
  std::vector<CdrCase> cases;

  cases.push_back(make_case("Time", Time{1'700'000'000, 123'456'789}));
  cases.push_back(make_case("Duration", Duration{-3, 999'999'999}));
  cases.push_back(make_case("Header", sample_header(1, "base_link")));
  cases.push_back(make_case("Header.empty_frame", Header{}));
  cases.push_back(make_case("Point", Point{1.5, -2.25, 1e300}));
  cases.push_back(make_case("Quaternion", Quaternion{0.1, 0.2, 0.3, 0.9}));
  cases.push_back(make_case("Pose", sample_pose(12.0)));
  cases.push_back(make_case("Vector3", Vector3{-0.0, 3.0, 7.25}));
  cases.push_back(make_case("Twist", Twist{Vector3{1, 2, 3}, Vector3{-4, -5, -6}}));
  cases.push_back(make_case("PoseWithCovariance", sample_odometry().pose));
  cases.push_back(make_case("TwistWithCovariance", sample_odometry().twist));
  cases.push_back(make_case("Odometry", sample_odometry()));

  Image image;
  image.header = sample_header(1'700'000'010, "camera6/camera_optical_link");
  image.height = 2;
  image.width = 3;
  image.encoding = "rgb8";
  image.is_bigendian = 0;
  image.step = 9;
  for (int i = 0; i < 18; ++i) image.data.push_back(static_cast<uint8_t>(i * 13));
  cases.push_back(make_case("Image", image));
  Image empty_image;
  empty_image.encoding = "mono16";
  empty_image.is_bigendian = 1;
  cases.push_back(make_case("Image.empty", empty_image));

  CompressedImage jpeg;
  jpeg.header = sample_header(1'700'000'011, "camera7");
  jpeg.format = "rgb8; jpeg compressed bgr8";
  jpeg.data.resize(1001);
  for (size_t i = 0; i < jpeg.data.size(); ++i) jpeg.data[i] = static_cast<uint8_t>((i * 31 + 7) & 0xff);
  jpeg.data[0] = 0xff;
  jpeg.data[1] = 0xd8;
  cases.push_back(make_case("CompressedImage", jpeg));

  cases.push_back(make_case("RegionOfInterest", RegionOfInterest{10, 20, 30, 40, true}));

  CameraInfo info;
  info.header = sample_header(1'700'000'012, "camera6/camera_optical_link");
  info.height = 1080;
  info.width = 1920;
  info.distortion_model = "plumb_bob";
  info.d = {-0.3, 0.12, 0.001, -0.0005, 0.0};
  info.k = {1000.5, 0, 960, 0, 1001.25, 540, 0, 0, 1};
  info.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.p = {1000.5, 0, 960, 0, 0, 1001.25, 540, 0, 0, 0, 1, 0};
  info.binning_x = 1;
  info.binning_y = 2;
  info.roi = RegionOfInterest{0, 0, 0, 0, false};
  cases.push_back(make_case("CameraInfo", info));
  CameraInfo no_distortion = info;
  no_distortion.distortion_model = "rational_polynomial";  // 19 chars: d's count lands off the 8-byte grid
  no_distortion.d.clear();
  cases.push_back(make_case("CameraInfo.empty_d", no_distortion));

  cases.push_back(make_case("LaneletPrimitive", LaneletPrimitive{-9'223'372'036'854'775'807LL - 1, "lane"}));
  cases.push_back(make_case("LaneletSegment", sample_route().segments[0]));
  cases.push_back(make_case("LaneletRoute", sample_route()));
  cases.push_back(make_case("RouteState", RouteState{Time{5, 6}, RouteState::SET}));

  LaneletMapBin map;
  map.header = sample_header(1'700'000'000, "map");
  map.version_map_format = "1.1.1";
  map.version_map = "1.0.0";
  map.name_map = "";
  for (int i = 0; i < 37; ++i) map.data.push_back(static_cast<uint8_t>(255 - i));
  cases.push_back(make_case("LaneletMapBin", map));

  cases.push_back(make_case("GeoPoint", GeoPoint{35.681236, 139.767125, 0.0}));
  MapProjectorInfo projector{std::string(MapProjectorInfo::MGRS), std::string(MapProjectorInfo::WGS84), "54SUE",
                             GeoPoint{35.6, 139.7, 0.0}, 0.9996f};
  cases.push_back(make_case("MapProjectorInfo", projector));
  MapProjectorInfo old_projector = projector;
  old_projector.scale_factor = 1.0f;  // not on the wire before 1.5.0: decodes to the default
  cases.push_back(make_case("MapProjectorInfo@1.4.0", old_projector, v1_4));
  cases.push_back(make_case("Tier4MapProjectorInfo",
                            Tier4MapProjectorInfo{"local", "WGS84", "", GeoPoint{-33.5, 151.25, 12.0}}));

  using E = TrafficLightElement;
  cases.push_back(make_case("TrafficLightElement", E{E::AMBER, E::UP_LEFT_ARROW, E::SOLID_ON, 0.33f}));
  cases.push_back(make_case("PredictedTrafficLightState", sample_lights(true).traffic_light_groups[0].predictions[0]));
  cases.push_back(make_case("TrafficLightGroup", sample_lights(true).traffic_light_groups[0]));
  cases.push_back(make_case("TrafficLightGroup@1.7.0", sample_lights(false).traffic_light_groups[0], v1_7));
  cases.push_back(make_case("TrafficLightGroupArray", sample_lights(true)));
  cases.push_back(make_case("TrafficLightGroupArray.no_predictions", sample_lights(false)));
  cases.push_back(make_case("TrafficLightGroupArray@1.7.0", sample_lights(false), v1_7));
  cases.push_back(make_case("TrafficLightGroupArray.empty", TrafficLightGroupArray{}));

  cases.push_back(make_case("NaveeTaskResult", sample_frame_result().tasks[0]));
  cases.push_back(make_case("NaveeFrameResult", sample_frame_result()));
  NaveeFrameResult idle;  // NaN distance and pose age, no tasks
  idle.header = sample_header(1'700'000'401, "camera6/camera_link");
  idle.context = "cruise";
  cases.push_back(make_case("NaveeFrameResult.idle", idle));
  return cases;
}

}  // namespace navee::ros::test
