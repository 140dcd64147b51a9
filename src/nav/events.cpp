// Route events: names, time to arrival and the horizon filter shared by the lookahead and the contexts.

#include <navee/nav/events.hpp>

#include <algorithm>
#include <cmath>

namespace navee::nav {

std::string_view to_string(EventKind kind) {
  switch (kind) {
    case EventKind::traffic_light: return "traffic_light";
    case EventKind::crosswalk: return "crosswalk";
    case EventKind::intersection: return "intersection";
    case EventKind::stop_line: return "stop_line";
    case EventKind::speed_limit_change: return "speed_limit_change";
    case EventKind::end_of_route: return "end_of_route";
  }
  return "unknown";
}

std::optional<EventKind> event_kind_from_string(std::string_view name) {
  for (const EventKind kind : kAllEventKinds) {
    if (to_string(kind) == name) return kind;
  }
  return std::nullopt;
}

std::optional<double> time_to_arrival(double distance_m, double speed_mps) {
  if (!(speed_mps > kStandstillSpeed)) return std::nullopt;  // also rejects NaN
  return distance_m / speed_mps;
}

std::optional<double> horizon_reach(std::optional<double> horizon_m, std::optional<double> horizon_s,
                                    double speed_mps) {
  std::optional<double> reach;
  if (horizon_m) reach = *horizon_m;
  if (horizon_s) {
    const double by_time = *horizon_s * std::max(0.0, std::isfinite(speed_mps) ? speed_mps : 0.0);
    reach = reach ? std::max(*reach, by_time) : by_time;
  }
  return reach;
}

std::vector<UpcomingEvent> upcoming_events(std::span<const RouteEvent> events, double arc_position_m,
                                           double speed_mps, double reach_m) {
  std::vector<UpcomingEvent> out;
  for (const RouteEvent& e : events) {
    const double d = e.arc_position_m - arc_position_m;
    if (d < 0.0 || d > reach_m) continue;
    out.push_back(UpcomingEvent{e, d, time_to_arrival(d, speed_mps)});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const UpcomingEvent& a, const UpcomingEvent& b) { return a.distance_m < b.distance_m; });
  return out;
}

void sort_by_arc_position(std::vector<RouteEvent>& events) {
  std::stable_sort(events.begin(), events.end(), [](const RouteEvent& a, const RouteEvent& b) {
    return a.arc_position_m < b.arc_position_m;
  });
}

}  // namespace navee::nav
