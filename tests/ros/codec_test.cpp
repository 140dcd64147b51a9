// The message codec through its public API: hand-computed golden bytes (Header, Odometry, LaneletRoute,
// TrafficLightGroupArray with and without predictions), round trips of every type, big-endian input, every
// truncation of every case, malformed lengths, strings, bools and headers with the field named, the
// autoware_msgs release switch, the type names and the ros2msg definitions.

#include <navee/ros/codec.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "ros/cdr_cases.hpp"
#include "support/error_text.hpp"

namespace {

using namespace navee::ros;
using navee::test::error_of;
using navee::ros::test::all_cases;
using navee::ros::test::CdrCase;
using navee::ros::test::to_json;

// "0a000000 1400" -> bytes; spaces and '|' are ignored.
std::vector<uint8_t> hex(std::string_view text) {
  std::string digits;
  for (const char c : text)
    if (c != ' ' && c != '|' && c != '\n') digits += c;
  return navee::ros::test::from_hex(digits);
}
std::vector<uint8_t> operator+(std::vector<uint8_t> a, const std::vector<uint8_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
std::vector<uint8_t> zeros(size_t n) { return std::vector<uint8_t>(n, 0); }
const std::vector<uint8_t> kOne = hex("000000000000f03f");  // 1.0 LE
const std::vector<uint8_t> kTwo = hex("0000000000000040");  // 2.0 LE

// ---- hand-computed golden bytes ----

TEST(CdrGolden, HeaderFromTheResearchNote) {
  // docs/research/autoware-dds.md 3.2: std_msgs/Header{stamp{1,2}, frame_id "map"}.
  const Header h{Time{1, 2}, "map"};
  const auto expected = hex("00010000 | 01000000 | 02000000 | 04000000 | 6d617000");
  EXPECT_EQ(encode(h), expected);
  EXPECT_EQ(decode<Header>(expected, "golden"), h);
}

TEST(CdrGolden, Odometry) {
  Odometry m;
  m.header = Header{Time{10, 20}, "odom"};
  m.child_frame_id = "base_link";
  m.pose.pose.position = Point{1, 2, 3};
  m.pose.covariance[0] = 0.5;
  m.twist.twist.linear.x = 4.0;
  m.twist.twist.angular.z = 0.25;
  m.twist.covariance[35] = 2.0;
  const auto expected = hex("00010000") +
                        hex("0a000000 14000000") +              // body 0: stamp
                        hex("05000000 6f646f6d00 000000") +     // body 8: "odom" + NUL, pad to 20
                        hex("0a000000 626173655f6c696e6b00") +  // body 20: "base_link" + NUL (ends at 34)
                        zeros(6) +                              // pad to 40 for the first float64
                        kOne + kTwo + hex("0000000000000840") +  // position (1, 2, 3)
                        zeros(24) + kOne +                       // orientation (0, 0, 0, 1)
                        hex("000000000000e03f") + zeros(35 * 8) +  // covariance[0] = 0.5
                        hex("0000000000001040") + zeros(32) +      // linear (4, 0, 0), angular x, y
                        hex("000000000000d03f") +                  // angular z = 0.25
                        zeros(35 * 8) + kTwo;                      // covariance[35] = 2.0
  ASSERT_EQ(expected.size(), 724U);
  EXPECT_EQ(encode(m), expected);
  EXPECT_EQ(decode<Odometry>(expected, "golden"), m);
}

TEST(CdrGolden, LaneletRoute) {
  LaneletRoute m;
  m.header = Header{Time{1, 2}, "map"};
  m.start_pose.position.x = 1.0;
  m.goal_pose.position.y = 2.0;
  m.segments = {LaneletSegment{LaneletPrimitive{7, "lane"}, {LaneletPrimitive{7, "lane"}, LaneletPrimitive{8, "ab"}}}};
  for (uint8_t i = 0; i < 16; ++i) m.uuid[i] = i;
  m.allow_modification = true;
  const auto expected = hex("00010000 01000000 02000000 04000000 6d617000") +  // header, body 0..16
                        kOne + zeros(40) + kOne +                              // start_pose, body 16..72
                        zeros(8) + kTwo + zeros(32) + kOne +                   // goal_pose, body 72..128
                        hex("01000000") +                                      // segments: 1
                        zeros(4) + hex("0700000000000000") +                   // preferred id at body 136
                        hex("05000000 6c616e6500") +                           // "lane", ends at 153
                        hex("000000 02000000") +                               // primitives: 2 at body 156
                        hex("0700000000000000 05000000 6c616e6500") +          // [0] at 160, ends at 177
                        zeros(7) + hex("0800000000000000 03000000 616200") +   // [1] at 184, ends at 199
                        hex("000102030405060708090a0b0c0d0e0f") +              // uuid, body 199..215
                        hex("01");                                             // allow_modification
  ASSERT_EQ(expected.size(), 220U);
  EXPECT_EQ(encode(m), expected);
  EXPECT_EQ(decode<LaneletRoute>(expected, "golden"), m);
}

TrafficLightGroupArray golden_lights() {
  TrafficLightGroupArray m;
  m.stamp = Time{100, 200};
  TrafficLightGroup g;
  g.traffic_light_group_id = 5;
  g.elements = {TrafficLightElement{1, 1, 2, 0.5f}};
  g.predictions = {PredictedTrafficLightState{Time{101, 0}, {TrafficLightElement{3, 1, 2, 1.0f}}, 0.25f, "V2I"}};
  m.traffic_light_groups = {g};
  return m;
}

const std::vector<uint8_t> kLightsUpToElements = hex("00010000 64000000 c8000000") +  // stamp {100, 200}
                                                 hex("01000000 00000000") +           // 1 group, pad to 16
                                                 hex("0500000000000000") +            // id 5
                                                 hex("01000000 010102 00 0000003f");  // 1 element {1,1,2,0.5}

TEST(CdrGolden, TrafficLightGroupArrayWithPredictions) {
  const auto expected = kLightsUpToElements +
                        hex("01000000") +                    // predictions: 1 (body 36)
                        hex("65000000 00000000") +           // predicted_stamp {101, 0}
                        hex("01000000 030102 00 0000803f") +  // simultaneous_elements {3,1,2,1.0}
                        hex("0000803e") +                    // reliability 0.25
                        hex("04000000 56324900");            // "V2I"
  ASSERT_EQ(expected.size(), 76U);
  EXPECT_EQ(encode(golden_lights()), expected);
  EXPECT_EQ(decode<TrafficLightGroupArray>(expected, "golden"), golden_lights());
}

TEST(CdrGolden, TrafficLightGroupArrayWithoutPredictions) {
  // autoware_msgs 1.7.0: no predictions field at all; the message ends after the elements.
  const MessageOptions old{AutowareMsgsVersion{1, 7, 0}};
  EXPECT_EQ(encode(golden_lights(), old), kLightsUpToElements) << "an older release drops the field when encoding";
  TrafficLightGroupArray expected = golden_lights();
  expected.traffic_light_groups[0].predictions.clear();
  EXPECT_EQ(decode<TrafficLightGroupArray>(kLightsUpToElements, "golden", old), expected);
  // 1.12.0 with no predictions: an empty sequence (count 0).
  EXPECT_EQ(encode(expected), kLightsUpToElements + hex("00000000"));
  // A 1.7.0 message read as 1.12.0 is short by the count: refused, naming the field.
  const std::string e = error_of([&] { decode<TrafficLightGroupArray>(kLightsUpToElements, "tl"); });
  EXPECT_NE(e.find("tl: traffic_light_groups[0].predictions at byte 40: expected uint32"), std::string::npos) << e;
}

TEST(CdrGolden, MapProjectorInfoScaleFactorSwitch) {
  const MapProjectorInfo m{"MGRS", "WGS84", "54SUE", GeoPoint{35.0, 139.0, 0.0}, 0.9996f};
  const auto now = encode(m);
  const auto old = encode(m, MessageOptions{AutowareMsgsVersion{1, 4, 0}});
  // "MGRS"(5) "WGS84"(6) "54SUE"(6) -> body 0..9, 12..22, 24..34; GeoPoint at 40..64; scale_factor 64..68.
  ASSERT_EQ(now.size(), 72U);
  EXPECT_EQ(old, std::vector<uint8_t>(now.begin(), now.begin() + 68));
  float scale = 0;
  std::memcpy(&scale, now.data() + 68, 4);
  EXPECT_EQ(scale, 0.9996f);
  EXPECT_EQ(decode<MapProjectorInfo>(old, "old", MessageOptions{AutowareMsgsVersion{1, 4, 0}}).scale_factor, 1.0f);
  // The older tier4_map_msgs type has the same bytes as autoware_map_msgs before 1.5.0.
  const Tier4MapProjectorInfo t4{"MGRS", "WGS84", "54SUE", GeoPoint{35.0, 139.0, 0.0}};
  EXPECT_EQ(encode(t4), old);
  EXPECT_EQ(decode<Tier4MapProjectorInfo>(old, "tier4"), t4);
}

// ---- every case ----

TEST(CdrRoundTrip, EveryCaseDecodesToItsValue) {
  for (const CdrCase& c : all_cases()) {
    SCOPED_TRACE(c.name);
    const std::vector<uint8_t> bytes = c.encode();
    ASSERT_GE(bytes.size(), 4U);
    EXPECT_EQ(bytes[0], 0x00);
    EXPECT_EQ(bytes[1], 0x01);
    EXPECT_EQ(bytes.size() % 4, 0U);
    const auto [json, again] = c.decode(bytes);
    EXPECT_EQ(json, c.json());
    EXPECT_EQ(again, bytes);
  }
}

TEST(CdrRoundTrip, EqualityOfDecodedStructs) {
  // operator== on the structs (no NaN in these).
  const Odometry odom = navee::ros::test::sample_odometry();
  EXPECT_EQ(decode<Odometry>(encode(odom), "t"), odom);
  const LaneletRoute route = navee::ros::test::sample_route();
  EXPECT_EQ(decode<LaneletRoute>(encode(route), "t"), route);
  const TrafficLightGroupArray lights = navee::ros::test::sample_lights(true);
  EXPECT_EQ(decode<TrafficLightGroupArray>(encode(lights), "t"), lights);
  const NaveeFrameResult frame = navee::ros::test::sample_frame_result();
  EXPECT_EQ(decode<NaveeFrameResult>(encode(frame), "t"), frame);
}

TEST(CdrRoundTrip, LongSequences) {
  Image image;
  image.encoding = "bgr8";
  image.height = 480;
  image.width = 640;
  image.step = 640 * 3;
  image.data.resize(size_t{640} * 480 * 3);
  for (size_t i = 0; i < image.data.size(); ++i) image.data[i] = static_cast<uint8_t>(i * 2654435761U >> 24);
  const auto bytes = encode(image);
  EXPECT_EQ(decode<Image>(bytes, "image"), image);
  CameraInfo info;
  info.d.assign(1000, 0.125);
  EXPECT_EQ(decode<CameraInfo>(encode(info), "info"), info);
  TrafficLightGroupArray many;
  many.traffic_light_groups.resize(500);
  for (size_t i = 0; i < many.traffic_light_groups.size(); ++i) {
    many.traffic_light_groups[i].traffic_light_group_id = int64_t(i) * 1000;
    many.traffic_light_groups[i].elements.resize(i % 4, TrafficLightElement{1, 2, 3, 0.5f});
  }
  EXPECT_EQ(decode<TrafficLightGroupArray>(encode(many), "many"), many);
}

TEST(CdrBigEndian, EveryCaseDecodesFromCdrBe) {
  for (const CdrCase& c : all_cases()) {
    SCOPED_TRACE(c.name);
    const std::vector<uint8_t> be = c.encode_big_endian();
    ASSERT_EQ(be[1], 0x00);
    const auto [json, le] = c.decode(be);
    EXPECT_EQ(json, c.json());
    EXPECT_EQ(le, c.encode()) << "decoding CDR_BE and re-encoding gives the little-endian bytes";
  }
}

TEST(CdrBigEndian, HeaderByHand) {
  const auto be = hex("00000000 | 00000001 | 00000002 | 00000004 | 6d617000");
  EXPECT_EQ(decode<Header>(be, "be"), (Header{Time{1, 2}, "map"}));
}

TEST(CdrMalformed, EveryTruncationOfEveryCaseIsAnErrorNamingTheSource) {
  size_t checked = 0;
  for (const CdrCase& c : all_cases()) {
    SCOPED_TRACE(c.name);
    const std::vector<uint8_t> bytes = c.encode();
    for (size_t n = 0; n < bytes.size(); ++n) {
      const std::span<const uint8_t> cut(bytes.data(), n);
      std::string error;
      try {
        const auto [json, again] = c.decode(cut);
        // Only the trailing padding (at most 3 bytes) may be missing.
        EXPECT_GE(n + 3, bytes.size()) << "a truncation to " << n << " bytes decoded";
        EXPECT_EQ(json, c.json());
        continue;
      } catch (const navee::Error& e) {
        error = e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "truncation to " << n << " bytes threw a non-navee exception: " << e.what();
        continue;
      }
      ++checked;
      EXPECT_EQ(error.rfind(c.name + ": ", 0), 0U) << error;
      EXPECT_NE(error.find(" at byte "), std::string::npos) << error;
      EXPECT_NE(error.find("expected"), std::string::npos) << error;
    }
  }
  EXPECT_GT(checked, 1000U);
}

TEST(CdrMalformed, TruncationErrorsNameTheFieldPath) {
  const auto odom = encode(navee::ros::test::sample_odometry());
  // frame "map", child "base_link": the pose starts at body 32, its covariance at body 88 (message byte 92);
  // element 3 at byte 116.
  std::string e = error_of(
      [&] { decode<Odometry>(std::span(odom).first(116 + 5), "rt/localization/kinematic_state sample"); });
  EXPECT_EQ(e,
            "rt/localization/kinematic_state sample: pose.covariance[3] at byte 116: expected float64 (8 bytes), the "
            "message has only 5 bytes left (truncated, or not this type)");

  LaneletRoute route;
  route.segments = {LaneletSegment{}, LaneletSegment{LaneletPrimitive{1, "lane"}, {LaneletPrimitive{2, "lane"}}}};
  const auto bytes = encode(route);
  // segments[1].primitives[0].primitive_type: length at body 192, "lane" + NUL at 196..201 (message 200..205).
  ASSERT_EQ(bytes.size(), 224U);
  e = error_of([&] { decode<LaneletRoute>(std::span(bytes).first(203), "bag.db3 message 17"); });
  EXPECT_EQ(e,
            "bag.db3 message 17: segments[1].primitives[0].primitive_type at byte 196: expected a string of at most 3 "
            "bytes (the bytes left), the length prefix says 5 (with its NUL)");
}

TEST(CdrMalformed, HugeSequenceCountsAreRefusedBeforeAllocating) {
  auto bytes = encode(navee::ros::test::sample_lights(true));
  bytes[12] = bytes[13] = bytes[14] = bytes[15] = 0xff;  // traffic_light_groups count at body 8
  std::string e = error_of([&] { decode<TrafficLightGroupArray>(bytes, "tl"); });
  EXPECT_NE(e.find("tl: traffic_light_groups at byte 12: expected a sequence length of at most"), std::string::npos)
      << e;
  EXPECT_NE(e.find("found 4294967295"), std::string::npos) << e;

  Image image;
  image.data = {1, 2, 3};
  auto img = encode(image);
  // data's count is the last uint32 before the 3 data bytes (and 1 byte of padding).
  const size_t count_at = img.size() - 8;
  ASSERT_EQ(img[count_at], 3);
  img[count_at + 3] = 0x10;  // 0x10000003 elements
  e = error_of([&] { decode<Image>(img, "camera"); });
  EXPECT_EQ(e, "camera: data at byte " + std::to_string(count_at) +
                   ": expected a sequence length of at most 4 (4 bytes left, at least 1 per element), found 268435459");

  NaveeTaskResult task;
  task.labels = {"a"};
  auto tb = encode(task);
  // task "" (5 bytes, padded to 8), the two exits (8), label "" (5, padded), then the labels count at body 24.
  ASSERT_EQ(tb[4 + 24], 1);
  tb[4 + 24 + 3] = 0x7f;
  e = error_of([&] { decode<NaveeTaskResult>(tb, "result"); });
  EXPECT_NE(e.find("result: labels at byte 28: expected a sequence length of at most"), std::string::npos) << e;
  EXPECT_NE(e.find("at least 4 per element), found 2130706433"), std::string::npos) << e;
}

TEST(CdrMalformed, StringsWithoutNulOrTooLong) {
  auto bytes = encode(Header{Time{1, 2}, "map"});
  bytes[19] = 'x';
  std::string e = error_of([&] { decode<Header>(bytes, "h"); });
  EXPECT_EQ(e, "h: frame_id at byte 12: expected a NUL after the string's 3 bytes (length prefix 4), found 0x78");
  bytes = encode(Header{Time{1, 2}, "map"});
  bytes[15] = 0x7f;
  e = error_of([&] { decode<Header>(bytes, "h"); });
  EXPECT_EQ(e, "h: frame_id at byte 12: expected a string of at most 4 bytes (the bytes left), the length prefix "
               "says 2130706436 (with its NUL)");
}

TEST(CdrMalformed, BadBoolNamesTheField) {
  auto bytes = encode(LaneletRoute{});
  // allow_modification is the last byte before the padding: header 16, poses 112, segments 4, uuid 16.
  const size_t at = 4 + 16 + 112 + 4 + 16;
  ASSERT_EQ(bytes[at], 0);
  bytes[at] = 2;
  const std::string e = error_of([&] { decode<LaneletRoute>(bytes, "route"); });
  EXPECT_EQ(e.find("route: allow_modification at byte 152: expected a bool (0 or 1), found 2"), 0U) << e;
}

TEST(CdrMalformed, BadHeaders) {
  auto bytes = encode(Header{});
  bytes[1] = 0x07;
  std::string e = error_of([&] { decode<Header>(bytes, "h"); });
  EXPECT_NE(e.find("h: encapsulation header at byte 0: encapsulation CDR2_LE (0x0007, XCDR2) is not supported"),
            std::string::npos)
      << e;
  bytes[1] = 0x03;
  EXPECT_NE(error_of([&] { decode<Header>(bytes, "h"); }).find("PL_CDR_LE"), std::string::npos);
  EXPECT_NE(error_of([&] { decode<Header>(std::span(bytes).first(3), "h"); }).find("4-byte encapsulation header"),
            std::string::npos);
}

TEST(CdrLenient, TrailingBytesAndOptionBitsAreIgnored) {
  // rmw_cyclonedds ignores what follows the last field; so does navee (bytes a newer publisher appended, a
  // transport's own padding). Documented in docs/ros-messages.md.
  const Header h{Time{3, 4}, "base_link"};
  auto bytes = encode(h);
  const auto extra = bytes + hex("deadbeef 01020304");
  EXPECT_EQ(decode<Header>(extra, "h"), h);
  bytes[3] = 0x02;  // option bits
  EXPECT_EQ(decode<Header>(bytes, "h"), h);
  // Non-zero padding between fields is not checked either.
  auto odom = encode(navee::ros::test::sample_odometry());
  odom[4 + 30] = 0xaa;  // "base_link" + NUL ends at body 30; 30..32 pads to the first float64
  EXPECT_NO_THROW((void)decode<Odometry>(odom, "o"));
  // A zero-length string prefix reads as "".
  const auto zero_len = hex("00010000 01000000 02000000 00000000");
  EXPECT_EQ(decode<Header>(zero_len, "h"), (Header{Time{1, 2}, ""}));
}

// ---- options, names, definitions ----

TEST(AutowareMsgsVersion, ParseAndSwitches) {
  EXPECT_EQ(AutowareMsgsVersion::parse("1.12.0"), (AutowareMsgsVersion{1, 12, 0}));
  EXPECT_EQ(AutowareMsgsVersion::parse("1.4"), (AutowareMsgsVersion{1, 4, 0}));
  EXPECT_EQ(AutowareMsgsVersion::parse("v1.8.2"), (AutowareMsgsVersion{1, 8, 2}));
  EXPECT_EQ(AutowareMsgsVersion::parse("1.12.0").str(), "1.12.0");
  for (const char* bad : {"", "1", "1.x", "1.2.3.4", "1..2", "1.2.", "a.b.c", "1.2.3 ", "-1.2.3"}) {
    const std::string e = error_of([&] { AutowareMsgsVersion::parse(bad); });
    EXPECT_NE(e.find(std::string("autoware_msgs version '") + bad + "': expected MAJOR.MINOR[.PATCH]"),
              std::string::npos)
        << bad << ": " << e;
  }
  EXPECT_FALSE((AutowareMsgsVersion{1, 4, 9}).has_projector_scale_factor());
  EXPECT_TRUE((AutowareMsgsVersion{1, 5, 0}).has_projector_scale_factor());
  EXPECT_FALSE((AutowareMsgsVersion{1, 7, 3}).has_light_predictions());
  EXPECT_TRUE((AutowareMsgsVersion{1, 8, 0}).has_light_predictions());
  EXPECT_TRUE((AutowareMsgsVersion{2, 0, 0}).has_light_predictions());
  EXPECT_EQ(MessageOptions{}.autoware, (AutowareMsgsVersion{1, 12, 0}));
}

TEST(RosTypeNames, RosAndDds) {
  EXPECT_EQ(ros_type_name<Odometry>(), "nav_msgs/msg/Odometry");
  EXPECT_EQ(dds_type_name<Odometry>(), "nav_msgs::msg::dds_::Odometry_");
  EXPECT_EQ(dds_type_name<LaneletMapBin>(), "autoware_map_msgs::msg::dds_::LaneletMapBin_");
  EXPECT_EQ(ros_type_name<Tier4MapProjectorInfo>(), "tier4_map_msgs/msg/MapProjectorInfo");
  EXPECT_EQ(dds_type_name<Tier4MapProjectorInfo>(), "tier4_map_msgs::msg::dds_::MapProjectorInfo_");
  EXPECT_EQ(ros_type_name<TrafficLightGroupArray>(), "autoware_perception_msgs/msg/TrafficLightGroupArray");
  EXPECT_EQ(dds_type_name<NaveeFrameResult>(), "navee_msgs::msg::dds_::NaveeFrameResult_");
  EXPECT_EQ(dds_type_name<Time>(), "builtin_interfaces::msg::dds_::Time_");
  EXPECT_NE(error_of([] { dds_type_name("Odometry"); }).find("expected pkg/msg/Type"), std::string::npos);
}

TEST(RosDefinitions, OdometryAsRosbag2WritesIt) {
  const std::string rule = "\n" + std::string(80, '=') + "\nMSG: ";
  const std::string expected =
      "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
      "geometry_msgs/TwistWithCovariance twist\n" +
      rule + "geometry_msgs/PoseWithCovariance\ngeometry_msgs/Pose pose\nfloat64[36] covariance\n" + rule +
      "geometry_msgs/Pose\ngeometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n" + rule +
      "geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n" + rule +
      "geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n" + rule +
      "geometry_msgs/TwistWithCovariance\ngeometry_msgs/Twist twist\nfloat64[36] covariance\n" + rule +
      "geometry_msgs/Twist\ngeometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n" + rule +
      "geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n" + rule +
      "std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n" + rule +
      "builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
  EXPECT_EQ(message_definition<Odometry>(), expected);
}

TEST(RosDefinitions, VersionSwitchesAndFlattenedUuid) {
  const std::string now = message_definition<TrafficLightGroupArray>();
  EXPECT_NE(now.find("autoware_perception_msgs/PredictedTrafficLightState[] predictions\n"), std::string::npos);
  EXPECT_NE(now.find("MSG: autoware_perception_msgs/PredictedTrafficLightState\n"), std::string::npos);
  EXPECT_NE(now.find("string INFORMATION_SOURCE_V2I=\"V2I\"\n"), std::string::npos);
  EXPECT_NE(now.find("uint8 FLASHING=3\n"), std::string::npos);
  const std::string old = message_definition<TrafficLightGroupArray>(MessageOptions{AutowareMsgsVersion{1, 7, 0}});
  EXPECT_EQ(old.find("predictions"), std::string::npos);
  EXPECT_EQ(old.find("PredictedTrafficLightState"), std::string::npos);
  // TrafficLightElement is used twice (elements, simultaneous_elements) but written once.
  size_t count = 0;
  for (size_t at = now.find("MSG: autoware_perception_msgs/TrafficLightElement\n"); at != std::string::npos;
       at = now.find("MSG: autoware_perception_msgs/TrafficLightElement\n", at + 1))
    ++count;
  EXPECT_EQ(count, 1U);

  EXPECT_NE(message_definition<MapProjectorInfo>().find("float32 scale_factor\n"), std::string::npos);
  EXPECT_EQ(message_definition<MapProjectorInfo>(MessageOptions{AutowareMsgsVersion{1, 4, 0}}).find("scale_factor"),
            std::string::npos);
  const std::string route = message_definition<LaneletRoute>();
  EXPECT_NE(route.find("\nunique_identifier_msgs/UUID uuid\nbool allow_modification\n"), std::string::npos);
  EXPECT_NE(route.find("MSG: unique_identifier_msgs/UUID\nuint8[16] uuid\n"), std::string::npos);
  EXPECT_EQ(message_definition<Time>(), "int32 sec\nuint32 nanosec\n");
}

// The .msg files of navee_msgs (idl/navee_msgs/msg) say the same as the field lists, comments aside.
std::string msg_fields(const std::filesystem::path& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  std::string out, line;
  while (std::getline(in, line)) {
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r')) line.pop_back();
    if (!line.empty()) out += line + "\n";
  }
  return out;
}

std::string own_section(const std::string& definition) { return definition.substr(0, definition.find("\n=")); }

TEST(RosDefinitions, NaveeMsgFilesMatchTheFieldLists) {
  const std::filesystem::path dir = std::filesystem::path(NAVEE_SOURCE_DIR) / "idl" / "navee_msgs" / "msg";
  EXPECT_EQ(msg_fields(dir / "NaveeFrameResult.msg"), own_section(message_definition<NaveeFrameResult>()));
  EXPECT_EQ(msg_fields(dir / "NaveeTaskResult.msg"), own_section(message_definition<NaveeTaskResult>()));
}

TEST(RosTime, NanosecondsAndSeconds) {
  EXPECT_EQ(Time::from_ns(1'700'000'000'123'456'789LL), (Time{1'700'000'000, 123'456'789}));
  EXPECT_EQ((Time{1'700'000'000, 123'456'789}).to_ns(), 1'700'000'000'123'456'789LL);
  EXPECT_EQ(Time::from_ns(-1), (Time{-1, 999'999'999}));
  EXPECT_EQ(Time::from_ns(-1).to_ns(), -1);
  EXPECT_EQ(Time::from_ns(0), Time{});
  EXPECT_DOUBLE_EQ((Time{2, 500'000'000}).to_seconds(), 2.5);
  EXPECT_EQ(Duration::from_ns(-2'500'000'000LL), (Duration{-3, 500'000'000}));
  const std::string e = error_of([] { Time::from_ns(int64_t{1} << 62); });
  EXPECT_NE(e.find("does not fit the int32 seconds"), std::string::npos) << e;
}

}  // namespace
