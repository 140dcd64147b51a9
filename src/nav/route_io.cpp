// Route JSON files.

#include <navee/core/error.hpp>
#include <navee/nav/route_io.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>
#include <unistd.h>

namespace navee::nav {

RouteFile parse_route_json(std::string_view text, const std::string& source_name) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    fail("{}: invalid JSON at byte {}: {}", source_name, e.byte, e.what());
  }
  if (!j.is_object()) fail("{}: expected a JSON object with \"lanelets\": [ids...], got {}", source_name, j.type_name());
  const auto it = j.find("lanelets");
  if (it == j.end()) fail("{}: missing key \"lanelets\" (expected the route's lanelet ids, as `navee nav route` writes)", source_name);
  if (!it->is_array()) fail("{}: \"lanelets\": expected an array of lanelet ids, got {}", source_name, it->type_name());
  if (it->empty()) fail("{}: \"lanelets\": the route is empty", source_name);
  RouteFile route;
  for (size_t i = 0; i < it->size(); ++i) {
    const nlohmann::json& v = (*it)[i];
    if (!v.is_number_integer()) fail("{}: \"lanelets\"[{}]: expected a lanelet id (an integer), got {}", source_name, i, v.dump());
    route.lanelets.push_back(v.get<Id>());
  }
  if (const auto len = j.find("length_m"); len != j.end()) {
    if (!len->is_number()) fail("{}: \"length_m\": expected a number, got {}", source_name, len->dump());
    route.length_m = len->get<double>();
  }
  return route;
}

RouteFile load_route_json(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("{}: cannot open route file", file.string());
  std::ostringstream text;
  text << in.rdbuf();
  return parse_route_json(text.str(), file.string());
}

std::string route_json(std::span<const Id> lanelets, double length_m) {
  nlohmann::json j;
  j["lanelets"] = std::vector<Id>(lanelets.begin(), lanelets.end());
  j["length_m"] = length_m;
  return j.dump(2) + "\n";
}

}  // namespace navee::nav
