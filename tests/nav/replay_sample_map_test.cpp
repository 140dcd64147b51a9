// Replaying a drive over the Autoware sample map: the context timeline, the JSON, the SVG, the command.

#include <navee/nav/lookahead.hpp>
#include <navee/nav/map_svg.hpp>
#include <navee/nav/osm_loader.hpp>
#include <navee/nav/scene_context.hpp>
#include <navee/nav/trajectory.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "sample_route.hpp"
#include "support/shared_data.hpp"

namespace {

using namespace navee::nav;

using test_data::kMap;
using test_data::kRoute;
using test_data::sample_map;

// 5 Hz along the centerline at 6 m/s, with the speed column left out (derived from positions).
std::vector<TrajectoryPoint> drive(const RouteLookahead& la) {
  std::vector<TrajectoryPoint> points;
  double t = 0.0;
  for (double s = 0.5; s < la.length_m() - 0.5; s += 1.2, t += 0.2) {
    const Point2 p = la.point_at_arc(s);
    points.push_back(TrajectoryPoint{t, p.x, p.y, la.heading_at_arc(s), std::nullopt});
  }
  return points;
}

TEST(ReplaySampleMap, TimelineFollowsTheRouteEvents) {
  NAVEE_REQUIRE_SHARED(kMap);
  const RouteLookahead la(sample_map(), kRoute);
  const auto rules = default_scene_context_rules();
  const auto points = drive(la);
  const ReplayResult r = replay_trajectory(la, points, rules);

  EXPECT_EQ(r.samples.size(), points.size());
  EXPECT_EQ(r.off_route_samples, 0U);
  ASSERT_GE(r.timeline.size(), 3U);
  // The first light is 26 m ahead at the start: within its 40 m enter distance.
  EXPECT_EQ(r.timeline.front().to, "traffic_light_zone");
  std::set<std::string> seen;
  for (size_t k = 0; k < r.timeline.size(); ++k) {
    seen.insert(r.timeline[k].to);
    if (k > 0) {
      EXPECT_NE(r.timeline[k].to, r.timeline[k - 1].to);
      EXPECT_EQ(r.timeline[k].from, r.timeline[k - 1].to);
      EXPECT_GE(r.timeline[k].t_s, r.timeline[k - 1].t_s);
      EXPECT_GE(r.timeline[k].arc_position_m, r.timeline[k - 1].arc_position_m);
    }
  }
  EXPECT_TRUE(seen.count("crosswalk")) << "the left turn at the first junction crosses crosswalks";
  EXPECT_TRUE(seen.count("intersection"));
  // The second light re-enters traffic_light_zone before its stop line.
  double second_light_arc = 0.0;
  for (const RouteEvent& e : la.events()) {
    if (e.kind == EventKind::traffic_light && e.element_id == 1026) second_light_arc = e.arc_position_m;
  }
  ASSERT_GT(second_light_arc, 0.0);
  bool reentered = false;
  for (const ContextChange& c : r.timeline) {
    if (c.to == "traffic_light_zone" && c.arc_position_m > 30.0) {
      reentered = true;
      EXPECT_LT(c.arc_position_m, second_light_arc);
      EXPECT_GE(c.arc_position_m, second_light_arc - 40.0 - 1.5);  // not before its enter distance
      ASSERT_TRUE(c.cause.has_value());
      EXPECT_EQ(c.cause->element_id, 1026);
    }
  }
  EXPECT_TRUE(reentered);

  // Segments partition the samples and agree with the per-sample context.
  size_t next = 0;
  for (const ContextSegment& s : r.segments) {
    EXPECT_EQ(s.first_sample, next);
    for (size_t i = s.first_sample; i <= s.last_sample; ++i) {
      EXPECT_EQ(r.samples[i].context, s.context);
    }
    next = s.last_sample + 1;
  }
  EXPECT_EQ(next, r.samples.size());
  EXPECT_EQ(r.segments.size(), r.timeline.size());

  // Events passed, in route order and time order.
  ASSERT_GE(r.passed.size(), 4U);
  std::vector<Id> lights;
  for (size_t k = 0; k < r.passed.size(); ++k) {
    if (k > 0) {
      EXPECT_GE(r.passed[k].t_s, r.passed[k - 1].t_s);
    }
    if (r.passed[k].event.kind == EventKind::traffic_light) lights.push_back(r.passed[k].event.element_id);
  }
  EXPECT_EQ(lights, (std::vector<Id>{1018, 1026}));
}

TEST(ReplaySampleMap, TimelineJsonAndSvg) {
  NAVEE_REQUIRE_SHARED(kMap);
  const LaneletMap& map = sample_map();
  const RouteLookahead la(map, kRoute);
  const auto rules = default_scene_context_rules();
  const ReplayResult r = replay_trajectory(la, drive(la), rules);

  const auto j = nlohmann::json::parse(replay_timeline_json(r, la, rules, {"m.osm", "d.csv", "r.json"}));
  EXPECT_EQ(j["map"], "m.osm");
  EXPECT_EQ(j["route"]["lanelets"].get<std::vector<Id>>(), kRoute);
  ASSERT_EQ(j["context_changes"].size(), r.timeline.size());
  EXPECT_TRUE(j["context_changes"][0]["from"].is_null());
  EXPECT_EQ(j["context_changes"][1]["from"], r.timeline[0].to);
  EXPECT_EQ(j["segments"].size(), r.segments.size());
  EXPECT_EQ(j["events_passed"].size(), r.passed.size());
  EXPECT_EQ(j["route_events"].size(), la.events().size());

  const std::string svg = render_map_svg(map, la, r, rules, MapSvgOptions{});
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(svg.c_str())) << "the SVG is not well-formed XML";
  const pugi::xml_node root = doc.child("svg");
  ASSERT_TRUE(root);
  auto group = [&](const char* id) { return root.find_child_by_attribute("g", "id", id); };
  size_t roads = 0;
  size_t crosswalks = 0;
  for (const Lanelet& ll : map.lanelets) (ll.subtype == "crosswalk" ? crosswalks : roads) += 1;
  auto count = [](pugi::xml_node g, const char* name) {
    size_t n = 0;
    for (pugi::xml_node c = g.child(name); c; c = c.next_sibling(name)) ++n;
    return n;
  };
  EXPECT_EQ(count(group("lanelets"), "polygon"), roads);
  EXPECT_EQ(count(group("crosswalks"), "polygon"), crosswalks);
  EXPECT_EQ(count(group("route"), "polyline"), kRoute.size());
  EXPECT_GE(count(group("stop_lines"), "polyline"), 2U);
  // One trajectory polyline per context segment, in the context's colour.
  size_t segments = 0;
  for (pugi::xml_node p = group("trajectory").child("polyline"); p; p = p.next_sibling("polyline"), ++segments) {
    ASSERT_LT(segments, r.segments.size());
    EXPECT_EQ(std::string(p.attribute("data-context").value()), r.segments[segments].context);
    EXPECT_EQ(std::string(p.attribute("stroke").value()), context_colour(rules, r.segments[segments].context));
  }
  EXPECT_EQ(segments, r.segments.size());
  // Every point of the drawing lies inside the canvas (scaled to fit).
  const double width = root.attribute("width").as_double();
  const double height = root.attribute("height").as_double();
  for (const char* id : {"lanelets", "route", "trajectory"}) {
    for (pugi::xml_node p : group(id).children()) {
      std::istringstream pts(p.attribute("points").value());
      double x = 0.0;
      double y = 0.0;
      char comma = 0;
      while (pts >> x >> comma >> y) {
        EXPECT_GE(x, 0.0);
        EXPECT_LE(x, width);
        EXPECT_GE(y, 0.0);
        EXPECT_LE(y, height);
      }
    }
  }
  EXPECT_TRUE(group("legend"));
  EXPECT_TRUE(group("scale_bar"));
  EXPECT_TRUE(group("north"));
  for (const ContextRule& rule : rules.contexts) {
    EXPECT_NE(svg.find(">" + rule.name + "<"), std::string::npos);
  }
  // North up: the first light's stop line is north (map +y) of the drive's start, so it is drawn higher.
  const Point2 start = la.point_at_arc(0.5);
  const RouteEvent& light = *std::find_if(la.events().begin(), la.events().end(),
                                          [](const RouteEvent& e) { return e.kind == EventKind::traffic_light; });
  ASSERT_GT(light.y, start.y);
}

