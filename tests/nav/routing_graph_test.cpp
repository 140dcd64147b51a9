// Routing graph on both real maps: successor and neighbour relations checked against the geometry,
// shortest routes checked against an independent Bellman-Ford, lane changes, Autoware id routes.

#include <navee/core/error.hpp>
#include <navee/nav/geometry.hpp>
#include <navee/nav/osm_loader.hpp>
#include <navee/nav/routing.hpp>

#include "support/shared_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>

namespace nav = navee::nav;

namespace {
const char* kAutoware = "fixtures/maps/autoware_sample_map.osm";
const char* kLanelet2 = "fixtures/maps/lanelet2_mapping_example.osm";

bool contains(std::span<const nav::Id> ids, nav::Id id) { return std::find(ids.begin(), ids.end(), id) != ids.end(); }

// The route is connected lanelet by lanelet as its transitions say, and its length is the sum.
void expect_connected(const nav::RoutingGraph& g, const nav::Route& r) {
  ASSERT_EQ(r.transitions.size() + 1, r.lanelets.size());
  double sum = 0.0;
  for (size_t i = 0; i < r.lanelets.size(); ++i) {
    sum += g.map().lanelet(r.lanelets[i]).length;
    if (i == 0) continue;
    const nav::Id a = r.lanelets[i - 1];
    const nav::Id b = r.lanelets[i];
    switch (r.transitions[i - 1]) {
      case nav::Transition::successor: EXPECT_TRUE(contains(g.successors(a), b)) << a << " -> " << b; break;
      case nav::Transition::lane_change_left:
        ASSERT_TRUE(g.left(a).has_value());
        EXPECT_EQ(g.left(a)->lanelet, b);
        EXPECT_TRUE(g.left(a)->lane_change_allowed);
        break;
      case nav::Transition::lane_change_right:
        ASSERT_TRUE(g.right(a).has_value());
        EXPECT_EQ(g.right(a)->lanelet, b);
        EXPECT_TRUE(g.right(a)->lane_change_allowed);
        break;
    }
  }
  EXPECT_NEAR(r.length_m, sum, 1e-9);
}

// Successors agree with the geometry: for every pair of routable lanelets, an edge exists exactly when
// both bound ends meet both bound starts (shared node ids).
void expect_successors_match_geometry(const nav::LaneletMap& map, const nav::RoutingGraph& g) {
  auto end_ids = [&](const nav::Lanelet& ll, bool start) {
    auto pick = [&](nav::Id way, bool inverted) {
      const auto& nodes = map.way(way).nodes;
      return (start != inverted) ? nodes.front() : nodes.back();
    };
    return std::pair{pick(ll.left_bound, ll.left_inverted), pick(ll.right_bound, ll.right_inverted)};
  };
  size_t edges = 0;
  for (const auto& a : map.lanelets) {
    if (!g.routable(a.id)) continue;
    for (const auto& b : map.lanelets) {
      if (!g.routable(b.id) || a.id == b.id) continue;
      const bool shares = end_ids(a, false) == end_ids(b, true);
      if (shares) {
        ++edges;
        EXPECT_TRUE(contains(g.successors(a.id), b.id)) << a.id << " -> " << b.id;
        EXPECT_TRUE(contains(g.predecessors(b.id), a.id)) << a.id << " -> " << b.id;
      } else if (contains(g.successors(a.id), b.id)) {
        // Not by node id, so by position within the 1 cm tolerance.
        EXPECT_LT(nav::distance(a.left_points.back(), b.left_points.front()), 0.011) << a.id << " -> " << b.id;
        EXPECT_LT(nav::distance(a.right_points.back(), b.right_points.front()), 0.011) << a.id << " -> " << b.id;
      }
    }
  }
  EXPECT_GT(edges, 0u);
}

// Independent shortest distance (Bellman-Ford over the graph's own edges, lane changes with the penalty).
double reference_cost(const nav::RoutingGraph& g, nav::Id from, nav::Id to, double lane_change_cost) {
  std::map<nav::Id, double> d;
  for (const auto& ll : g.map().lanelets)
    if (g.routable(ll.id)) d[ll.id] = std::numeric_limits<double>::infinity();
  d[from] = g.map().lanelet(from).length;
  for (size_t round = 0; round < d.size(); ++round) {
    bool changed = false;
    for (auto& [id, cost] : d) {
      if (!std::isfinite(cost)) continue;
      auto relax = [&](nav::Id next, double extra) {
        const double c = cost + g.map().lanelet(next).length + extra;
        if (c < d[next] - 1e-12) {
          d[next] = c;
          changed = true;
        }
      };
      for (nav::Id s : g.successors(id)) relax(s, 0.0);
      if (auto l = g.left(id); l && l->lane_change_allowed && !l->opposite) relax(l->lanelet, lane_change_cost);
      if (auto r = g.right(id); r && r->lane_change_allowed && !r->opposite) relax(r->lanelet, lane_change_cost);
    }
    if (!changed) break;
  }
  return d[to];
}

double route_cost(const nav::Route& r, double lane_change_cost) {
  double c = r.length_m;
  for (auto t : r.transitions)
    if (t != nav::Transition::successor) c += lane_change_cost;
  return c;
}

}  // namespace

