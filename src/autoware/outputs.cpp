#include <navee/autoware/outputs.hpp>

#include <cmath>

namespace navee::autoware {

ros::NaveeFrameResult to_ros_result(const runtime::FrameResult& r, const ros::Time& stamp, const std::string& frame_id) {
  ros::NaveeFrameResult m;
  m.header.stamp = stamp;
  m.header.frame_id = frame_id;
  m.context = r.context;
  m.next_context = r.next_context.value_or("");
  if (r.next_distance_m) m.next_distance_m = float(*r.next_distance_m);
  if (r.pose_age_s) m.pose_age_s = float(*r.pose_age_s);
  for (const auto& t : r.tasks) {
    ros::NaveeTaskResult rt;
    rt.task = t.task;
    rt.planned_exit = t.planned_exit;
    rt.exit_layer = t.exit_layer;
    rt.label = t.label;
    for (const auto& [label, p] : t.probs) {
      rt.labels.push_back(label);
      rt.probabilities.push_back(float(p));
    }
    rt.confidence = float(t.confidence);
    rt.fallback = t.fallback;
    rt.fallback_reason = t.fallback_reason;
    if (t.roi) {
      rt.has_roi = true;
      rt.roi.x_offset = uint32_t(std::max(0.0, std::round(t.roi->x)));
      rt.roi.y_offset = uint32_t(std::max(0.0, std::round(t.roi->y)));
      rt.roi.width = uint32_t(std::max(0.0, std::round(t.roi->width)));
      rt.roi.height = uint32_t(std::max(0.0, std::round(t.roi->height)));
    }
    rt.ms = float(t.ms);
    m.tasks.push_back(std::move(rt));
  }
  m.deepest_exit = r.deepest_exit;
  m.late = r.late;
  m.decode_ms = float(r.latency.decode_ms);
  m.preprocess_ms = float(r.latency.preprocess_ms);
  m.vision_ms = float(r.latency.vision_ms);
  m.prefill_ms = float(r.latency.prefill_ms);
  m.tasks_ms = float(r.latency.tasks_ms);
  m.total_ms = float(r.latency.total_ms);
  return m;
}

std::optional<ros::TrafficLightGroupArray> traffic_signals(const runtime::FrameResult& r, const std::string& task,
                                                           const std::vector<int64_t>& group_ids,
                                                           const ros::Time& stamp) {
  if (r.dropped || group_ids.empty()) return std::nullopt;
  const runtime::TaskResult* answer = nullptr;
  for (const auto& t : r.tasks)
    if (t.task == task && t.exit_layer > 0 && !t.label.empty()) {
      // With several ROIs the most confident answer speaks for the group (one light per approach).
      if (answer == nullptr || t.confidence > answer->confidence) answer = &t;
    }
  if (answer == nullptr) return std::nullopt;
  using E = ros::TrafficLightElement;
  E element;
  element.shape = E::CIRCLE;
  element.status = E::SOLID_ON;
  element.confidence = float(answer->confidence);
  const std::string& l = answer->label;
  if (l == "red") element.color = E::RED;
  else if (l == "yellow" || l == "amber") element.color = E::AMBER;
  else if (l == "green") element.color = E::GREEN;
  else if (l == "off") element.status = E::SOLID_OFF;
  else return std::nullopt;  // a label Autoware has no colour for: say nothing rather than something wrong
  ros::TrafficLightGroupArray out;
  out.stamp = stamp;
  for (int64_t id : group_ids) out.traffic_light_groups.push_back({id, {element}, {}});
  return out;
}

}  // namespace navee::autoware
