// Loading the two real maps: element counts against an independent pugixml pass over the raw XML, spot
// checks by id, centerline plausibility; and malformed maps (errors or warnings naming the id).

#include <navee/core/error.hpp>
#include <navee/nav/geometry.hpp>
#include <navee/nav/osm_loader.hpp>

#include "support/fixture_paths.hpp"
#include "support/shared_data.hpp"

#include <gtest/gtest.h>
#include <pugixml.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <string>

namespace nav = navee::nav;

namespace {

using navee::test::kAutowareMap;
using navee::test::kLanelet2Map;

// What the raw XML says, counted without the loader.
struct RawCounts {
  size_t nodes = 0;
  size_t ways = 0;
  size_t ways_without_nodes = 0;
  std::set<long long> empty_way_ids;
  size_t relations = 0;
  std::map<std::string, size_t> lanelets, regulatory_elements, areas;
};

std::string tag(const pugi::xml_node& e, const char* key) {
  for (const auto t : e.children("tag"))
    if (std::string(t.attribute("k").value()) == key) return t.attribute("v").value();
  return {};
}

RawCounts count_raw(const std::string& path) {
  pugi::xml_document doc;
  EXPECT_TRUE(doc.load_file(path.c_str()));
  const auto osm = doc.child("osm");
  RawCounts c;
  for (const auto n : osm.children("node")) {
    (void)n;
    ++c.nodes;
  }
  for (const auto w : osm.children("way")) {
    if (w.child("nd")) {
      ++c.ways;
    } else {
      ++c.ways_without_nodes;
      c.empty_way_ids.insert(w.attribute("id").as_llong());
    }
  }
  for (const auto r : osm.children("relation")) {
    ++c.relations;
    const std::string type = tag(r, "type");
    std::string subtype = tag(r, "subtype");
    if (type == "lanelet") ++c.lanelets[subtype.empty() ? "road" : subtype];
    if (type == "regulatory_element") ++c.regulatory_elements[subtype];
    if (type == "multipolygon") ++c.areas[subtype];
  }
  return c;
}

template <typename T, typename F>
std::map<std::string, size_t> count_by(const std::vector<T>& items, F f) {
  std::map<std::string, size_t> out;
  for (const auto& item : items) ++out[f(item)];
  return out;
}

void expect_counts_match(const std::string& path) {
  const RawCounts raw = count_raw(path);
  const nav::LaneletMap map = nav::load_file(path);
  EXPECT_EQ(map.nodes.size(), raw.nodes);
  EXPECT_EQ(map.ways.size(), raw.ways);
  EXPECT_EQ(map.relations.size(), raw.relations);
  EXPECT_EQ(count_by(map.lanelets, [](const nav::Lanelet& l) { return l.subtype; }), raw.lanelets);
  EXPECT_EQ(count_by(map.regulatory_elements, [](const nav::RegulatoryElement& r) { return r.subtype; }),
            raw.regulatory_elements);
  EXPECT_EQ(count_by(map.areas, [](const nav::Area& a) { return a.subtype; }), raw.areas);
  // The only warnings are the ways the file leaves empty, each named by its id.
  EXPECT_EQ(map.warnings.size(), raw.ways_without_nodes);
  for (const auto& w : map.warnings) {
    EXPECT_EQ(w.kind, "way");
    EXPECT_EQ(raw.empty_way_ids.count(w.id), 1u) << w.id << ": " << w.message;
  }
  EXPECT_LT(map.extent.min_x, map.extent.max_x);
  EXPECT_LT(map.extent.min_y, map.extent.max_y);
}

// Every lanelet: bounds run the same way, the centerline starts midway between the bound starts, and
// its length lies between the bound lengths. Averaging resampled bounds cuts the corners of zig-zag
// bounds (the Lanelet2 example has a jogging bicycle lane), so the lower limit holds for nearly all
// lanelets and a looser one for every lanelet; the upper limit always holds (triangle inequality).
void expect_plausible_centerlines(const nav::LaneletMap& map) {
  ASSERT_FALSE(map.lanelets.empty());
  size_t within = 0;
  for (const nav::Lanelet& ll : map.lanelets) {
    SCOPED_TRACE(ll.id);
    ASSERT_GE(ll.left_points.size(), 2u);
    ASSERT_GE(ll.right_points.size(), 2u);
    const nav::Point2 dl{ll.left_points.back().x - ll.left_points.front().x,
                         ll.left_points.back().y - ll.left_points.front().y};
    const nav::Point2 dr{ll.right_points.back().x - ll.right_points.front().x,
                         ll.right_points.back().y - ll.right_points.front().y};
    EXPECT_GT(dl.x * dr.x + dl.y * dr.y, 0.0) << "bounds point in opposite directions";
    const nav::Point2 mid_start{(ll.left_points.front().x + ll.right_points.front().x) / 2,
                                (ll.left_points.front().y + ll.right_points.front().y) / 2};
    EXPECT_LT(nav::distance(ll.centerline.front(), mid_start), 1e-6);
    const double l = nav::polyline_length(ll.left_points);
    const double r = nav::polyline_length(ll.right_points);
    EXPECT_LE(ll.length, std::max(l, r) + 1e-6);
    EXPECT_GE(ll.length, std::min(l, r) * 0.9);
    if (ll.length >= std::min(l, r) * 0.99 - 0.05) ++within;
    EXPECT_NEAR(ll.length, nav::polyline_length(ll.centerline), 1e-9);
  }
  EXPECT_GE(static_cast<double>(within), 0.97 * static_cast<double>(map.lanelets.size()));
}

using navee::test::read_text_file;

bool has_warning(const nav::LaneletMap& map, const std::string& kind, nav::Id id, const std::string& fragment) {
  return std::any_of(map.warnings.begin(), map.warnings.end(), [&](const nav::MapWarning& w) {
    return w.kind == kind && w.id == id && w.message.find(fragment) != std::string::npos;
  });
}

}  // namespace

