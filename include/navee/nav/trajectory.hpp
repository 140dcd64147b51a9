#pragma once
// Recorded drives: a trajectory CSV, and its replay over a route (lookahead + scene contexts), which is
// what `navee nav replay` writes as a timeline and draws as an SVG.
//
// CSV: a header row naming the columns t,x,y,yaw or t,x,y,yaw,speed (in that order), then one pose per row:
// t in seconds (non-decreasing), x/y in map metres, yaw in radians (counter-clockwise from east), speed in
// m/s (>= 0; derived from consecutive positions when the column is absent). Blank lines and lines starting
// with '#' are skipped.

#include <navee/nav/lookahead.hpp>
#include <navee/nav/scene_context.hpp>

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::nav {

struct TrajectoryPoint {
  double t_s = 0.0;
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  std::optional<double> speed_mps;
};

// Errors name the source and the line ("drive.csv:7: column 'yaw': expected a number, got 'north'").
std::vector<TrajectoryPoint> parse_trajectory_csv(std::string_view text, const std::string& source_name);
std::vector<TrajectoryPoint> load_trajectory_csv(const std::filesystem::path& file);

// The speed of each point: its own when given, else distance over time to the previous point (the next
// one for the first point; the last known speed when time does not advance).
std::vector<double> trajectory_speeds(std::span<const TrajectoryPoint> points);

struct ReplaySample {
  TrajectoryPoint pose;
  double speed_mps = 0.0;
  std::optional<RouteMatch> match;  // nullopt: off the route (the context is then left as it was)
  std::string context;              // current after this sample
};

// Consecutive samples with the same context (indices into ReplayResult::samples, inclusive).
struct ContextSegment {
  std::string context;
  size_t first_sample = 0;
  size_t last_sample = 0;
};

struct PassedEvent {
  RouteEvent event;
  double t_s = 0.0;  // time of the first sample at or beyond the event
};

struct ReplayResult {
  std::vector<ReplaySample> samples;
  std::vector<ContextChange> timeline;
  std::vector<ContextSegment> segments;
  std::vector<PassedEvent> passed;  // events ahead of the first matched pose that the drive reached
  size_t off_route_samples = 0;
};

ReplayResult replay_trajectory(const RouteLookahead& lookahead, std::span<const TrajectoryPoint> points,
                               const SceneContextRules& rules);

// Names written into the timeline JSON so that it says what it was made from.
struct ReplaySources {
  std::string map;
  std::string trajectory;
  std::string route;  // file, or how the route was derived
};

// The timeline as JSON text: sources, the route, every context change (t, arc position, from, to, the
// causing event), the context segments, the events passed, and all route events.
std::string replay_timeline_json(const ReplayResult& result, const RouteLookahead& lookahead,
                                 const SceneContextRules& rules, const ReplaySources& sources);

}  // namespace navee::nav
