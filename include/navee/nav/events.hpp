#pragma once
// Route events: the things on a route that change what the vehicle has to look at (a traffic light's stop
// line, a crosswalk, an intersection, ...), each placed at an arc position along the route. The lookahead
// (lookahead.hpp) finds them on a Lanelet2 map; the scene-context rules (scene_context.hpp) consume them.
// This header does not know the map model, so the context logic can be used and tested without a map.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::nav {

enum class EventKind {
  traffic_light,       // at the stop line of a traffic_light regulatory element of a route lanelet
  crosswalk,           // where the route centerline enters a crosswalk's area
  intersection,        // start of a route lanelet with turn_direction or under a right_of_way element
  stop_line,           // stop sign / road-marking stop line that the route crosses
  speed_limit_change,  // start of a route lanelet whose speed limit differs from the previous one
  end_of_route,
};

inline constexpr EventKind kAllEventKinds[] = {EventKind::traffic_light,      EventKind::crosswalk,
                                               EventKind::intersection,       EventKind::stop_line,
                                               EventKind::speed_limit_change, EventKind::end_of_route};

// The snake_case name used in JSON and YAML ("traffic_light", "speed_limit_change", ...).
std::string_view to_string(EventKind kind);
// Inverse of to_string; nullopt for an unknown name.
std::optional<EventKind> event_kind_from_string(std::string_view name);

// One event fixed on the route.
struct RouteEvent {
  EventKind kind = EventKind::end_of_route;
  double arc_position_m = 0.0;  // metres from the start of the route (first lanelet's centerline start)
  int64_t lanelet_id = 0;       // the route lanelet it belongs to (for regulatory elements: the one they govern)
  int64_t element_id = 0;       // regulatory element, crosswalk lanelet or stop-line way; 0 when none
  double x = 0.0;               // map metres, where the route centerline meets the event
  double y = 0.0;
  std::optional<double> speed_limit_kmh;  // speed_limit_change only: the new limit
};

// An event seen from the vehicle: how far ahead and how soon.
struct UpcomingEvent {
  RouteEvent event;
  double distance_m = 0.0;                // along the route, >= 0
  std::optional<double> time_to_arrival_s;  // distance / speed; nullopt when the vehicle stands still
};

// Speeds at or below this count as standing still (no time to arrival).
inline constexpr double kStandstillSpeed = 1e-3;

// Time to cover distance_m at speed_mps: nullopt when standing still.
std::optional<double> time_to_arrival(double distance_m, double speed_mps);

// The reach of a horizon given in metres and/or seconds at the current speed: the larger of the two when
// both are given (look at least this far and at least this long ahead); nullopt when neither is given.
std::optional<double> horizon_reach(std::optional<double> horizon_m, std::optional<double> horizon_s,
                                    double speed_mps);

// The events of `events` (sorted or not) that lie ahead of arc_position_m within reach_m, sorted by distance
// (ties keep the input order). An event exactly at the current position counts as ahead.
std::vector<UpcomingEvent> upcoming_events(std::span<const RouteEvent> events, double arc_position_m,
                                           double speed_mps, double reach_m);

// Sorts by arc position (stable), the order the vehicle meets the events in.
void sort_by_arc_position(std::vector<RouteEvent>& events);

}  // namespace navee::nav
