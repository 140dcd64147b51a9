// Attributes parsing and LaneletMap lookups.

#include <navee/core/error.hpp>
#include <navee/nav/map.hpp>

#include <gtest/gtest.h>

TEST(NavAttributes, SetFindNumberBoolean) {
  navee::nav::Attributes a;
  a.set("speed_limit", "50 km/h");
  a.set("one_way", "no");
  a.set("one_way", "yes");  // replaces
  a.set("name", "B10");
  EXPECT_EQ(a.size(), 3u);
  EXPECT_EQ(a.get("name"), "B10");
  EXPECT_EQ(a.get("missing", "dflt"), "dflt");
  EXPECT_EQ(a.number("speed_limit"), 50.0);
  EXPECT_FALSE(a.number("name").has_value());
  EXPECT_EQ(a.boolean("one_way"), true);
  EXPECT_FALSE(a.boolean("name").has_value());
  EXPECT_EQ(a.items().front().first, "speed_limit");  // file order kept
}

TEST(NavMap, LookupsAndUnknownIds) {
  navee::nav::LaneletMap map;
  map.source = "test.osm";
  map.nodes.push_back({1, 0.0, 0.0, 0.0, std::nullopt, {}});
  map.nodes.push_back({2, 3.0, -4.0, 0.0, std::nullopt, {}});
  map.ways.push_back({10, {1, 2}, "line_thin", "dashed", {}});
  map.reindex();
  EXPECT_EQ(map.find_node(2)->x, 3.0);
  EXPECT_EQ(map.find_node(3), nullptr);
  EXPECT_EQ(map.way_points(10).size(), 2u);
  EXPECT_DOUBLE_EQ(map.extent.min_y, -4.0);
  EXPECT_DOUBLE_EQ(map.extent.max_x, 3.0);
  try {
    (void)map.lanelet(99);
    FAIL() << "expected navee::Error";
  } catch (const navee::Error& e) {
    EXPECT_NE(std::string(e.what()).find("test.osm"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("99"), std::string::npos);
  }
}