TEST(NavOsmLoader, AutowareCountsMatchRawXml) {
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  expect_counts_match(navee::test::shared_path(kAutowareMap).string());
}

TEST(NavOsmLoader, Lanelet2ExampleCountsMatchRawXml) {
  NAVEE_REQUIRE_SHARED(kLanelet2Map);
  expect_counts_match(navee::test::shared_path(kLanelet2Map).string());
}

TEST(NavOsmLoader, AutowareSpotChecks) {
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  const nav::LaneletMap map = nav::load_file(navee::test::shared_path(kAutowareMap));
  // <node id="285" lat="35.90327302784" lon="139.9336616108"> local_x 3774.4814 local_y 73745.2383 ele 19.267
  const nav::Node& n = map.node(285);
  EXPECT_DOUBLE_EQ(n.x, 3774.4814);
  EXPECT_DOUBLE_EQ(n.y, 73745.2383);
  EXPECT_DOUBLE_EQ(n.z, 19.267);
  ASSERT_TRUE(n.geo.has_value());
  EXPECT_DOUBLE_EQ(n.geo->lat, 35.90327302784);
  EXPECT_DOUBLE_EQ(n.geo->lon, 139.9336616108);
  EXPECT_EQ(n.attributes.get("local_x"), "3774.4814");

  // Lanelet 15: left 249, right 250, a left turn at 30 km/h under regulatory elements 1024 and 11140.
  const nav::Lanelet& ll = map.lanelet(15);
  EXPECT_EQ(ll.left_bound, 249);
  EXPECT_EQ(ll.right_bound, 250);
  EXPECT_EQ(ll.subtype, "road");
  EXPECT_EQ(ll.turn_direction, "left");
  EXPECT_EQ(ll.speed_limit_kmh, 30.0);
  EXPECT_TRUE(ll.one_way);
  EXPECT_TRUE(ll.vehicle);
  EXPECT_EQ(ll.attributes.get("intersection_area"), "10998");  // unknown tags are kept
  EXPECT_EQ(ll.regulatory_elements, (std::vector<nav::Id>{1024, 11140}));

  // Traffic light 1012: three light ways it refers to, stop line 367, three light-bulb ways.
  const nav::RegulatoryElement& tl = map.regulatory_element(1012);
  EXPECT_EQ(tl.subtype, "traffic_light");
  ASSERT_EQ(tl.role("refers").size(), 3u);
  EXPECT_EQ(tl.role("refers")[0].id, 369);
  EXPECT_EQ(tl.role("refers")[2].id, 373);
  ASSERT_EQ(tl.role("ref_line").size(), 1u);
  EXPECT_EQ(tl.role("ref_line")[0].id, 367);
  EXPECT_EQ(tl.role("ref_line")[0].type, nav::MemberType::way);
  EXPECT_EQ(tl.role("light_bulbs").size(), 3u);
  EXPECT_EQ(map.way(367).type, "stop_line");
  EXPECT_TRUE(tl.role("nonexistent").empty());

  // Crosswalk lanelets are for pedestrians, not for cars.
  size_t crosswalks = 0;
  for (const nav::Lanelet& l : map.lanelets) {
    if (l.subtype != "crosswalk") continue;
    ++crosswalks;
    EXPECT_TRUE(l.pedestrian);
    EXPECT_FALSE(l.vehicle);
  }
  EXPECT_GT(crosswalks, 0u);
  EXPECT_FALSE(map.lanelets_referencing(1024).empty());
}

