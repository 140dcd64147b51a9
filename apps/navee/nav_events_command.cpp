// `navee nav events`: the events ahead of a pose on a route (JSON on stdout).

#include "nav_commands.hpp"

#include <navee/core/error.hpp>
#include <navee/nav/lookahead.hpp>
#include <navee/nav/route_io.hpp>
#include <navee/nav/routing.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

namespace navee::cli {
namespace {

struct EventsOptions {
  MapOptions map;
  std::string route;
  std::string pose;
  double speed = 0.0;
  std::optional<double> horizon_m;
  std::optional<double> horizon_s;
};

struct PoseArg {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

PoseArg parse_pose(const std::string& text) {
  double v[3] = {};
  size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const size_t comma = text.find(',', start);
    if ((k < 2) != (comma != std::string::npos)) fail("--pose: expected X,Y,YAW (metres, metres, radians), got '{}'", text);
    const std::string_view part = std::string_view(text).substr(start, k < 2 ? comma - start : std::string::npos);
    const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), v[k]);
    if (part.empty() || ec != std::errc() || ptr != part.data() + part.size() || !std::isfinite(v[k])) {
      fail("--pose: expected X,Y,YAW (metres, metres, radians), got '{}'", text);
    }
    start = comma + 1;
  }
  return PoseArg{v[0], v[1], v[2]};
}

void run_events(const EventsOptions& o) {
  const PoseArg pose = parse_pose(o.pose);
  if (!std::isfinite(o.speed) || o.speed < 0.0) fail("--speed: expected a speed >= 0 m/s, got {}", o.speed);
  const nav::LaneletMap map = load_map(o.map);
  const nav::RouteFile route_file = nav::load_route_json(o.route);
  // Same check as Autoware's route input: consecutive lanelets must connect.
  const nav::Route route = nav::RoutingGraph(map).route_from_ids(route_file.lanelets);
  const nav::RouteLookahead lookahead(map, route.lanelets);
  const auto match = lookahead.match(pose.x, pose.y, pose.yaw);
  std::vector<nav::UpcomingEvent> upcoming;
  if (match) {
    upcoming = lookahead.upcoming(match->arc_position_m, o.speed, o.horizon_m, o.horizon_s);
  } else {
    std::fprintf(stderr, "navee: warning: pose %s is not on the route (%s): no events\n", o.pose.c_str(), o.route.c_str());
  }
  const std::string json =
      nav::lookahead_json(pose.x, pose.y, pose.yaw, o.speed, o.horizon_m, match, upcoming, lookahead.length_m());
  std::fwrite(json.data(), 1, json.size(), stdout);
}

}  // namespace

void register_nav_events(CLI::App& nav) {
  auto o = std::make_shared<EventsOptions>();
  CLI::App* cmd = nav.add_subcommand("events", "Upcoming route events (traffic lights, crosswalks, ...) ahead of a pose (JSON)");
  add_map_options(*cmd, o->map);
  cmd->add_option("--route", o->route, "route JSON as written by `navee nav route` ({\"lanelets\": [...]})")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--pose", o->pose, "X,Y,YAW: map metres and radians (counter-clockwise from east)")->required();
  cmd->add_option("--speed", o->speed, "current speed in m/s (gives time to arrival; 0 = standing)")->capture_default_str();
  cmd->add_option("--horizon", o->horizon_m, "look this many metres ahead (default: to the end of the route)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--horizon-s", o->horizon_s, "... or this many seconds at --speed, whichever reaches farther")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([o] { run_events(*o); });
}

}  // namespace navee::cli
