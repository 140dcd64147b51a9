// Cyclone DDS's own serializer (idlc-generated types from idl/) against navee's codec, over a real
// participant: what navee writes is what a ROS 2 node receives, and what arrives decodes to what was sent.

#include <navee/dds/endpoints.hpp>
#include <navee/ros/codec.hpp>

#include "support/dds_loopback.hpp"
#include "support/error_text.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

namespace navee::dds {
namespace {

using namespace std::chrono_literals;

// One domain per test process (see support/dds_loopback.hpp).
int use_loopback_domain_once() {
  static const int domain = test::use_loopback_domain();
  return domain;
}

// Polls a reader until it has `n` samples or 10 s passed (discovery on loopback takes milliseconds).
std::vector<RawSample> take_n(Reader& reader, size_t n) {
  std::vector<RawSample> got;
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (got.size() < n && std::chrono::steady_clock::now() < until) {
    for (auto& s : reader.take()) got.push_back(std::move(s));
    if (got.size() < n) std::this_thread::sleep_for(5ms);
  }
  return got;
}

void wait_matched(const Writer& w, int n = 1) {
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (w.subscriber_count() < n && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(5ms);
  ASSERT_GE(w.subscriber_count(), n) << w.ros_topic() << ": the reader never matched";
}

ros::Header header(int32_t sec, const char* frame) { return {{sec, 123456789u}, frame}; }

// Writes `message` through Cyclone (idlc types) and reads the serialized sample back: it must equal navee's
// encoding byte for byte (the 4-byte encapsulation header's options aside: Cyclone records its padding
// there, rmw and navee leave it 0) and decode to the message.
template <class T>
void expect_wire_equal(const std::string& topic, const T& message, Qos qos = Qos::reliable) {
  Participant participant({use_loopback_domain_once()});
  const std::string type = ros::dds_type_name<T>();
  Reader reader(participant, topic, type, qos);
  Writer writer(participant, topic, type, qos);
  wait_matched(writer);
  writer.write(message);
  auto got = take_n(reader, 1);
  ASSERT_EQ(got.size(), 1u) << topic;
  const std::vector<uint8_t> ours = ros::encode(message);
  const std::vector<uint8_t>& theirs = got[0].cdr;
  ASSERT_GE(theirs.size(), 4u);
  EXPECT_EQ(theirs[0], 0x00);
  EXPECT_EQ(theirs[1], 0x01) << "CDR_LE";
  ASSERT_EQ(theirs.size(), ours.size()) << topic;
  EXPECT_TRUE(std::equal(theirs.begin() + 4, theirs.end(), ours.begin() + 4)) << topic << ": body bytes differ";
  EXPECT_EQ(ros::decode<T>(theirs, topic), message);
  EXPECT_GT(got[0].source_time_ns, 0);
}

}  // namespace

TEST(DdsWire, OdometryIsWhatCycloneSerializes) {
  ros::Odometry m;
  m.header = header(1700000000, "map");
  m.child_frame_id = "base_link";
  m.pose.pose.position = {89571.2, 42301.7, 42.5};
  m.pose.pose.orientation = {0, 0, 0.3826834, 0.9238795};
  for (size_t i = 0; i < 36; ++i) m.pose.covariance[i] = 0.01 * double(i);
  m.twist.twist.linear = {8.3, -0.1, 0};
  m.twist.twist.angular = {0, 0, 0.05};
  expect_wire_equal("/localization/kinematic_state", m, Qos::state);
}

TEST(DdsWire, ImagesAreWhatCycloneSerializes) {
  ros::Image img;
  img.header = header(12, "traffic_light_left_camera/camera_optical_link");
  img.height = 3;
  img.width = 5;
  img.encoding = "rgb8";
  img.step = 15;
  for (int i = 0; i < 45; ++i) img.data.push_back(uint8_t(i * 7));
  expect_wire_equal("/sensing/camera/traffic_light/image_raw", img, Qos::sensor_data);

  ros::CompressedImage jpg;
  jpg.header = header(13, "camera");
  jpg.format = "rgb8; jpeg compressed bgr8";
  jpg.data = {0xff, 0xd8, 0xff, 0xe0, 1, 2, 3};
  expect_wire_equal("/sensing/camera/traffic_light/image_raw/compressed", jpg, Qos::sensor_data);
}

TEST(DdsWire, RouteMapAndProjectorAreWhatCycloneSerializes) {
  ros::LaneletRoute route;
  route.header = header(5, "map");
  route.start_pose.position = {1, 2, 3};
  route.goal_pose.position = {4, 5, 6};
  route.goal_pose.orientation = {0, 0, 1, 0};
  for (int64_t s = 0; s < 3; ++s) {
    ros::LaneletSegment seg;
    seg.preferred_primitive = {100 + s, "lane"};
    for (int64_t p = 0; p <= s; ++p) seg.primitives.push_back({100 + s + 10 * p, p == 0 ? "lane" : "road_shoulder"});
    route.segments.push_back(seg);
  }
  for (int i = 0; i < 16; ++i) route.uuid[size_t(i)] = uint8_t(0xa0 + i);
  route.allow_modification = true;
  expect_wire_equal("/planning/mission_planning/route", route, Qos::latched);

  ros::LaneletMapBin map;
  map.header = header(1, "map");
  map.version_map_format = "1.1.1";
  map.version_map = "1.0.0";
  map.data = {22, 0, 0, 0, 0, 0, 0, 0, 's', 'e', 'r'};
  expect_wire_equal("/map/vector_map", map, Qos::latched);

  ros::MapProjectorInfo proj;
  proj.projector_type = "MGRS";
  proj.vertical_datum = "WGS84";
  proj.mgrs_grid = "54SVE";
  proj.map_origin = {35.6, 139.7, 0};
  proj.scale_factor = 0.9996f;
  expect_wire_equal("/map/map_projector_info", proj, Qos::latched);
}

TEST(DdsWire, TrafficSignalsAndResultsAreWhatCycloneSerializes) {
  ros::TrafficLightGroupArray lights;
  lights.stamp = {99, 5};
  ros::TrafficLightGroup g;
  g.traffic_light_group_id = 10284;
  g.elements.push_back({ros::TrafficLightElement::RED, ros::TrafficLightElement::CIRCLE, ros::TrafficLightElement::SOLID_ON, 0.93f});
  ros::PredictedTrafficLightState p;
  p.predicted_stamp = {100, 0};
  p.simultaneous_elements = g.elements;
  p.reliability = 0.5f;
  p.information_source = "LOCAL_PERCEPTION";
  g.predictions.push_back(p);
  lights.traffic_light_groups = {g, ros::TrafficLightGroup{7, {}, {}}};
  expect_wire_equal("/perception/traffic_light_recognition/external/traffic_signals", lights);

  ros::NaveeFrameResult r;
  r.header = header(42, "traffic_light");
  r.context = "intersection";
  r.next_context = "";
  r.pose_age_s = 0.05f;
  ros::NaveeTaskResult t;
  t.task = "traffic_light_state";
  t.planned_exit = 12;
  t.exit_layer = 16;
  t.label = "red";
  t.labels = {"red", "yellow", "green", "off"};
  t.probabilities = {0.7f, 0.1f, 0.15f, 0.05f};
  t.confidence = 0.7f;
  t.fallback = "low_confidence";
  t.fallback_reason = "top probability 0.55 < tau 0.6 at 12";
  t.has_roi = true;
  t.roi = {10, 20, 40, 16, false};
  t.ms = 12.5f;
  r.tasks = {t, ros::NaveeTaskResult{}};
  r.deepest_exit = 16;
  r.total_ms = 250;
  Participant participant({use_loopback_domain_once()});
  const std::string type = ros::dds_type_name<ros::NaveeFrameResult>();
  Reader reader(participant, "/navee/results", type, Qos::reliable);
  Writer writer(participant, "/navee/results", type, Qos::reliable);
  wait_matched(writer);
  writer.write(r);
  auto got = take_n(reader, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(std::equal(got[0].cdr.begin() + 4, got[0].cdr.end(), ros::encode(r).begin() + 4));
  const auto back = ros::decode<ros::NaveeFrameResult>(got[0].cdr, "/navee/results");
  EXPECT_TRUE(std::isnan(back.next_distance_m));  // NaN != NaN: compare the rest field by field
  EXPECT_EQ(back.tasks, r.tasks);
  EXPECT_EQ(back.context, r.context);
  EXPECT_FLOAT_EQ(back.pose_age_s, 0.05f);
}

TEST(DdsQos, TransientLocalDeliversWhatWasPublishedBeforeTheReaderExisted) {
  Participant writer_side({use_loopback_domain_once()});
  Participant reader_side({use_loopback_domain_once()});
  const std::string type = ros::dds_type_name<ros::LaneletRoute>();
  Writer writer(writer_side, "/planning/route", type, Qos::latched);
  ros::LaneletRoute route;
  route.segments.push_back({{1234, "lane"}, {{1234, "lane"}}});
  writer.write(route);
  std::this_thread::sleep_for(100ms);
  Reader late(reader_side, "/planning/route", type, Qos::latched);
  auto got = take_n(late, 1);
  ASSERT_EQ(got.size(), 1u) << "the latched route did not reach a reader created after it was published";
  EXPECT_EQ(ros::decode<ros::LaneletRoute>(got[0].cdr, "route"), route);
}

TEST(DdsQos, BestEffortReaderTakesFromAReliableWriter) {
  Participant participant({use_loopback_domain_once()});
  const std::string type = ros::dds_type_name<ros::Image>();
  Reader reader(participant, "/sensing/camera/front/image_raw", type, Qos::sensor_data);
  Writer writer(participant, "/sensing/camera/front/image_raw", type, Qos::reliable);
  wait_matched(writer);
  ros::Image img;
  img.encoding = "mono8";
  img.width = img.height = img.step = 1;
  img.data = {7};
  writer.write(img);
  EXPECT_EQ(take_n(reader, 1).size(), 1u);
}

TEST(DdsNames, RosTopicNamesMapAndBadOnesAreRefused) {
  EXPECT_EQ(dds_topic_name("/planning/route"), "rt/planning/route");
  EXPECT_EQ(dds_topic_name("/navee/results"), "rt/navee/results");
  for (const char* bad : {"planning/route", "/planning//route", "/planning/route/", "/9lives", "/a b"})
    EXPECT_NE(test::error_of([&] { dds_topic_name(bad); }).find("ROS topic"), std::string::npos) << bad;
  EXPECT_TRUE(has_dds_type("autoware_planning_msgs::msg::dds_::LaneletRoute_"));
  EXPECT_FALSE(has_dds_type("autoware_planning_msgs::msg::dds_::LaneletRoute"));
  Participant participant({use_loopback_domain_once()});
  EXPECT_NE(test::error_of([&] { Reader r(participant, "/x", "std_msgs::msg::dds_::String_", Qos::state); })
                .find("no IDL"),
            std::string::npos);
  Writer w(participant, "/planning/route", ros::dds_type_name<ros::LaneletRoute>(), Qos::latched);
  EXPECT_NE(test::error_of([&] { w.write(ros::Odometry{}); }).find("given a nav_msgs::msg::dds_::Odometry_"),
            std::string::npos);
}

TEST(DdsDomain, RosDomainIdIsHonouredAndChecked) {
  EXPECT_EQ(ros_domain_id(7), 7);
  setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(ros_domain_id(std::nullopt), 42);
  setenv("ROS_DOMAIN_ID", "4x", 1);
  EXPECT_NE(test::error_of([] { ros_domain_id(std::nullopt); }).find("ROS_DOMAIN_ID='4x'"), std::string::npos);
  setenv("ROS_DOMAIN_ID", "300", 1);
  EXPECT_NE(test::error_of([] { ros_domain_id(std::nullopt); }).find("0..232"), std::string::npos);
  unsetenv("ROS_DOMAIN_ID");
  EXPECT_EQ(ros_domain_id(std::nullopt), 0);
  EXPECT_NE(test::error_of([] { ros_domain_id(-1); }).find("--domain"), std::string::npos);
}

}  // namespace navee::dds