TEST(NavOsmLoader, Lanelet2ExampleSpotChecks) {
  NAVEE_REQUIRE_SHARED(kLanelet2Map);
  const nav::LaneletMap map = nav::load_file(navee::test::shared_path(kLanelet2Map));
  const nav::Lanelet& ll = map.lanelet(42973);  // road shared with bicycles and pedestrians, two-way
  EXPECT_EQ(ll.left_bound, 43226);
  EXPECT_EQ(ll.right_bound, 43196);
  EXPECT_FALSE(ll.one_way);
  EXPECT_TRUE(ll.vehicle);
  EXPECT_TRUE(ll.bicycle);
  EXPECT_TRUE(ll.pedestrian);
  EXPECT_EQ(ll.location, "urban");
  EXPECT_EQ(ll.attributes.get("region"), "de");

  const nav::RegulatoryElement& tl = map.regulatory_element(45218);
  EXPECT_EQ(tl.subtype, "traffic_light");
  ASSERT_EQ(tl.role("ref_line").size(), 1u);
  EXPECT_EQ(tl.role("ref_line")[0].id, 43606);
  ASSERT_EQ(tl.role("refers").size(), 2u);
  EXPECT_EQ(tl.role("refers")[0].id, 49639);
  EXPECT_EQ(tl.role("refers")[1].id, 44960);

  // Areas are closed outer rings.
  for (const nav::Area& a : map.areas) {
    SCOPED_TRACE(a.id);
    EXPECT_GE(a.outer_polygon.size(), 3u);
    EXPECT_FALSE(a.outer.empty());
  }
  // No lat/lon-only map node is far from the projection origin (the first node).
  EXPECT_DOUBLE_EQ(map.nodes.front().x, 0.0);
  EXPECT_DOUBLE_EQ(map.nodes.front().y, 0.0);
}

TEST(NavOsmLoader, CenterlinesArePlausibleOnBothMaps) {
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  NAVEE_REQUIRE_SHARED(kLanelet2Map);
  expect_plausible_centerlines(nav::load_file(navee::test::shared_path(kAutowareMap)));
  expect_plausible_centerlines(nav::load_file(navee::test::shared_path(kLanelet2Map)));
}

TEST(NavOsmLoader, BufferLoadEqualsFileLoad) {
  NAVEE_REQUIRE_SHARED(kAutowareMap);
  const auto path = navee::test::shared_path(kAutowareMap).string();
  const nav::LaneletMap a = nav::load_file(path);
  const nav::LaneletMap b = nav::load_buffer(read_text_file(path), {}, "sample");
  EXPECT_EQ(a.nodes.size(), b.nodes.size());
  EXPECT_EQ(a.lanelets.size(), b.lanelets.size());
  EXPECT_EQ(b.source, "sample");
  EXPECT_DOUBLE_EQ(a.lanelet(15).length, b.lanelet(15).length);
}

// ---- malformed maps ------------------------------------------------------------------------------

namespace {

// A two-lanelet map in local coordinates, edited per test.
std::string small_map(const std::string& extra_nodes, const std::string& extra_ways, const std::string& relations) {
  return R"(<?xml version="1.0"?><osm>
  <node id="1" lat="0" lon="0"><tag k="local_x" v="0"/><tag k="local_y" v="0"/></node>
  <node id="2" lat="0" lon="0"><tag k="local_x" v="10"/><tag k="local_y" v="0"/></node>
  <node id="3" lat="0" lon="0"><tag k="local_x" v="0"/><tag k="local_y" v="3"/></node>
  <node id="4" lat="0" lon="0"><tag k="local_x" v="10"/><tag k="local_y" v="3"/></node>
  )" + extra_nodes + R"(
  <way id="10"><nd ref="3"/><nd ref="4"/><tag k="type" v="line_thin"/><tag k="subtype" v="solid"/></way>
  <way id="11"><nd ref="1"/><nd ref="2"/><tag k="type" v="line_thin"/><tag k="subtype" v="solid"/></way>
  )" + extra_ways + relations + "</osm>";
}

const char* kGoodLanelet =
    R"(<relation id="100"><member type="way" ref="10" role="left"/><member type="way" ref="11" role="right"/>
       <tag k="type" v="lanelet"/><tag k="subtype" v="road"/></relation>)";

}  // namespace

