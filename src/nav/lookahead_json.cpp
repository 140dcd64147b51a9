// `navee nav events` output.

#include <navee/nav/lookahead.hpp>

#include "events_json.hpp"

namespace navee::nav {

std::string lookahead_json(double x, double y, double yaw, double speed_mps, std::optional<double> horizon_m,
                           const std::optional<RouteMatch>& match, std::span<const UpcomingEvent> upcoming,
                           double route_length_m) {
  nlohmann::ordered_json j;
  j["pose"] = {{"x", x}, {"y", y}, {"yaw", yaw}, {"speed_mps", speed_mps}};
  j["horizon_m"] = horizon_m ? nlohmann::ordered_json(*horizon_m) : nlohmann::ordered_json(nullptr);
  j["route_length_m"] = json_metres(route_length_m);
  if (match) {
    j["match"] = {{"lanelet_id", match->lanelet_id},
                  {"route_index", match->index},
                  {"arc_position_m", json_metres(match->arc_position_m)},
                  {"lanelet_arc_m", json_metres(match->lanelet_arc_m)},
                  {"lateral_offset_m", json_metres(match->lateral_offset_m)},
                  {"heading_error_rad", std::round(match->heading_error_rad * 1e4) / 1e4}};
  } else {
    j["match"] = nullptr;
  }
  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  for (const UpcomingEvent& u : upcoming) events.push_back(upcoming_json(u));
  j["events"] = std::move(events);
  return j.dump(2) + "\n";
}

}  // namespace navee::nav
