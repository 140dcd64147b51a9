#include <navee/autoware/inputs.hpp>
#include <navee/core/error.hpp>

#include <cmath>
#include <memory>

namespace navee::autoware {

std::vector<nav::Id> route_lanelets(const ros::LaneletRoute& route, const std::string& source, const nav::LaneletMap* map) {
  if (route.segments.empty()) fail("{}: the route has no segments", source);
  std::vector<nav::Id> ids;
  ids.reserve(route.segments.size());
  for (size_t i = 0; i < route.segments.size(); ++i) {
    const nav::Id id = route.segments[i].preferred_primitive.id;
    if (map != nullptr && map->find_lanelet(id) == nullptr)
      fail("{}: segments[{}].preferred_primitive.id {} is not a lanelet of the map (is it the map the planner uses?)",
           source, i, id);
    ids.push_back(id);
  }
  return ids;
}

nav::TrajectoryPoint pose_from_odometry(const ros::Odometry& odometry) {
  const auto& q = odometry.pose.pose.orientation;
  nav::TrajectoryPoint p;
  p.t_s = odometry.header.stamp.to_seconds();
  p.x = odometry.pose.pose.position.x;
  p.y = odometry.pose.pose.position.y;
  // Yaw (rotation about z) of a unit quaternion, the convention of tf2::getYaw.
  p.yaw = std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
  const auto& v = odometry.twist.twist.linear;
  p.speed_mps = std::hypot(v.x, v.y);
  return p;
}

namespace {

runtime::CameraFrame frame_of(const ros::Header& header, std::shared_ptr<runtime::InMemoryImage> memory,
                              std::string name, int64_t index) {
  runtime::CameraFrame f;
  f.t_s = header.stamp.to_seconds();
  f.image = std::move(name);
  f.camera = header.frame_id.empty() ? "camera" : header.frame_id;
  f.memory = std::move(memory);
  f.index = index;
  return f;
}

}  // namespace

runtime::CameraFrame frame_from_image(ros::Image&& image, std::string name, int64_t index) {
  auto m = std::make_shared<runtime::InMemoryImage>();
  m->raw_encoding = image.encoding.empty() ? "?" : image.encoding;  // empty would mean "compressed"
  m->width = image.width;
  m->height = image.height;
  m->step = image.step;
  m->big_endian = image.is_bigendian != 0;
  m->bytes = std::move(image.data);
  return frame_of(image.header, std::move(m), std::move(name), index);
}

runtime::CameraFrame frame_from_compressed(ros::CompressedImage&& image, std::string name, int64_t index) {
  auto m = std::make_shared<runtime::InMemoryImage>();
  m->bytes = std::move(image.data);  // JPEG or PNG: the decoder reads the format from the bytes
  return frame_of(image.header, std::move(m), std::move(name), index);
}

}  // namespace navee::autoware