TEST(ReplaySampleMap, CommandWritesTimelineAndSvg) {
  NAVEE_REQUIRE_SHARED(kMap);
  const std::filesystem::path navee = std::filesystem::path(NAVEE_BINARY_DIR) / "bin" / "navee";
  if (!std::filesystem::exists(navee)) GTEST_SKIP() << "the navee command is not built: " << navee;
  const std::filesystem::path data = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "data" / "nav";
  const auto out = std::filesystem::temp_directory_path() / ("navee_replay_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(out);
  const std::string cmd = navee.string() + " nav replay --map " + navee::test::shared_path(kMap).string() +
                          " --trajectory " + (data / "autoware_sample_drive.csv").string() + " --out " + out.string() +
                          " > " + (out.string() + ".stdout");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  ASSERT_TRUE(std::filesystem::exists(out / "timeline.json"));
  ASSERT_TRUE(std::filesystem::exists(out / "map.svg"));
  std::ifstream in(out / "timeline.json");
  const auto j = nlohmann::json::parse(in);
  // The route was derived from the first and last pose: the shipped route.
  std::ifstream route_in(data / "autoware_sample_route.json");
  const auto shipped = nlohmann::json::parse(route_in);
  EXPECT_EQ(j["route"]["lanelets"], shipped["lanelets"]);
  EXPECT_GE(j["context_changes"].size(), 3U);
  EXPECT_EQ(j["off_route_samples"], 0);
  pugi::xml_document doc;
  EXPECT_TRUE(doc.load_file((out / "map.svg").c_str()));
  for (const auto& e : std::filesystem::directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "temporary left behind: " << e.path();
  }
  // A bad row is an error naming the line.
  const auto bad = out / "bad.csv";
  std::ofstream(bad) << "t,x,y,yaw\n0,1,2,3\n1,1,oops,3\n";
  const std::string bad_cmd = navee.string() + " nav replay --map " + navee::test::shared_path(kMap).string() +
                              " --trajectory " + bad.string() + " --out " + (out / "bad").string() + " 2> " +
                              (out / "bad.err").string();
  EXPECT_NE(std::system(bad_cmd.c_str()), 0);
  std::ifstream err_in(out / "bad.err");
  std::stringstream err;
  err << err_in.rdbuf();
  EXPECT_NE(err.str().find("bad.csv:3: column 'y'"), std::string::npos) << err.str();
  std::filesystem::remove_all(out);
  std::filesystem::remove(out.string() + ".stdout");
}

}  // namespace
