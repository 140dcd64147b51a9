#pragma once
// The Autoware topics navee follows and answers on (defaults: Autoware.Universe's names; the research note
// docs/autoware.md gives each one's source), and their message types.

#include <string>
#include <vector>

namespace navee::autoware {

struct AutowareTopics {
  // The planner's route: the mission planner's output and the newer main route (either may be remapped).
  std::vector<std::string> routes = {"/planning/mission_planning/route", "/planning/route"};
  std::string kinematic_state = "/localization/kinematic_state";
  std::string camera = "/sensing/camera/traffic_light/image_raw";  // the simulator's traffic-light camera
  bool compressed = false;  // sensor_msgs/CompressedImage on camera + "/compressed"
  std::string projector_info = "/map/map_projector_info";
  std::string vector_map = "/map/vector_map";
  std::string results = "/navee/results";
  std::string traffic_signals = "/perception/traffic_light_recognition/external/traffic_signals";

  // The topic the camera messages arrive on: camera, or camera + "/compressed" with `compressed`.
  std::string camera_topic() const;
};

// ROS type names of what arrives on each topic.
inline constexpr const char* kRouteType = "autoware_planning_msgs/msg/LaneletRoute";
inline constexpr const char* kOdometryType = "nav_msgs/msg/Odometry";
inline constexpr const char* kImageType = "sensor_msgs/msg/Image";
inline constexpr const char* kCompressedImageType = "sensor_msgs/msg/CompressedImage";
inline constexpr const char* kProjectorInfoType = "autoware_map_msgs/msg/MapProjectorInfo";
inline constexpr const char* kVectorMapType = "autoware_map_msgs/msg/LaneletMapBin";

}  // namespace navee::autoware
