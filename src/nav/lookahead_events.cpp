// Finding the events of a route on the map, each placed at an arc position along the route (see
// lookahead.hpp for where each kind sits and why).

#include <navee/core/error.hpp>
#include <navee/nav/geometry.hpp>
#include <navee/nav/lookahead.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <unordered_set>

namespace navee::nav {
namespace {

struct RouteLane {
  const Lanelet* lanelet = nullptr;
  double start = 0.0;
};

std::vector<RouteLane> route_lanes(const LaneletMap& map, std::span<const Id> ids) {
  std::vector<RouteLane> lanes;
  double start = 0.0;
  for (const Id id : ids) {
    const Lanelet& ll = map.lanelet(id);  // throws naming the map and the id
    lanes.push_back(RouteLane{&ll, start});
    start += ll.length;
  }
  return lanes;
}

RouteEvent event_on(const RouteLane& lane, EventKind kind, double lanelet_arc, Id element) {
  const double s = std::clamp(lanelet_arc, 0.0, lane.lanelet->length);
  const Point2 p = point_at(lane.lanelet->centerline, s);
  RouteEvent e;
  e.kind = kind;
  e.arc_position_m = lane.start + s;
  e.lanelet_id = lane.lanelet->id;
  e.element_id = element;
  e.x = p.x;
  e.y = p.y;
  return e;
}

// Where `line` (a stop line) meets the route near route lane `home`: a crossing of the centerline of
// `home` or of its route neighbours (a stop line often lies exactly on the boundary between two route
// lanelets), else the point of `home`'s centerline nearest to the line.
RouteEvent place_on_route(const std::vector<RouteLane>& lanes, size_t home, std::span<const Point2> line,
                          EventKind kind, Id element) {
  const size_t first = home == 0 ? 0 : home - 1;
  const size_t last = std::min(lanes.size() - 1, home + 1);
  std::optional<RouteEvent> best;
  double best_gap = std::numeric_limits<double>::infinity();
  for (size_t i = first; i <= last; ++i) {
    for (const double s : crossings(lanes[i].lanelet->centerline, line)) {
      // Prefer the crossing nearest to (or on) the home lanelet.
      const double arc = lanes[i].start + s;
      const double home_end = lanes[home].start + lanes[home].lanelet->length;
      const double gap = std::max({0.0, lanes[home].start - arc, arc - home_end});
      if (gap < best_gap) {
        best_gap = gap;
        best = event_on(lanes[i], kind, s, element);
      }
    }
  }
  if (best) {
    best->lanelet_id = lanes[home].lanelet->id;  // the lanelet the element governs, not the one crossed
    return *best;
  }
  const auto& cl = lanes[home].lanelet->centerline;
  double nearest = std::numeric_limits<double>::infinity();
  double at = 0.0;
  for (const Point2 p : resample(line, std::max<size_t>(9, line.size()))) {
    const LineProjection proj = project(cl, p);
    if (proj.distance < nearest) {
      nearest = proj.distance;
      at = proj.arc_length;
    }
  }
  return event_on(lanes[home], kind, at, element);
}

std::vector<Point2> closed(std::vector<Point2> polygon) {
  if (!polygon.empty()) polygon.push_back(polygon.front());
  return polygon;
}

// Arc intervals along the route inside a polygon, merged across lanelet boundaries.
std::vector<std::pair<double, double>> inside_intervals(const std::vector<RouteLane>& lanes,
                                                        std::span<const Point2> polygon) {
  const std::vector<Point2> ring = closed(std::vector<Point2>(polygon.begin(), polygon.end()));
  std::vector<std::pair<double, double>> out;
  for (const RouteLane& lane : lanes) {
    const auto& cl = lane.lanelet->centerline;
    std::vector<double> breaks{0.0};
    for (const double s : crossings(cl, ring)) breaks.push_back(s);
    breaks.push_back(lane.lanelet->length);
    std::sort(breaks.begin(), breaks.end());
    for (size_t k = 1; k < breaks.size(); ++k) {
      const double a = breaks[k - 1];
      const double b = breaks[k];
      if (b - a < 1e-6 || !inside_polygon(polygon, point_at(cl, 0.5 * (a + b)))) continue;
      constexpr double kJoinGap = 0.5;  // metres: pieces this close are one passage through the polygon
      if (!out.empty() && lane.start + a - out.back().second < kJoinGap) {
        out.back().second = std::max(out.back().second, lane.start + b);
      } else {
        out.emplace_back(lane.start + a, lane.start + b);
      }
    }
  }
  return out;
}

// "de274-60" -> 60: Lanelet2 speed-limit signs carry the limit after the sign code.
std::optional<double> limit_from_sign_subtype(std::string_view subtype) {
  const size_t dash = subtype.rfind('-');
  if (dash == std::string_view::npos || dash + 1 >= subtype.size()) return std::nullopt;
  double v = 0.0;
  const char* begin = subtype.data() + dash + 1;
  const char* end = subtype.data() + subtype.size();
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ec != std::errc() || ptr != end || !(v > 0.0)) return std::nullopt;
  return v;
}

std::optional<double> speed_limit_of(const LaneletMap& map, const Lanelet& ll) {
  if (ll.speed_limit_kmh) return ll.speed_limit_kmh;
  for (const Id rid : ll.regulatory_elements) {
    const RegulatoryElement* re = map.find_regulatory_element(rid);
    if (re == nullptr || re->subtype != "speed_limit") continue;
    if (auto v = re->attributes.number("speed_limit")) return v;
    for (const Member& m : re->role("refers")) {
      const Way* sign = m.type == MemberType::way ? map.find_way(m.id) : nullptr;
      if (sign == nullptr) continue;
      if (auto v = sign->attributes.number("speed_limit")) return v;
      if (auto v = limit_from_sign_subtype(sign->subtype)) return v;
    }
  }
  return std::nullopt;
}

std::vector<Id> ways_of(std::span<const Member> members) {
  std::vector<Id> out;
  for (const Member& m : members) {
    if (m.type == MemberType::way) out.push_back(m.id);
  }
  return out;
}

void add_traffic_lights_and_stop_lines(const LaneletMap& map, const std::vector<RouteLane>& lanes,
                                       std::vector<RouteEvent>& out) {
  // Stop lines that belong to traffic lights are traffic-light events, never plain stop lines.
  std::unordered_set<Id> light_stop_lines;
  for (const RegulatoryElement& re : map.regulatory_elements) {
    if (re.subtype != "traffic_light") continue;
    for (const Id w : ways_of(re.role("ref_line"))) light_stop_lines.insert(w);
  }
  std::set<Id> placed_stop_lines;
  for (size_t i = 0; i < lanes.size(); ++i) {
    for (const Id rid : lanes[i].lanelet->regulatory_elements) {
      const RegulatoryElement* re = map.find_regulatory_element(rid);
      if (re == nullptr) continue;
      if (re->subtype == "traffic_light") {
        const std::vector<Id> stop_lines = ways_of(re->role("ref_line"));
        if (stop_lines.empty()) {
          // Lanelet2: without a stop line the vehicle stops at the end of the lanelet.
          out.push_back(event_on(lanes[i], EventKind::traffic_light, lanes[i].lanelet->length, re->id));
        }
        for (const Id w : stop_lines) {
          const std::vector<Point2> line = map.way_points(w);
          if (line.size() >= 2) out.push_back(place_on_route(lanes, i, line, EventKind::traffic_light, re->id));
        }
      } else if (re->subtype == "traffic_sign" || re->subtype == "stop_sign" || re->subtype == "road_marking") {
        std::vector<Id> stop_lines = ways_of(re->role("ref_line"));
        for (const Id w : ways_of(re->role("refers"))) {
          const Way* way = map.find_way(w);
          if (way != nullptr && way->type == "stop_line") stop_lines.push_back(w);
        }
        for (const Id w : stop_lines) {
          if (light_stop_lines.count(w) != 0 || !placed_stop_lines.insert(w).second) continue;
          const std::vector<Point2> line = map.way_points(w);
          if (line.size() >= 2) out.push_back(place_on_route(lanes, i, line, EventKind::stop_line, w));
        }
      }
    }
  }
  // Painted stop lines the route crosses without a regulatory element naming them.
  for (const Way& way : map.ways) {
    if (way.type != "stop_line" || light_stop_lines.count(way.id) != 0 || placed_stop_lines.count(way.id) != 0) continue;
    const std::vector<Point2> line = map.way_points(way.id);
    if (line.size() < 2) continue;
    for (const RouteLane& lane : lanes) {
      for (const double s : crossings(lane.lanelet->centerline, line)) {
        out.push_back(event_on(lane, EventKind::stop_line, s, way.id));
      }
    }
  }
}

void add_crosswalks(const LaneletMap& map, const std::vector<RouteLane>& lanes, std::vector<RouteEvent>& out) {
  std::set<Id> crosswalks;
  for (const Lanelet& ll : map.lanelets) {
    if (ll.subtype == "crosswalk") crosswalks.insert(ll.id);
  }
  for (const RouteLane& lane : lanes) {
    for (const Id rid : lane.lanelet->regulatory_elements) {
      const RegulatoryElement* re = map.find_regulatory_element(rid);
      if (re == nullptr || re->subtype != "crosswalk") continue;
      for (const Member& m : re->role("refers")) {
        if (m.type == MemberType::relation && map.find_lanelet(m.id) != nullptr) crosswalks.insert(m.id);
      }
    }
  }
  for (const Id cid : crosswalks) {
    const std::vector<Point2> polygon = lanelet_polygon(map.lanelet(cid));
    if (polygon.size() < 3) continue;
    for (const auto& [enter, leave] : inside_intervals(lanes, polygon)) {
      (void)leave;
      // Locate the lane holding the entry to compute the point.
      size_t i = 0;
      while (i + 1 < lanes.size() && lanes[i + 1].start <= enter) ++i;
      out.push_back(event_on(lanes[i], EventKind::crosswalk, enter - lanes[i].start, cid));
    }
  }
}

void add_intersections(const LaneletMap& map, const std::vector<RouteLane>& lanes, std::vector<RouteEvent>& out) {
  // Lanelets named by a right_of_way element (either role), with the element's id.
  std::unordered_map<Id, Id> under_right_of_way;
  for (const RegulatoryElement& re : map.regulatory_elements) {
    if (re.subtype != "right_of_way") continue;
    for (const char* role : {"right_of_way", "yield"}) {
      for (const Member& m : re.role(role)) {
        if (m.type == MemberType::relation) under_right_of_way.emplace(m.id, re.id);
      }
    }
  }
  for (const RouteLane& lane : lanes) {
    const Lanelet& ll = *lane.lanelet;
    Id element = 0;
    bool intersection = !ll.turn_direction.empty();
    if (const auto it = under_right_of_way.find(ll.id); it != under_right_of_way.end()) {
      intersection = true;
      element = it->second;
    }
    for (const Id rid : ll.regulatory_elements) {
      const RegulatoryElement* re = map.find_regulatory_element(rid);
      if (re != nullptr && re->subtype == "right_of_way") {
        intersection = true;
        element = re->id;
      }
    }
    if (intersection) out.push_back(event_on(lane, EventKind::intersection, 0.0, element));
  }
}

void add_speed_limit_changes(const LaneletMap& map, const std::vector<RouteLane>& lanes,
                             std::vector<RouteEvent>& out) {
  std::optional<double> last;
  for (size_t i = 0; i < lanes.size(); ++i) {
    const std::optional<double> limit = speed_limit_of(map, *lanes[i].lanelet);
    if (!limit) continue;
    if (last && std::abs(*limit - *last) > 1e-9) {
      RouteEvent e = event_on(lanes[i], EventKind::speed_limit_change, 0.0, 0);
      e.speed_limit_kmh = *limit;
      out.push_back(e);
    }
    last = limit;
  }
}

// The same element met again within a metre (a stop line found from two adjacent route lanelets) is one
// event; farther apart it is a second pass (a looping route).
std::vector<RouteEvent> without_duplicates(std::vector<RouteEvent> events) {
  sort_by_arc_position(events);
  std::vector<RouteEvent> out;
  for (const RouteEvent& e : events) {
    const bool dup = std::any_of(out.begin(), out.end(), [&](const RouteEvent& k) {
      return k.kind == e.kind && k.element_id == e.element_id && (e.element_id != 0 || k.lanelet_id == e.lanelet_id) &&
             std::abs(k.arc_position_m - e.arc_position_m) < 1.0;
    });
    if (!dup) out.push_back(e);
  }
  return out;
}

}  // namespace

std::vector<RouteEvent> collect_route_events(const LaneletMap& map, std::span<const Id> route_lanelets) {
  if (route_lanelets.empty()) fail("{}: the route has no lanelets", map.source);
  const std::vector<RouteLane> lanes = route_lanes(map, route_lanelets);
  std::vector<RouteEvent> events;
  add_traffic_lights_and_stop_lines(map, lanes, events);
  add_crosswalks(map, lanes, events);
  add_intersections(map, lanes, events);
  add_speed_limit_changes(map, lanes, events);
  events.push_back(event_on(lanes.back(), EventKind::end_of_route, lanes.back().lanelet->length, 0));
  return without_duplicates(std::move(events));
}

}  // namespace navee::nav
