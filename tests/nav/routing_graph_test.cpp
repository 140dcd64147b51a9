// Routing graph on both real maps: successor and neighbour relations checked against the geometry,
// shortest routes checked against an independent Bellman-Ford, lane changes, Autoware id routes.

#include <navee/core/error.hpp>
#include <navee/nav/geometry.hpp>
#include <navee/nav/osm_loader.hpp>
#include <navee/nav/routing.hpp>

#include "support/fixture_paths.hpp"
#include "support/shared_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>

namespace nav = navee::nav;

namespace {
using navee::test::kAutowareMap;
using navee::test::kLanelet2Map;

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
std::map<nav::Id, double> reference_costs(const nav::RoutingGraph& g, nav::Id from, double lane_change_cost) {
  std::map<nav::Id, double> d;
  for (const auto& ll : g.map().lanelets)
    if (g.routable(ll.id)) d[ll.id] = std::numeric_limits<double>::infinity();
  d[from] = g.map().lanelet(from).length;
  for (size_t round = 0; round < d.size(); ++round) {
    bool changed = false;
    for (const auto& entry : d) {
      // Copies, not structured bindings: lambdas cannot capture those before C++20 in clang 14.
      const nav::Id id = entry.first;
      const double cost = entry.second;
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
  return d;
}

double reference_cost(const nav::RoutingGraph& g, nav::Id from, nav::Id to, double lane_change_cost) {
  return reference_costs(g, from, lane_change_cost).at(to);
}

double route_cost(const nav::Route& r, double lane_change_cost) {
  double c = r.length_m;
  for (auto t : r.transitions)
    if (t != nav::Transition::successor) c += lane_change_cost;
  return c;
}

}  // namespace

TEST(NavRouting, AutowareSuccessorsMatchGeometry) {
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  const auto map = nav::load_file(navee::test::shared_path(kAutowareMap));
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
  NAVEE_REQUIRE_SHARED(kLanelet2Map);
  const auto map = nav::load_file(navee::test::shared_path(kLanelet2Map));
  const nav::RoutingGraph g(map);
  expect_successors_match_geometry(map, g);
}

TEST(NavRouting, AutowareRouteThroughIntersections) {
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  const auto map = nav::load_file(navee::test::shared_path(kAutowareMap));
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
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  NAVEE_REQUIRE_SHARED(kLanelet2Map);
  for (const char* rel : {kAutowareMap, kLanelet2Map}) {
    const auto map = nav::load_file(navee::test::shared_path(rel));
    const nav::RoutingGraph g(map);
    std::vector<nav::Id> ids;
    for (const auto& ll : map.lanelets)
      if (g.routable(ll.id)) ids.push_back(ll.id);
    ASSERT_GT(ids.size(), 10u);
    size_t found = 0;
    // Every pair on the small Autoware map, sampled starts (to every goal) on the larger example.
    const size_t step_i = ids.size() < 80 ? 1 : 9;
    for (size_t i = 0; i < ids.size(); i += step_i) {
      const auto costs = reference_costs(g, ids[i], 5.0);
      for (size_t j = 0; j < ids.size(); ++j) {
        const auto r = g.shortest_route(ids[i], ids[j]);
        const double ref = costs.at(ids[j]);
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
  NAVEE_REQUIRE_SHARED(kLanelet2Map);
  const auto map = nav::load_file(navee::test::shared_path(kLanelet2Map));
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
      const bool painted = line.type == "line_thin" || line.type == "line_thick";
      if (painted && line.subtype == "dashed") {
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
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  const auto map = nav::load_file(navee::test::shared_path(kAutowareMap));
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
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  const auto map = nav::load_file(navee::test::shared_path(kAutowareMap));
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
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  const auto map = nav::load_file(navee::test::shared_path(kAutowareMap));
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

namespace {

// Three parallel lanes driving +x (A at y 0..3, B at 3..6, C at 6..9) and D continuing A from x = 10
// on its own nodes, 5 mm off. The line between A and B is dashed_solid stored +x (dashed on B's
// side); the line between B and C is solid_dashed stored -x (so dashed on C's side).
std::string three_lane_map(const std::string& ab_line_extra_tags) {
  std::string nodes;
  auto node = [&](int id, double x, double y) {
    nodes += "<node id='" + std::to_string(id) + "'><tag k='local_x' v='" + std::to_string(x) +
             "'/><tag k='local_y' v='" + std::to_string(y) + "'/></node>";
  };
  for (int row = 0; row < 4; ++row) {
    node(10 * row + 1, 0, 3.0 * row);
    node(10 * row + 2, 10, 3.0 * row);
  }
  node(51, 10.005, 0);
  node(52, 20, 0);
  node(53, 10.005, 3);
  node(54, 20, 3);
  return "<osm>" + nodes +
         "<way id='100'><nd ref='1'/><nd ref='2'/><tag k='type' v='road_border'/></way>"
         "<way id='101'><nd ref='11'/><nd ref='12'/><tag k='type' v='line_thin'/><tag k='subtype' v='dashed_solid'/>" +
         ab_line_extra_tags +
         "</way>"
         "<way id='102'><nd ref='22'/><nd ref='21'/><tag k='type' v='line_thin'/><tag k='subtype' v='solid_dashed'/></way>"
         "<way id='103'><nd ref='31'/><nd ref='32'/><tag k='type' v='road_border'/></way>"
         "<way id='104'><nd ref='51'/><nd ref='52'/></way><way id='105'><nd ref='53'/><nd ref='54'/></way>"
         "<relation id='1'><member type='way' ref='101' role='left'/><member type='way' ref='100' role='right'/>"
         "<tag k='type' v='lanelet'/><tag k='subtype' v='road'/></relation>"
         "<relation id='2'><member type='way' ref='102' role='left'/><member type='way' ref='101' role='right'/>"
         "<tag k='type' v='lanelet'/><tag k='subtype' v='road'/></relation>"
         "<relation id='3'><member type='way' ref='103' role='left'/><member type='way' ref='102' role='right'/>"
         "<tag k='type' v='lanelet'/><tag k='subtype' v='road'/></relation>"
         "<relation id='4'><member type='way' ref='105' role='left'/><member type='way' ref='104' role='right'/>"
         "<tag k='type' v='lanelet'/><tag k='subtype' v='road'/></relation>"
         "</osm>";
}

}  // namespace

TEST(NavRouting, DirectionalLaneChangeMarkings) {
  const auto map = nav::load_buffer(three_lane_map(""));
  ASSERT_EQ(map.lanelets.size(), 4u);
  EXPECT_TRUE(map.lanelet(2).left_inverted);  // way 102 runs -x
  const nav::RoutingGraph g(map);
  ASSERT_TRUE(g.left(1) && g.right(2) && g.left(2) && g.right(3));
  EXPECT_EQ(g.left(1)->lanelet, 2);
  EXPECT_FALSE(g.left(1)->lane_change_allowed);  // A -> B crosses the solid side
  EXPECT_TRUE(g.right(2)->lane_change_allowed);  // B -> A crosses the dashed side
  EXPECT_FALSE(g.left(2)->lane_change_allowed);  // B -> C: solid side
  EXPECT_TRUE(g.right(3)->lane_change_allowed);  // C -> B: dashed side, although the line is stored reversed
  EXPECT_FALSE(g.left(1)->opposite);
  // D follows A within the 1 cm tolerance, on different nodes.
  EXPECT_EQ(std::vector<nav::Id>(g.successors(1).begin(), g.successors(1).end()), std::vector<nav::Id>{4});
  const auto r = g.shortest_route(3, 4);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->lanelets, (std::vector<nav::Id>{3, 2, 1, 4}));
  EXPECT_EQ(r->transitions, (std::vector<nav::Transition>{nav::Transition::lane_change_right,
                                                          nav::Transition::lane_change_right,
                                                          nav::Transition::successor}));
  expect_connected(g, *r);
  EXPECT_FALSE(g.shortest_route(1, 3).has_value());
  // Autoware's lane_change tag overrides the marking.
  const auto tagged = nav::load_buffer(three_lane_map("<tag k='lane_change' v='no'/>"));
  const nav::RoutingGraph g2(tagged);
  EXPECT_FALSE(g2.right(2)->lane_change_allowed);
}
