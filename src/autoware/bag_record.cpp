#include <navee/autoware/bag_record.hpp>
#include <navee/core/error.hpp>
#include <navee/core/file_io.hpp>
#include <navee/runtime/frame_image.hpp>

#include <cmath>
#include <vector>

namespace navee::autoware {
namespace {

ros::Quaternion yaw_quaternion(double yaw) { return {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)}; }

ros::BagTopic topic_of(const std::string& name, std::string_view type, std::string definition, bool latched) {
  ros::BagTopic t;
  t.name = name;
  t.type = std::string(type);
  t.serialization_format = "cdr";
  t.message_definition = std::move(definition);
  // rosbag2's YAML of the offered QoS (reliability 1 = reliable, durability 1 = transient local, 2 = volatile).
  t.offered_qos_profiles = fmt::format(
      "- history: 3\n  depth: 0\n  reliability: 1\n  durability: {}\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n"
      "  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n"
      "    sec: 2147483647\n    nsec: 4294967295\n  avoid_ros_namespace_conventions: false",
      latched ? 1 : 2);
  return t;
}

int64_t ns(double t_s) { return int64_t(std::llround(t_s * 1e9)); }

}  // namespace

void record_drive_bag(const runtime::DriveInput& drive, const std::filesystem::path& out, const BagRecordOptions& o) {
  if (drive.route.empty()) fail("{}: the drive has no route to record", out.string());
  const std::string route_topic = o.topics.routes.at(0);
  const std::string camera = o.topics.camera_topic();
  auto w = ros::BagWriter::create(out, o.format, o.compression);
  w->add_topic(topic_of(route_topic, ros::ros_type_name<ros::LaneletRoute>(),
                        ros::message_definition<ros::LaneletRoute>(o.messages), true));
  w->add_topic(topic_of(o.topics.kinematic_state, ros::ros_type_name<ros::Odometry>(),
                        ros::message_definition<ros::Odometry>(o.messages), false));
  if (o.topics.compressed)
    w->add_topic(topic_of(camera, ros::ros_type_name<ros::CompressedImage>(),
                          ros::message_definition<ros::CompressedImage>(o.messages), false));
  else
    w->add_topic(topic_of(camera, ros::ros_type_name<ros::Image>(), ros::message_definition<ros::Image>(o.messages), false));

  if (o.with_vector_map) {
    w->add_topic(topic_of(o.topics.vector_map, ros::ros_type_name<ros::LaneletMapBin>(),
                          ros::message_definition<ros::LaneletMapBin>(o.messages), true));
    ros::LaneletMapBin map;
    map.header = {ros::Time::from_ns(ns(o.route_t_s)), o.map_frame};
    map.version_map_format = "1.1.1";
    map.version_map = "1.0.0";
    w->write(o.topics.vector_map, ns(o.route_t_s), ros::encode(map, o.messages));
  }
  ros::LaneletRoute route;
  route.header = {ros::Time::from_ns(ns(o.route_t_s)), o.map_frame};
  for (nav::Id id : drive.route) route.segments.push_back({{id, "lane"}, {{id, "lane"}}});
  w->write(route_topic, ns(o.route_t_s), ros::encode(route, o.messages));

  // Poses and frames interleaved in time (poses first at equal times, as the replay feeds them).
  size_t p = 0, f = 0;
  while (p < drive.poses.size() || f < drive.frames.size()) {
    if (p < drive.poses.size() && (f == drive.frames.size() || drive.poses[p].t_s <= drive.frames[f].t_s)) {
      const nav::TrajectoryPoint& pt = drive.poses[p++];
      ros::Odometry odom;
      odom.header = {ros::Time::from_ns(ns(pt.t_s)), o.map_frame};
      odom.child_frame_id = "base_link";
      odom.pose.pose.position = {pt.x, pt.y, 0};
      odom.pose.pose.orientation = yaw_quaternion(pt.yaw);
      if (pt.speed_mps) odom.twist.twist.linear.x = *pt.speed_mps;
      w->write(o.topics.kinematic_state, ns(pt.t_s), ros::encode(odom, o.messages));
      continue;
    }
    const runtime::CameraFrame& frame = drive.frames[f++];
    const ros::Header header{ros::Time::from_ns(ns(frame.t_s)), frame.camera};
    if (o.topics.compressed) {
      ros::CompressedImage img;
      img.header = header;
      img.data = read_binary_file(frame.image);
      const bool png = img.data.size() > 4 && img.data[0] == 0x89 && img.data[1] == 'P';
      img.format = png ? "rgb8; png compressed rgb8" : "rgb8; jpeg compressed rgb8";
      w->write(camera, ns(frame.t_s), ros::encode(img, o.messages));
    } else {
      const ImageRGB8 rgb = runtime::decode_frame_image(frame);
      ros::Image img;
      img.header = header;
      img.width = uint32_t(rgb.width);
      img.height = uint32_t(rgb.height);
      img.encoding = "rgb8";
      img.step = img.width * 3;
      img.data = rgb.pixels;
      w->write(camera, ns(frame.t_s), ros::encode(img, o.messages));
    }
  }
  w->close();
}

}  // namespace navee::autoware
