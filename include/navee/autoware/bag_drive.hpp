#pragma once
// A rosbag2 recording of an Autoware drive (.db3, .mcap or a bag folder) as the runtime's drive input:
// the route, the kinematic-state poses and the camera frames, decoded by the same code as live DDS samples,
// so that `navee drive --bag` replays a recorded drive offline exactly as the node would have run it.

#include <navee/autoware/topics.hpp>
#include <navee/nav/map.hpp>
#include <navee/ros/codec.hpp>
#include <navee/runtime/drive.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace navee::autoware {

struct BagDrive {
  runtime::DriveInput input;       // frames hold their images in memory
  size_t routes = 0;               // route messages seen (the first one drives; later ones are counted)
  double route_t_s = 0;            // the stamp of the route used
  uint64_t frame_bytes = 0;        // image bytes held in memory
  std::vector<std::string> notes;  // what was tolerated, for the user (bag warnings, extra routes)
};

struct BagDriveOptions {
  AutowareTopics topics;
  ros::MessageOptions messages;          // the recorded Autoware release
  uint64_t max_frame_bytes = 8ull << 30; // refuse a bag whose frames would not fit (a clear error, not OOM)
};

// Throws navee::Error naming the bag, the topic and the message index when a topic the drive needs is
// missing, its recorded type is not the expected one, or a message does not decode.
BagDrive load_bag_drive(const std::filesystem::path& bag, const nav::LaneletMap& map, const BagDriveOptions& options);

}  // namespace navee::autoware