TEST(NavOsmLoaderMalformed, SmallMapLoads) {
  const auto map = nav::load_buffer(small_map("", "", kGoodLanelet));
  ASSERT_EQ(map.lanelets.size(), 1u);
  EXPECT_TRUE(map.warnings.empty());
  EXPECT_NEAR(map.lanelets[0].length, 10.0, 1e-9);
  EXPECT_NEAR(map.lanelets[0].centerline.front().y, 1.5, 1e-12);
}

TEST(NavOsmLoaderMalformed, InvertedBoundIsTurnedAround) {
  // The right bound stored end-to-start: Lanelet2 aligns it with the left bound.
  const std::string ways = R"(<way id="12"><nd ref="2"/><nd ref="1"/></way>)";
  const auto map = nav::load_buffer(small_map("", ways,
      R"(<relation id="100"><member type="way" ref="10" role="left"/><member type="way" ref="12" role="right"/>
         <tag k="type" v="lanelet"/></relation>)"));
  ASSERT_EQ(map.lanelets.size(), 1u);
  const auto& ll = map.lanelets[0];
  EXPECT_TRUE(ll.right_inverted);
  EXPECT_FALSE(ll.left_inverted);
  EXPECT_NEAR(ll.right_points.front().x, 0.0, 1e-12);
  EXPECT_NEAR(ll.length, 10.0, 1e-9);
  EXPECT_EQ(ll.subtype, "road");  // Lanelet2's default when the tag is missing
}

TEST(NavOsmLoaderMalformed, BadXmlNamesSourceAndOffset) {
  try {
    (void)nav::load_buffer("<osm><node id='1'></osm>", {}, "broken.osm");
    FAIL() << "expected navee::Error";
  } catch (const navee::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("broken.osm"), std::string::npos) << what;
    EXPECT_NE(what.find("offset"), std::string::npos) << what;
  }
  EXPECT_THROW((void)nav::load_buffer("<?xml version='1.0'?><notosm/>", {}, "x.osm"), navee::Error);
  EXPECT_THROW((void)nav::load_buffer("", {}, "empty.osm"), navee::Error);
  EXPECT_THROW((void)nav::load_file("/nonexistent/dir/map.osm"), navee::Error);
}

TEST(NavOsmLoaderMalformed, DanglingReferencesWarnWithIds) {
  const std::string ways = R"(<way id="20"><nd ref="3"/><nd ref="999"/><nd ref="4"/></way>)";
  const std::string relations = std::string(kGoodLanelet) +
      R"(<relation id="101"><member type="way" ref="10" role="left"/><member type="way" ref="55" role="right"/>
         <tag k="type" v="lanelet"/></relation>
         <relation id="102"><member type="way" ref="10" role="refers"/><member type="way" ref="77" role="ref_line"/>
         <tag k="type" v="regulatory_element"/><tag k="subtype" v="traffic_light"/></relation>
         <relation id="103"><member type="way" ref="10" role="left"/><member type="way" ref="11" role="right"/>
         <member type="relation" ref="888" role="regulatory_element"/><tag k="type" v="lanelet"/></relation>)";
  const auto map = nav::load_buffer(small_map("", ways, relations));
  EXPECT_TRUE(has_warning(map, "way", 20, "999"));
  EXPECT_EQ(map.way(20).nodes, (std::vector<nav::Id>{3, 4}));
  EXPECT_TRUE(has_warning(map, "lanelet", 101, "55"));
  EXPECT_EQ(map.find_lanelet(101), nullptr);
  EXPECT_TRUE(has_warning(map, "regulatory_element", 102, "77"));
  ASSERT_NE(map.find_regulatory_element(102), nullptr);
  EXPECT_TRUE(map.regulatory_element(102).role("ref_line").empty());
  EXPECT_TRUE(has_warning(map, "lanelet", 103, "888"));
  ASSERT_NE(map.find_lanelet(103), nullptr);
  EXPECT_TRUE(map.lanelet(103).regulatory_elements.empty());
}

TEST(NavOsmLoaderMalformed, LaneletWithoutRightBoundIsSkipped) {
  const auto map = nav::load_buffer(small_map("", "",
      R"(<relation id="104"><member type="way" ref="10" role="left"/><tag k="type" v="lanelet"/></relation>)"));
  EXPECT_TRUE(map.lanelets.empty());
  EXPECT_TRUE(has_warning(map, "lanelet", 104, "right"));
  EXPECT_EQ(map.relations.size(), 1u);  // the raw relation is still there
}

