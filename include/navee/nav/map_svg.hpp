#pragma once
// An SVG picture of a replayed drive: the map's lanelets (light grey), crosswalks, stop lines and traffic
// lights, the route, the route's events, and the trajectory coloured by scene context, with a legend.
// North is up (map +y), the map is scaled to fit, and a scale bar gives metres.

#include <navee/nav/lookahead.hpp>
#include <navee/nav/map.hpp>
#include <navee/nav/scene_context.hpp>
#include <navee/nav/trajectory.hpp>

#include <string>
#include <vector>

namespace navee::nav {

// An extra point drawn over the drive in map coordinates (e.g. where each camera frame was taken): a small
// circle in `colour`, outlined red when `outlined`, with `title` as its tooltip (escaped).
struct MapSvgMarker {
  double x = 0.0, y = 0.0;  // map metres
  std::string colour = "#333333";
  bool outlined = false;
  std::string title;
};

struct MapSvgOptions {
  double drawing_px = 1000.0;  // the longer side of the map drawing
  double margin_px = 30.0;
  double legend_px = 270.0;    // width of the legend column on the right
  std::string title;           // shown above the drawing (escaped)
  std::vector<MapSvgMarker> markers;  // drawn after the trajectory; the drawing is fitted to include them
};

// The colour (#rrggbb) a context is drawn in: the default context first, then the rules in order.
std::string context_colour(const SceneContextRules& rules, const std::string& context);

std::string render_map_svg(const LaneletMap& map, const RouteLookahead& lookahead, const ReplayResult& replay,
                           const SceneContextRules& rules, const MapSvgOptions& options = {});

}  // namespace navee::nav
