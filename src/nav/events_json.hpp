#pragma once
// JSON of route events, shared by the lookahead output and the replay timeline (internal to navee_nav).

#include <navee/nav/events.hpp>

#include <nlohmann/json.hpp>

#include <cmath>

namespace navee::nav {

// Rounded to the millimetre: the map is not more precise, and the output stays readable.
inline double json_metres(double v) { return std::round(v * 1000.0) / 1000.0; }

inline nlohmann::ordered_json event_json(const RouteEvent& e) {
  nlohmann::ordered_json j;
  j["kind"] = std::string(to_string(e.kind));
  j["arc_position_m"] = json_metres(e.arc_position_m);
  j["lanelet_id"] = e.lanelet_id;
  j["element_id"] = e.element_id == 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(e.element_id);
  j["x"] = json_metres(e.x);
  j["y"] = json_metres(e.y);
  if (e.speed_limit_kmh) j["speed_limit_kmh"] = *e.speed_limit_kmh;
  return j;
}

inline nlohmann::ordered_json upcoming_json(const UpcomingEvent& u) {
  nlohmann::ordered_json j = event_json(u.event);
  j["distance_m"] = json_metres(u.distance_m);
  j["time_to_arrival_s"] = u.time_to_arrival_s ? nlohmann::ordered_json(std::round(*u.time_to_arrival_s * 1000.0) / 1000.0)
                                               : nlohmann::ordered_json(nullptr);
  return j;
}

}  // namespace navee::nav