TEST(NavRouting, AutowareSuccessorsMatchGeometry) {
  NAVEE_REQUIRE_SHARED(kAutoware);
  const auto map = nav::load_file(navee::test::shared_path(kAutoware));
  const nav::RoutingGraph g(map);
  expect_successors_match_geometry(map, g);
  // Crosswalks and road shoulders are not for routing cars.
  for (const auto& ll : map.lanelets) {
    if (ll.subtype == "crosswalk" || ll.subtype == "road_shoulder") {
      EXPECT_FALSE(g.routable(ll.id)) << ll.id;
    }
    if (ll.subtype == "road") {
      EXPECT_TRUE(g.routable(ll.id)) << ll.id;
    }
  }
}

TEST(NavRouting, Lanelet2ExampleSuccessorsMatchGeometry) {
  NAVEE_REQUIRE_SHARED(kLanelet2);
  const auto map = nav::load_file(navee::test::shared_path(kLanelet2));
  const nav::RoutingGraph g(map);
  expect_successors_match_geometry(map, g);
}

TEST(NavRouting, AutowareRouteThroughIntersections) {
  NAVEE_REQUIRE_SHARED(kAutoware);
  const auto map = nav::load_file(navee::test::shared_path(kAutoware));
  const nav::RoutingGraph g(map);
  // 125 -> 49 (straight through the first intersection) -> ... -> 16 (right turn) -> 10839.
  const auto route = g.shortest_route(125, 10839);
  ASSERT_TRUE(route.has_value());
  EXPECT_EQ(route->lanelets, (std::vector<nav::Id>{125, 49, 116, 9183, 9494, 9463, 9107, 16, 10839}));
  expect_connected(g, *route);
  EXPECT_NEAR(route_cost(*route, 5.0), reference_cost(g, 125, 10839, 5.0), 1e-9);
  // Opposite-direction lanes share the centre line (Japan drives on the left: oncoming on the right).
  ASSERT_TRUE(g.right(13).has_value());
  EXPECT_EQ(g.right(13)->lanelet, 14);
  EXPECT_TRUE(g.right(13)->opposite);
  EXPECT_FALSE(g.right(13)->lane_change_allowed);
}

TEST(NavRouting, ShortestRoutesAreOptimalOnBothMaps) {
  NAVEE_REQUIRE_SHARED(kAutoware);
  NAVEE_REQUIRE_SHARED(kLanelet2);
  for (const char* rel : {kAutoware, kLanelet2}) {
    const auto map = nav::load_file(navee::test::shared_path(rel));
    const nav::RoutingGraph g(map);
    std::vector<nav::Id> ids;
    for (const auto& ll : map.lanelets)
      if (g.routable(ll.id)) ids.push_back(ll.id);
    ASSERT_GT(ids.size(), 10u);
    size_t found = 0;
    for (size_t i = 0; i < ids.size(); i += 7) {
      for (size_t j = 3; j < ids.size(); j += 11) {
        const auto r = g.shortest_route(ids[i], ids[j]);
        const double ref = reference_cost(g, ids[i], ids[j], 5.0);
        if (!r) {
          EXPECT_FALSE(std::isfinite(ref)) << ids[i] << " -> " << ids[j];
          continue;
        }
        ++found;
        EXPECT_EQ(r->lanelets.front(), ids[i]);
        EXPECT_EQ(r->lanelets.back(), ids[j]);
        expect_connected(g, *r);
        EXPECT_NEAR(route_cost(*r, 5.0), ref, 1e-6) << ids[i] << " -> " << ids[j];
      }
    }
    EXPECT_GT(found, 5u) << rel;
  }
}

