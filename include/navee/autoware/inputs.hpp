#pragma once
// Autoware messages into what the online runtime takes: the route's lanelet ids, poses in the map frame,
// camera frames. Live DDS samples and rosbag2 records go through the same functions.

#include <navee/nav/map.hpp>
#include <navee/nav/trajectory.hpp>
#include <navee/ros/messages.hpp>
#include <navee/runtime/frame_result.hpp>

#include <string>
#include <vector>

namespace navee::autoware {

// The lanes the route follows: each segment's preferred primitive, in order. Throws navee::Error naming
// `source` for an empty route, or (with a map) a lanelet the map does not have.
std::vector<nav::Id> route_lanelets(const ros::LaneletRoute& route, const std::string& source,
                                    const nav::LaneletMap* map = nullptr);

// Pose in the map frame (Autoware's kinematic state: header.frame_id "map"), yaw from the quaternion,
// speed from the twist (in the child frame, base_link: forward and lateral).
nav::TrajectoryPoint pose_from_odometry(const ros::Odometry& odometry);

// A camera frame holding the message's image; t_s is the header stamp, camera its frame_id, `name` what
// errors and frames.jsonl call it.
runtime::CameraFrame frame_from_image(ros::Image&& image, std::string name, int64_t index);
runtime::CameraFrame frame_from_compressed(ros::CompressedImage&& image, std::string name, int64_t index);

}  // namespace navee::autoware
