#pragma once
// Route lookahead on a Lanelet2 map: where on the route the vehicle is, and what comes next.
//
// The route is a sequence of lanelets (as from RoutingGraph or `navee nav route`). Arc positions are
// metres along the route: the lengths of the route lanelets before the current one plus the projection on
// the current lanelet's centerline. Events are found once, when the lookahead is built:
//   traffic_light       each traffic_light regulatory element of a route lanelet, at its stop line
//                       (ref_line) where the route centerline crosses it (or comes nearest to it); at the
//                       lanelet's end when the element has no stop line
//   crosswalk           where the route centerline enters a crosswalk lanelet's area (every crosswalk lanelet
//                       of the map, and the lanelets that crosswalk regulatory elements of route lanelets
//                       refer to)
//   intersection        at the start of each route lanelet with turn_direction or under right_of_way
//   stop_line           stop lines of traffic_sign / stop_sign / road_marking elements of route lanelets, and
//                       every other stop_line way the route centerline crosses (not traffic-light stop lines)
//   speed_limit_change  at the start of a route lanelet whose limit (speed_limit tag, or a speed_limit
//                       element) differs from the last known limit before it
//   end_of_route        at the route's length

#include <navee/nav/events.hpp>
#include <navee/nav/map.hpp>

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace navee::nav {

struct LookaheadOptions {
  double max_lateral_distance_m = 4.0;  // a pose farther than this from every route centerline is off-route
  double max_heading_error_rad = 0.8;   // ~45 degrees between the pose's yaw and the centerline
};

// A pose matched to the route.
struct RouteMatch {
  size_t index = 0;               // into the route's lanelets
  Id lanelet_id = 0;
  double arc_position_m = 0.0;    // along the route
  double lanelet_arc_m = 0.0;     // along the matched lanelet's centerline
  double lateral_offset_m = 0.0;  // > 0 left of the centerline
  double heading_error_rad = 0.0; // yaw minus centerline heading, in (-pi, pi]
  Point2 foot;                    // the projection on the centerline
};

// All events of a route, sorted by arc position (see the header comment for where each kind sits).
// Throws navee::Error naming the map and the id when a route lanelet is not in the map.
std::vector<RouteEvent> collect_route_events(const LaneletMap& map, std::span<const Id> route_lanelets);

class RouteLookahead {
 public:
  // Keeps a reference to `map`, which must outlive the lookahead. Throws navee::Error for an empty route
  // or a lanelet id that is not in the map.
  RouteLookahead(const LaneletMap& map, std::vector<Id> route_lanelets, LookaheadOptions options = {});

  [[nodiscard]] std::span<const Id> lanelets() const { return lanelets_; }
  [[nodiscard]] double length_m() const { return starts_.back(); }
  // Arc position where route lanelet `index` starts (index == size gives the length).
  [[nodiscard]] double lanelet_start_m(size_t index) const { return starts_.at(index); }
  [[nodiscard]] const std::vector<RouteEvent>& events() const { return events_; }

  // Nearest route lanelet whose centerline is within the lateral distance and the heading gate. With a
  // previous arc position (the last match) a route that passes the same place twice resolves to the pass
  // nearest to it. nullopt when the pose is off the route.
  [[nodiscard]] std::optional<RouteMatch> match(double x, double y, double yaw,
                                                std::optional<double> previous_arc_m = std::nullopt) const;

  // Events ahead of arc_position_m within the horizon: max(horizon_m, horizon_s * speed) when both are
  // given, either one alone, everything to the end of the route when neither is. Sorted by distance.
  [[nodiscard]] std::vector<UpcomingEvent> upcoming(double arc_position_m, double speed_mps,
                                                    std::optional<double> horizon_m,
                                                    std::optional<double> horizon_s = std::nullopt) const;

  // Point on the route centerline at an arc position (clamped to the route).
  [[nodiscard]] Point2 point_at_arc(double arc_position_m) const;
  // Heading of the route centerline at an arc position.
  [[nodiscard]] double heading_at_arc(double arc_position_m) const;

 private:
  // Points into the map given to the constructor, which must outlive this object.
  std::vector<Id> lanelets_;
  std::vector<const Lanelet*> lanelet_ptrs_;
  std::vector<double> starts_;  // size lanelets + 1
  LookaheadOptions options_;
  std::vector<RouteEvent> events_;
};

}  // namespace navee::nav

namespace navee::nav {

// What `navee nav events` prints: the pose, its match on the route (null when off the route), and the
// upcoming events with distance_m and time_to_arrival_s (null when standing still). Pretty-printed JSON.
std::string lookahead_json(double x, double y, double yaw, double speed_mps, std::optional<double> horizon_m,
                           const std::optional<RouteMatch>& match, std::span<const UpcomingEvent> upcoming,
                           double route_length_m);

}  // namespace navee::nav
