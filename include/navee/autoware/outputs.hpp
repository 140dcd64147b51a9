#pragma once
// What navee publishes to Autoware per frame: its own result (navee_msgs/NaveeFrameResult on
// /navee/results) and, for the traffic-light task, Autoware's TrafficLightGroupArray for the arbiter's
// external input, one group per traffic-light regulatory element ahead on the route.

#include <navee/ros/messages.hpp>
#include <navee/runtime/frame_result.hpp>

#include <optional>
#include <string>
#include <vector>

namespace navee::autoware {

ros::NaveeFrameResult to_ros_result(const runtime::FrameResult& r, const ros::Time& stamp, const std::string& frame_id);

// The answer of `task` as traffic-light elements (red/yellow|amber/green: a solid circle of that colour,
// off: solid off; confidence = the answer's probability), for every group id, stamped with the frame's
// stamp. nullopt when the frame has no answer for the task (not run, skipped, dropped) or no group is ahead.
std::optional<ros::TrafficLightGroupArray> traffic_signals(const runtime::FrameResult& r, const std::string& task,
                                                           const std::vector<int64_t>& group_ids,
                                                           const ros::Time& stamp);

}  // namespace navee::autoware
