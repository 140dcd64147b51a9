// `navee nav info` and `navee nav route`: what a Lanelet2 map holds, and the shortest vehicle route.

#include "commands.hpp"
#include "nav_commands.hpp"

#include <navee/core/error.hpp>
#include <navee/nav/osm_loader.hpp>
#include <navee/nav/projection.hpp>
#include <navee/nav/routing.hpp>

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

namespace navee::cli {
namespace {

nav::GeoPoint parse_origin(const std::string& text) {
  const auto comma = text.find(',');
  nav::GeoPoint geo;
  auto parse = [&](std::string_view s, double& out) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc{} && end == s.data() + s.size() && !s.empty();
  };
  if (comma == std::string::npos || !parse(std::string_view(text).substr(0, comma), geo.lat) ||
      !parse(std::string_view(text).substr(comma + 1), geo.lon) || std::abs(geo.lat) > 90.0 || std::abs(geo.lon) > 180.0)
    fail("--origin: expected LAT,LON in degrees, got '{}'", text);
  return geo;
}

template <typename Range, typename Key>
nlohmann::json count_by(const Range& items, Key key) {
  std::map<std::string, int64_t> counts;
  for (const auto& item : items) ++counts[key(item)];
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, n] : counts) out[name.empty() ? "(none)" : name] = n;
  return out;
}

void print_json(const nlohmann::json& j) { std::printf("%s\n", j.dump(2).c_str()); }

void run_info(const MapOptions& options) {
  const nav::LaneletMap map = load_map(options);
  nlohmann::json out;
  out["lanelets"] = count_by(map.lanelets, [](const nav::Lanelet& l) { return l.subtype; });
  out["regulatory_elements"] = count_by(map.regulatory_elements, [](const nav::RegulatoryElement& r) { return r.subtype; });
  out["areas"] = count_by(map.areas, [](const nav::Area& a) { return a.subtype; });
  out["nodes"] = map.nodes.size();
  out["ways"] = map.ways.size();
  out["relations"] = map.relations.size();
  out["extent"] = {{"min_x", map.extent.min_x}, {"min_y", map.extent.min_y}, {"max_x", map.extent.max_x},
                   {"max_y", map.extent.max_y}};
  out["warnings"] = map.warnings.size();
  for (const nav::MapWarning& w : map.warnings)
    std::fprintf(stderr, "navee: warning: %s: %s %lld %s\n", map.source.c_str(), w.kind.c_str(),
                 static_cast<long long>(w.id), w.message.c_str());
  print_json(out);
}

void run_route(const MapOptions& options, nav::Id from, nav::Id to) {
  const nav::LaneletMap map = load_map(options);
  const nav::RoutingGraph graph(map);
  const auto route = graph.shortest_route(from, to);
  if (!route) fail("{}: no route from lanelet {} to lanelet {}", map.source, from, to);
  nlohmann::json out;
  out["lanelets"] = route->lanelets;
  out["length_m"] = route->length_m;
  print_json(out);
}

}  // namespace

void add_map_options(CLI::App& command, MapOptions& options) {
  command.add_option("--map", options.map, "Lanelet2 / Autoware OSM map")->required()->check(CLI::ExistingFile);
  command.add_option("--projector-info", options.projector_info, "Autoware map_projector_info.yaml")
      ->check(CLI::ExistingFile);
  command.add_option("--origin", options.origin,
                     "LAT,LON origin of the UTM projection for maps without local_x/local_y (default: first node)");
}

nav::LaneletMap load_map(const MapOptions& options) {
  nav::LoadOptions load;
  if (!options.projector_info.empty()) load.projector = nav::load_projector_info(options.projector_info);
  if (!options.origin.empty()) load.origin = parse_origin(options.origin);
  return nav::load_file(options.map, load);
}

void register_nav(CLI::App& app) {
  CLI::App* nav = app.add_subcommand("nav", "Navigation context from Lanelet2 HD maps");
  nav->require_subcommand(1);

  auto info_options = std::make_shared<MapOptions>();
  CLI::App* info = nav->add_subcommand("info", "Counts of the map's elements per kind and subtype (JSON)");
  add_map_options(*info, *info_options);
  info->callback([info_options] { run_info(*info_options); });

  auto route_options = std::make_shared<MapOptions>();
  auto from = std::make_shared<nav::Id>(0);
  auto to = std::make_shared<nav::Id>(0);
  CLI::App* route = nav->add_subcommand("route", "Shortest vehicle route between two lanelets (JSON)");
  add_map_options(*route, *route_options);
  route->add_option("--from", *from, "start lanelet id")->required();
  route->add_option("--to", *to, "goal lanelet id")->required();
  route->callback([route_options, from, to] { run_route(*route_options, *from, *to); });

  register_nav_events(*nav);
  register_nav_replay(*nav);
}

}  // namespace navee::cli
