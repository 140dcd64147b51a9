// `navee nav replay`: a recorded drive over a route, through the lookahead and the scene contexts;
// writes DIR/timeline.json, DIR/map.svg and DIR/route.json (the route used).

#include "nav_commands.hpp"

#include <navee/core/atomic_file.hpp>
#include <navee/core/error.hpp>
#include <navee/nav/lookahead.hpp>
#include <navee/nav/map_svg.hpp>
#include <navee/nav/route_io.hpp>
#include <navee/nav/routing.hpp>
#include <navee/nav/scene_context.hpp>
#include <navee/nav/trajectory.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace navee::cli {
namespace {

struct ReplayOptions {
  MapOptions map;
  std::string trajectory;
  std::string route;
  std::string out;
  std::string rules;
};

void run_replay(const ReplayOptions& o) {
  const nav::SceneContextRules rules =
      o.rules.empty() ? nav::default_scene_context_rules() : nav::load_scene_context_rules(o.rules);
  const std::vector<nav::TrajectoryPoint> points = nav::load_trajectory_csv(o.trajectory);
  const nav::LaneletMap map = load_map(o.map);
  const nav::RoutingGraph graph(map);

  nav::Route route;
  std::string route_source;
  if (!o.route.empty()) {
    route = graph.route_from_ids(nav::load_route_json(o.route).lanelets);
    route_source = o.route;
  } else {
    // From the lanelet under the first pose to the one under the last.
    const nav::TrajectoryPoint& a = points.front();
    const nav::TrajectoryPoint& b = points.back();
    const auto found = graph.shortest_route(nav::Pose{a.x, a.y, a.yaw}, nav::Pose{b.x, b.y, b.yaw});
    if (!found) {
      fail("{}: no route from the first pose ({}, {}) to the last pose ({}, {}) of {}; give one with --route", map.source,
           a.x, a.y, b.x, b.y, o.trajectory);
    }
    route = *found;
    route_source = "derived from the first and last pose";
  }

  const nav::RouteLookahead lookahead(map, route.lanelets);
  const nav::ReplayResult result = nav::replay_trajectory(lookahead, points, rules);
  if (result.off_route_samples == result.samples.size()) {
    fail("{}: none of the {} poses lies on the route (lanelets {}..{}); wrong map or route?", o.trajectory,
         result.samples.size(), route.lanelets.front(), route.lanelets.back());
  }

  const std::filesystem::path dir = o.out;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) fail("{}: cannot create output directory: {}", dir.string(), ec.message());

  nav::MapSvgOptions svg_options;
  svg_options.title = fmt::format("{} - route {} lanelets, {:.1f} m - {}", std::filesystem::path(map.source).filename().string(),
                                  route.lanelets.size(), lookahead.length_m(),
                                  std::filesystem::path(o.trajectory).filename().string());
  const nav::ReplaySources sources{map.source, o.trajectory, route_source};
  write_text_file_atomically(dir / "timeline.json", nav::replay_timeline_json(result, lookahead, rules, sources));
  write_text_file_atomically(dir / "map.svg", nav::render_map_svg(map, lookahead, result, rules, svg_options));
  write_text_file_atomically(dir / "route.json", nav::route_json(route.lanelets, route.length_m));

  nlohmann::json summary;
  summary["timeline"] = (dir / "timeline.json").string();
  summary["svg"] = (dir / "map.svg").string();
  summary["route"] = (dir / "route.json").string();
  summary["route_lanelets"] = route.lanelets;
  summary["samples"] = result.samples.size();
  summary["off_route_samples"] = result.off_route_samples;
  nlohmann::json changes = nlohmann::json::array();
  for (const nav::ContextChange& c : result.timeline) {
    changes.push_back({{"t", c.t_s}, {"to", c.to}});
  }
  summary["context_changes"] = std::move(changes);
  summary["events_passed"] = result.passed.size();
  std::printf("%s\n", summary.dump(2).c_str());
}

}  // namespace

void register_nav_replay(CLI::App& nav) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* cmd = nav.add_subcommand("replay", "Replay a drive: scene-context timeline (JSON) and an SVG of the map");
  add_map_options(*cmd, o->map);
  cmd->add_option("--trajectory", o->trajectory, "CSV with a header row t,x,y,yaw[,speed] (s, m, m, rad, m/s)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--route", o->route, "route JSON (default: the shortest route from the first to the last pose)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output directory (created): timeline.json, map.svg, route.json")->required();
  cmd->add_option("--rules", o->rules, "scene-context rules YAML (default: the shipped config/scene_contexts.yaml)")
      ->check(CLI::ExistingFile);
  cmd->callback([o] { run_replay(*o); });
}

}  // namespace navee::cli
