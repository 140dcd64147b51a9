// RouteLookahead on the Autoware sample map: a drive over its two signalised intersections.

#include <navee/core/error.hpp>
#include <navee/nav/geometry.hpp>
#include <navee/nav/lookahead.hpp>
#include <navee/nav/osm_loader.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "sample_route.hpp"
#include "support/shared_data.hpp"

namespace {

using namespace navee::nav;

using test_data::kMap;
using test_data::kRoute;
using test_data::sample_map;

std::vector<RouteEvent> of_kind(std::span<const RouteEvent> events, EventKind kind) {
  std::vector<RouteEvent> out;
  for (const RouteEvent& e : events) {
    if (e.kind == kind) out.push_back(e);
  }
  return out;
}

TEST(LookaheadSampleMap, RouteStartsAreCumulativeLaneletLengths) {
  NAVEE_REQUIRE_SHARED(kMap);
  const RouteLookahead la(sample_map(), kRoute);
  double sum = 0.0;
  for (size_t i = 0; i < kRoute.size(); ++i) {
    EXPECT_NEAR(la.lanelet_start_m(i), sum, 1e-9);
    sum += sample_map().lanelet(kRoute[i]).length;
  }
  EXPECT_NEAR(la.length_m(), sum, 1e-9);
  EXPECT_GT(la.length_m(), 80.0);
}

TEST(LookaheadSampleMap, TrafficLightsComeInRouteOrderAtTheirStopLines) {
  NAVEE_REQUIRE_SHARED(kMap);
  const LaneletMap& map = sample_map();
  const RouteLookahead la(map, kRoute);

  // Expected, derived from the map itself: the traffic_light elements of the route lanelets, in order.
  std::vector<Id> expected;
  std::map<Id, size_t> governed_index;
  for (size_t i = 0; i < kRoute.size(); ++i) {
    for (const Id rid : map.lanelet(kRoute[i]).regulatory_elements) {
      if (map.regulatory_element(rid).subtype == "traffic_light") {
        expected.push_back(rid);
        governed_index[rid] = i;
      }
    }
  }
  ASSERT_EQ(expected.size(), 2U) << "the route was chosen to pass two signalised intersections";

  const auto lights = of_kind(la.events(), EventKind::traffic_light);
  ASSERT_EQ(lights.size(), expected.size());
  for (size_t k = 0; k < lights.size(); ++k) {
    const RouteEvent& e = lights[k];
    EXPECT_EQ(e.element_id, expected[k]);
    const size_t i = governed_index[e.element_id];
    EXPECT_EQ(e.lanelet_id, kRoute[i]);
    // On the stop line ...
    const auto& re = map.regulatory_element(e.element_id);
    ASSERT_FALSE(re.role("ref_line").empty());
    const auto stop_line = map.way_points(re.role("ref_line").front().id);
    EXPECT_LT(project(stop_line, Point2{e.x, e.y}).distance, 0.5) << "light " << e.element_id;
    // ... which lies where the governed lanelet begins, i.e. at the end of the lanelet before it.
    EXPECT_NEAR(e.arc_position_m, la.lanelet_start_m(i), 2.0) << "light " << e.element_id;
    // And the event point is on the route's centerline there.
    const Point2 on_route = la.point_at_arc(e.arc_position_m);
    EXPECT_LT(distance(on_route, Point2{e.x, e.y}), 0.05);
  }
  EXPECT_LT(lights[0].arc_position_m, lights[1].arc_position_m);
}

TEST(LookaheadSampleMap, CrosswalksAreWhereTheRouteEntersThem) {
  NAVEE_REQUIRE_SHARED(kMap);
  const LaneletMap& map = sample_map();
  const RouteLookahead la(map, kRoute);
  const auto crosswalks = of_kind(la.events(), EventKind::crosswalk);
  ASSERT_GE(crosswalks.size(), 1U);
  const double first_light = of_kind(la.events(), EventKind::traffic_light).front().arc_position_m;
  for (const RouteEvent& e : crosswalks) {
    const Lanelet& cw = map.lanelet(e.element_id);
    EXPECT_EQ(cw.subtype, "crosswalk");
    auto ring = lanelet_polygon(cw);
    ring.push_back(ring.front());
    // On the crosswalk's outline, with the route inside just after it and outside just before it.
    EXPECT_LT(project(ring, Point2{e.x, e.y}).distance, 0.05);
    EXPECT_TRUE(inside_polygon(lanelet_polygon(cw), la.point_at_arc(e.arc_position_m + 0.3)));
    EXPECT_FALSE(inside_polygon(lanelet_polygon(cw), la.point_at_arc(e.arc_position_m - 0.3)));
    // The crosswalks of the first junction lie behind its stop line.
    EXPECT_GT(e.arc_position_m, first_light);
  }
}

TEST(LookaheadSampleMap, IntersectionsSpeedLimitAndEndOfRoute) {
  NAVEE_REQUIRE_SHARED(kMap);
  const LaneletMap& map = sample_map();
  const RouteLookahead la(map, kRoute);
  std::set<Id> expected;
  for (const Id id : kRoute) {
    if (!map.lanelet(id).turn_direction.empty()) expected.insert(id);
  }
  std::set<Id> got;
  for (const RouteEvent& e : of_kind(la.events(), EventKind::intersection)) {
    got.insert(e.lanelet_id);
    const size_t i = static_cast<size_t>(std::find(kRoute.begin(), kRoute.end(), e.lanelet_id) - kRoute.begin());
    EXPECT_NEAR(e.arc_position_m, la.lanelet_start_m(i), 1e-9);
  }
  EXPECT_EQ(got, expected);

  const auto limits = of_kind(la.events(), EventKind::speed_limit_change);
  ASSERT_EQ(limits.size(), 1U);
  EXPECT_EQ(limits[0].lanelet_id, 10848);
  ASSERT_TRUE(limits[0].speed_limit_kmh.has_value());
  EXPECT_DOUBLE_EQ(*limits[0].speed_limit_kmh, *map.lanelet(10848).speed_limit_kmh);

  const auto ends = of_kind(la.events(), EventKind::end_of_route);
  ASSERT_EQ(ends.size(), 1U);
  EXPECT_NEAR(ends[0].arc_position_m, la.length_m(), 1e-9);
  EXPECT_EQ(la.events().back().kind, EventKind::end_of_route);
  for (size_t k = 1; k < la.events().size(); ++k) {
    EXPECT_LE(la.events()[k - 1].arc_position_m, la.events()[k].arc_position_m);
  }
}

TEST(LookaheadSampleMap, DrivingAlongTheCenterlineDistancesDecrease) {
  NAVEE_REQUIRE_SHARED(kMap);
  const RouteLookahead la(sample_map(), kRoute);
  constexpr double kSpeed = 5.0;
  std::map<std::pair<int, Id>, double> last_distance;  // per (kind, element) while it is ahead
  std::optional<double> previous_arc;
  size_t matched = 0;
  for (double s = 0.25; s < la.length_m() - 0.25; s += 0.5) {
    const Point2 p = la.point_at_arc(s);
    // A slightly noisy pose: 0.3 m left of the centerline, yaw 0.1 rad off.
    const double h = la.heading_at_arc(s);
    const double x = p.x - 0.3 * std::sin(h);
    const double y = p.y + 0.3 * std::cos(h);
    const auto m = la.match(x, y, h + 0.1, previous_arc);
    ASSERT_TRUE(m.has_value()) << "pose at arc " << s << " did not match the route";
    ++matched;
    EXPECT_NEAR(m->arc_position_m, s, 0.5) << "at arc " << s;
    EXPECT_NEAR(m->lateral_offset_m, 0.3, 0.1) << "at arc " << s;
    previous_arc = m->arc_position_m;

    const auto ahead = la.upcoming(m->arc_position_m, kSpeed, 60.0);
    for (size_t k = 0; k < ahead.size(); ++k) {
      const UpcomingEvent& u = ahead[k];
      if (k > 0) {
        EXPECT_LE(ahead[k - 1].distance_m, u.distance_m);
      }
      EXPECT_LE(u.distance_m, 60.0);
      EXPECT_NEAR(u.distance_m, u.event.arc_position_m - m->arc_position_m, 1e-9);
      ASSERT_TRUE(u.time_to_arrival_s.has_value());
      EXPECT_NEAR(*u.time_to_arrival_s, u.distance_m / kSpeed, 1e-9);
      const auto key = std::make_pair(static_cast<int>(u.event.kind), u.event.element_id);
      if (const auto it = last_distance.find(key); it != last_distance.end()) {
        EXPECT_LT(u.distance_m, it->second) << to_string(u.event.kind) << " " << u.event.element_id << " at arc " << s;
      }
      last_distance[key] = u.distance_m;
    }
  }
  EXPECT_GT(matched, 150U);
  // Both lights and a crosswalk were seen ahead at some point.
  size_t lights = 0;
  size_t crosswalks = 0;
  for (const auto& [key, d] : last_distance) {
    lights += key.first == static_cast<int>(EventKind::traffic_light) ? 1 : 0;
    crosswalks += key.first == static_cast<int>(EventKind::crosswalk) ? 1 : 0;
  }
  EXPECT_EQ(lights, 2U);
  EXPECT_GE(crosswalks, 1U);
}

TEST(LookaheadSampleMap, StandstillAndHorizonInSeconds) {
  NAVEE_REQUIRE_SHARED(kMap);
  const RouteLookahead la(sample_map(), kRoute);
  for (const UpcomingEvent& u : la.upcoming(0.0, 0.0, std::nullopt)) {
    EXPECT_FALSE(u.time_to_arrival_s.has_value());
  }
  EXPECT_EQ(la.upcoming(0.0, 0.0, std::nullopt).size(), la.events().size());
  // 10 m/s for 3 s reaches 30 m: the first light (26.5 m) but nothing at the second junction.
  const auto ahead = la.upcoming(0.0, 10.0, std::nullopt, 3.0);
  ASSERT_FALSE(ahead.empty());
  for (const UpcomingEvent& u : ahead) {
    EXPECT_LE(u.distance_m, 30.0);
  }
  EXPECT_EQ(ahead.front().event.kind, EventKind::traffic_light);
}

TEST(LookaheadSampleMap, PosesOffTheRouteOrAgainstItDoNotMatch) {
  NAVEE_REQUIRE_SHARED(kMap);
  const RouteLookahead la(sample_map(), kRoute);
  const Point2 p = la.point_at_arc(10.0);
  const double h = la.heading_at_arc(10.0);
  EXPECT_TRUE(la.match(p.x, p.y, h).has_value());
  EXPECT_FALSE(la.match(p.x, p.y, h + std::numbers::pi).has_value());  // driving against the lane
  EXPECT_FALSE(la.match(p.x + 50.0, p.y + 50.0, h).has_value());     // far off the route
  EXPECT_FALSE(la.match(std::nan(""), p.y, h).has_value());
}

TEST(LookaheadSampleMap, UnknownLaneletIsAnErrorNamingIt) {
  NAVEE_REQUIRE_SHARED(kMap);
  try {
    const RouteLookahead la(sample_map(), {113, 987654321});
    FAIL() << "expected an error";
  } catch (const navee::Error& e) {
    EXPECT_NE(std::string(e.what()).find("987654321"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RouteLookahead(sample_map(), {}), navee::Error);
}

}  // namespace