TEST(NavRouting, Lanelet2ExampleLaneChanges) {
  NAVEE_REQUIRE_SHARED(kLanelet2);
  const auto map = nav::load_file(navee::test::shared_path(kLanelet2));
  const nav::RoutingGraph g(map);
  // Three parallel lanes 44962 | 44964 | 44966 separated by dashed lines.
  ASSERT_TRUE(g.left(44962).has_value());
  EXPECT_EQ(g.left(44962)->lanelet, 44964);
  EXPECT_TRUE(g.left(44962)->lane_change_allowed);
  // Every same-direction neighbour pair: permission follows the shared line's marking.
  size_t checked = 0;
  for (const auto& ll : map.lanelets) {
    for (bool left_side : {true, false}) {
      const auto n = left_side ? g.left(ll.id) : g.right(ll.id);
      if (!n || n->opposite) continue;
      const nav::Way& line = map.way(left_side ? ll.left_bound : ll.right_bound);
      if (line.attributes.contains("lane_change")) continue;
      if (line.subtype == "dashed") {
        EXPECT_TRUE(n->lane_change_allowed) << ll.id;
      }
      if (line.subtype == "solid" || line.type == "virtual" || line.type == "curbstone") {
        EXPECT_FALSE(n->lane_change_allowed) << ll.id;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 10u);
  // A route that needs a lane change uses one.
  const auto r = g.shortest_route(44962, 44970);
  ASSERT_TRUE(r.has_value());
  expect_connected(g, *r);
  EXPECT_NE(std::find(r->transitions.begin(), r->transitions.end(), nav::Transition::lane_change_left),
            r->transitions.end());
}

TEST(NavRouting, NoRouteAndBadIds) {
  NAVEE_REQUIRE_SHARED(kAutoware);
  const auto map = nav::load_file(navee::test::shared_path(kAutoware));
  const nav::RoutingGraph g(map);
  // 10839 is a dead end at the map's border.
  EXPECT_TRUE(g.successors(10839).empty());
  EXPECT_FALSE(g.shortest_route(10839, 125).has_value());
  EXPECT_THROW((void)g.shortest_route(125, 987654), navee::Error);
  nav::Id crosswalk = 0;
  for (const auto& ll : map.lanelets)
    if (ll.subtype == "crosswalk") crosswalk = ll.id;
  ASSERT_NE(crosswalk, 0);
  EXPECT_THROW((void)g.shortest_route(125, crosswalk), navee::Error);
  const auto same = g.shortest_route(125, 125);
  ASSERT_TRUE(same.has_value());
  EXPECT_EQ(same->lanelets, std::vector<nav::Id>{125});
}

TEST(NavRouting, RouteFromAutowareIds) {
  NAVEE_REQUIRE_SHARED(kAutoware);
  const auto map = nav::load_file(navee::test::shared_path(kAutoware));
  const nav::RoutingGraph g(map);
  const std::vector<nav::Id> ids{125, 49, 116, 9183};
  const nav::Route r = g.route_from_ids(ids);
  EXPECT_EQ(r.lanelets, ids);
  expect_connected(g, r);
  try {
    (void)g.route_from_ids(std::vector<nav::Id>{125, 116});
    FAIL() << "expected navee::Error";
  } catch (const navee::Error& e) {
    EXPECT_NE(std::string(e.what()).find("116"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("125"), std::string::npos);
  }
  EXPECT_THROW((void)g.route_from_ids(std::vector<nav::Id>{125, 4242}), navee::Error);
  EXPECT_THROW((void)g.route_from_ids(std::vector<nav::Id>{}), navee::Error);
}

TEST(NavRouting, RouteBetweenPoses) {
  NAVEE_REQUIRE_SHARED(kAutoware);
  const auto map = nav::load_file(navee::test::shared_path(kAutoware));
  const nav::RoutingGraph g(map);
  auto pose_on = [&](nav::Id id, bool reversed) {
    const auto& c = map.lanelet(id).centerline;
    const double s = nav::polyline_length(c) / 2;
    const nav::Point2 p = nav::point_at(c, s);
    const double yaw = nav::heading_at(c, s) + (reversed ? 3.14159265 : 0.0);
    return nav::Pose{p.x, p.y, yaw};
  };
  EXPECT_EQ(g.match(pose_on(125, false)), 125);
  // Facing the other way the pose belongs to the oncoming lane, never to 125.
  EXPECT_NE(g.match(pose_on(125, true)), std::optional<nav::Id>(125));
  const auto r = g.shortest_route(pose_on(125, false), pose_on(10839, false));
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->lanelets.front(), 125);
  EXPECT_EQ(r->lanelets.back(), 10839);
  EXPECT_THROW((void)g.shortest_route(nav::Pose{0, 0, {}}, pose_on(10839, false)), navee::Error);
}
