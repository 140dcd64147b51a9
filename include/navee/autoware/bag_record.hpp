#pragma once
// A drive (route, poses, camera frames: the inputs of `navee drive`) recorded as a rosbag2 file with
// Autoware's topics and types, as `ros2 bag record` would have captured it from Autoware: the route on the
// mission planner's topic, the kinematic state, and the camera (raw rgb8 Image, or the frame files'
// bytes as CompressedImage). Used to test the bag and live paths against the same drive, and by users
// who want to feed a CSV drive to Autoware tools.

#include <navee/autoware/topics.hpp>
#include <navee/ros/bag.hpp>
#include <navee/ros/codec.hpp>
#include <navee/runtime/drive.hpp>

#include <filesystem>

namespace navee::autoware {

struct BagRecordOptions {
  AutowareTopics topics;               // camera_topic() and compressed decide the camera topic and type
  ros::BagFormat format = ros::BagFormat::mcap;
  ros::BagCompression compression = ros::BagCompression::none;
  ros::MessageOptions messages;
  double route_t_s = 0;                // the route's stamp (published first, before any pose)
  std::string map_frame = "map";
  // Also a LaneletMapBin on topics.vector_map (header and versions; no Boost payload), published first:
  // what Autoware's map loader sends when the map is (re)loaded.
  bool with_vector_map = false;
};

// Stamps are the drive's times (a simulator clock); each message's log time is its stamp.
void record_drive_bag(const runtime::DriveInput& drive, const std::filesystem::path& out, const BagRecordOptions& options);

}  // namespace navee::autoware
