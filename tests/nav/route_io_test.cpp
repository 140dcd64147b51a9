// Route JSON files and atomic writes.

#include "support/error_text.hpp"

#include <navee/core/error.hpp>
#include <navee/nav/route_io.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using navee::nav::parse_route_json;

std::string route_error(const std::string& text) {
  return navee::test::error_of([&] { parse_route_json(text, "r.json"); });
}

TEST(RouteIo, ParsesWhatNavRouteWrites) {
  const auto r = parse_route_json(R"({"lanelets": [113, 57, 116], "length_m": 45.0, "extra": true})", "r.json");
  EXPECT_EQ(r.lanelets, (std::vector<int64_t>{113, 57, 116}));
  ASSERT_TRUE(r.length_m.has_value());
  EXPECT_DOUBLE_EQ(*r.length_m, 45.0);
  const auto back = parse_route_json(navee::nav::route_json(r.lanelets, 45.0), "again");
  EXPECT_EQ(back.lanelets, r.lanelets);
  EXPECT_EQ(back.length_m, r.length_m);
}

TEST(RouteIo, ErrorsNameTheFileAndTheProblem) {
  EXPECT_NE(route_error("{").find("r.json: invalid JSON"), std::string::npos);
  EXPECT_NE(route_error("[1,2]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(route_error("{}").find("missing key \"lanelets\""), std::string::npos);
  EXPECT_NE(route_error(R"({"lanelets": 5})").find("expected an array"), std::string::npos);
  EXPECT_NE(route_error(R"({"lanelets": []})").find("empty"), std::string::npos);
  EXPECT_NE(route_error(R"({"lanelets": [1, "x"]})").find("\"lanelets\"[1]: expected a lanelet id"), std::string::npos);
  EXPECT_NE(route_error(R"({"lanelets": [1, 2.5]})").find("\"lanelets\"[1]"), std::string::npos);
  EXPECT_NE(route_error(R"({"lanelets": [1], "length_m": "far"})").find("length_m"), std::string::npos);
  EXPECT_THROW(navee::nav::load_route_json("/nonexistent/route.json"), navee::Error);
}

}  // namespace