TEST(NavOsmLoaderMalformed, OneNodeWayIsDegenerate) {
  const std::string ways = R"(<way id="30"><nd ref="1"/></way><way id="31"><nd ref="2"/><nd ref="2"/></way>)";
  const auto map = nav::load_buffer(small_map("", ways,
      R"(<relation id="105"><member type="way" ref="10" role="left"/><member type="way" ref="30" role="right"/>
         <tag k="type" v="lanelet"/></relation>
         <relation id="106"><member type="way" ref="10" role="left"/><member type="way" ref="31" role="right"/>
         <tag k="type" v="lanelet"/></relation>)"));
  EXPECT_TRUE(has_warning(map, "way", 30, "one node"));
  EXPECT_TRUE(has_warning(map, "lanelet", 105, "30"));
  EXPECT_TRUE(has_warning(map, "lanelet", 106, "degenerate"));
  EXPECT_TRUE(map.lanelets.empty());
}

TEST(NavOsmLoaderMalformed, BadAttributesWarnNeverCrash) {
  const std::string nodes =
      R"(<node id="abc" lat="0" lon="0"/><node id="5"/><node id="6" lat="nan" lon="1"/><node id="1" lat="1" lon="1"/>)";
  const std::string ways = R"(<way id="x"><nd ref="1"/></way><way id="40"><nd ref="zz"/><nd ref="1"/><nd ref="2"/></way>)";
  const std::string relations =
      R"(<relation id="107"><member type="bogus" ref="1" role="left"/><member type="way" ref="q" role="right"/>
         <tag k="type" v="lanelet"/></relation>
         <relation id="108"><member type="way" ref="10" role="refers"/><tag k="type" v="regulatory_element"/></relation>
         <relation id="109"><member type="way" ref="10" role="outer"/><tag k="type" v="multipolygon"/></relation>)";
  const auto map = nav::load_buffer(small_map(nodes, ways, relations));
  EXPECT_TRUE(has_warning(map, "node", 0, "abc"));
  EXPECT_TRUE(has_warning(map, "node", 5, "neither"));
  EXPECT_TRUE(has_warning(map, "node", 1, "duplicate"));
  EXPECT_TRUE(has_warning(map, "way", 40, "zz"));
  EXPECT_TRUE(has_warning(map, "relation", 107, "bogus"));
  EXPECT_TRUE(has_warning(map, "lanelet", 107, "left"));
  EXPECT_TRUE(has_warning(map, "regulatory_element", 108, "subtype"));
  EXPECT_TRUE(has_warning(map, "area", 109, "ring"));  // an open line is no area
  EXPECT_EQ(map.node(1).x, 0.0);                        // the first definition wins
}

TEST(NavOsmLoaderMalformed, DuplicateIdsKeepFirstDefinitionIntact) {
  // Found by the fuzzer: dropping a duplicate must leave every kept element whole.
  const std::string ways = R"(<way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/></way>)";
  const auto map = nav::load_buffer(small_map("", ways, std::string(kGoodLanelet) + kGoodLanelet));
  EXPECT_TRUE(has_warning(map, "way", 10, "duplicate"));
  EXPECT_TRUE(has_warning(map, "relation", 100, "duplicate"));
  EXPECT_EQ(map.way(10).nodes, (std::vector<nav::Id>{3, 4}));
  EXPECT_EQ(map.way(10).type, "line_thin");
  EXPECT_EQ(map.way(11).nodes, (std::vector<nav::Id>{1, 2}));
  EXPECT_EQ(map.node(1).attributes.get("local_x"), "0");
  ASSERT_EQ(map.lanelets.size(), 1u);
  EXPECT_NEAR(map.lanelets[0].length, 10.0, 1e-9);
}

TEST(NavOsmLoaderMalformed, AbsurdCoordinatesDoNotOverflow) {
  // Found by the fuzzer: a bound 1e300 m long must not overflow the centerline's point count.
  const std::string nodes = R"(<node id="7"><tag k="local_x" v="1e300"/><tag k="local_y" v="-1e300"/></node>)";
  const std::string ways = R"(<way id="12"><nd ref="1"/><nd ref="7"/></way>)";
  const auto map = nav::load_buffer(small_map(nodes, ways,
      R"(<relation id="100"><member type="way" ref="10" role="left"/><member type="way" ref="12" role="right"/>
         <tag k="type" v="lanelet"/></relation>)"));
  ASSERT_EQ(map.lanelets.size(), 1u);
  EXPECT_LE(map.lanelets[0].centerline.size(), 4096u);
}
