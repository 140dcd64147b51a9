#include <navee/autoware/bag_drive.hpp>
#include <navee/autoware/inputs.hpp>
#include <navee/core/error.hpp>
#include <navee/ros/bag.hpp>

#include <fmt/format.h>

#include <algorithm>

namespace navee::autoware {
namespace {

const ros::BagTopic* find_topic(const ros::BagReader& reader, const std::string& name) {
  for (const auto& t : reader.topics())
    if (t.name == name) return &t;
  return nullptr;
}

void expect_type(const std::filesystem::path& bag, const ros::BagTopic& t, std::string_view type) {
  if (t.type != type) fail("{}: topic {} was recorded as {}, expected {}", bag.string(), t.name, t.type, type);
  if (!t.serialization_format.empty() && t.serialization_format != "cdr")
    fail("{}: topic {} is serialized as '{}', expected cdr", bag.string(), t.name, t.serialization_format);
}

std::string topic_list(const ros::BagReader& reader) {
  std::string s;
  for (const auto& t : reader.topics()) s += fmt::format("{}{} ({})", s.empty() ? "" : ", ", t.name, t.type);
  return s.empty() ? "none" : s;
}

}  // namespace

BagDrive load_bag_drive(const std::filesystem::path& bag, const nav::LaneletMap& map, const BagDriveOptions& options) {
  auto reader = ros::BagReader::open(bag);
  const AutowareTopics& topics = options.topics;
  const std::string camera = topics.camera_topic();
  std::vector<std::string> wanted;
  const ros::BagTopic* cam = find_topic(*reader, camera);
  if (cam == nullptr) fail("{}: no camera topic {} in the bag (it has: {})", bag.string(), camera, topic_list(*reader));
  expect_type(bag, *cam, topics.compressed ? kCompressedImageType : kImageType);
  wanted.push_back(camera);
  const ros::BagTopic* odom = find_topic(*reader, topics.kinematic_state);
  if (odom == nullptr)
    fail("{}: no kinematic state {} in the bag (it has: {})", bag.string(), topics.kinematic_state, topic_list(*reader));
  expect_type(bag, *odom, kOdometryType);
  wanted.push_back(topics.kinematic_state);
  for (const auto& r : topics.routes)
    if (const ros::BagTopic* t = find_topic(*reader, r)) {
      expect_type(bag, *t, kRouteType);
      wanted.push_back(r);
    }
  if (wanted.size() == 2)
    fail("{}: no route topic ({}) in the bag (it has: {})", bag.string(), fmt::join(topics.routes, " or "),
         topic_list(*reader));
  reader->set_topics(wanted);

  BagDrive out;
  ros::BagMessage msg;
  int64_t frame_index = 0;
  while (reader->next(msg)) {
    const std::string source = fmt::format("{}: {} message {}", bag.string(), msg.topic->name, msg.sequence);
    if (msg.topic->name == camera) {
      std::string name = fmt::format("{}#{}@{}", bag.filename().string(), camera, frame_index);
      runtime::CameraFrame f =
          topics.compressed
              ? frame_from_compressed(ros::decode<ros::CompressedImage>(msg.data, source, options.messages), std::move(name), frame_index)
              : frame_from_image(ros::decode<ros::Image>(msg.data, source, options.messages), std::move(name), frame_index);
      out.frame_bytes += f.memory->bytes.size();
      if (out.frame_bytes > options.max_frame_bytes)
        fail("{}: the camera frames take more than {} bytes in memory by frame {}: replay a shorter part of the bag",
             bag.string(), options.max_frame_bytes, frame_index);
      out.input.frames.push_back(std::move(f));
      ++frame_index;
    } else if (msg.topic->name == topics.kinematic_state) {
      out.input.poses.push_back(pose_from_odometry(ros::decode<ros::Odometry>(msg.data, source, options.messages)));
    } else {
      const auto route = ros::decode<ros::LaneletRoute>(msg.data, source, options.messages);
      if (++out.routes == 1) {
        out.input.route = route_lanelets(route, source, &map);
        out.route_t_s = route.header.stamp.to_seconds();
      }
    }
  }
  if (out.routes > 1)
    out.notes.push_back(fmt::format("{} routes in the bag: the drive follows the first (stamp {:.3f} s)", out.routes, out.route_t_s));
  if (out.routes == 0) fail("{}: the route topics hold no message", bag.string());
  if (out.input.frames.empty()) fail("{}: {} holds no camera frame", bag.string(), camera);
  // The runtime merges by time: poses must not go backwards (a bag is in receive order, stamps may not be).
  std::stable_sort(out.input.poses.begin(), out.input.poses.end(),
                   [](const nav::TrajectoryPoint& a, const nav::TrajectoryPoint& b) { return a.t_s < b.t_s; });
  std::stable_sort(out.input.frames.begin(), out.input.frames.end(),
                   [](const runtime::CameraFrame& a, const runtime::CameraFrame& b) { return a.t_s < b.t_s; });
  for (const auto& w : reader->warnings()) out.notes.push_back(w);
  return out;
}

}  // namespace navee::autoware
