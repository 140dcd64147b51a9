#pragma once
// Route files and atomic output. A route file is the JSON `navee nav route` prints:
//   {"lanelets": [113, 57, ...], "length_m": 113.7}
// Only "lanelets" is required; other keys are kept out of the way (ignored).

#include <navee/nav/map.hpp>

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::nav {

struct RouteFile {
  std::vector<Id> lanelets;
  std::optional<double> length_m;
};

// Errors name the source and what was expected ("route.json: "lanelets"[2]: expected a lanelet id (an
// integer), got "x"").
RouteFile parse_route_json(std::string_view text, const std::string& source_name);
RouteFile load_route_json(const std::filesystem::path& file);
// The same format, as text (pretty-printed, newline at the end).
std::string route_json(std::span<const Id> lanelets, double length_m);

}  // namespace navee::nav
