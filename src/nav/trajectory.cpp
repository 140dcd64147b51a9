// Trajectory CSV (t,x,y,yaw[,speed]) with per-line errors, and speeds derived from positions.

#include <navee/core/csv_lines.hpp>
#include <navee/core/error.hpp>
#include <navee/nav/trajectory.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace navee::nav {

std::vector<TrajectoryPoint> parse_trajectory_csv(std::string_view text, const std::string& source_name) {
  std::vector<TrajectoryPoint> points;
  size_t columns = 0;  // 0 until the header has been read
  for_each_csv_line(text, [&](const CsvLine& line) {
    const std::span<const std::string_view> fields = line.fields;
    if (columns == 0) {
      const std::vector<std::string> names = csv_header_names(fields);
      const std::vector<std::string> four{"t", "x", "y", "yaw"};
      std::vector<std::string> five = four;
      five.push_back("speed");
      if (names != four && names != five) {
        fail("{}:{}: expected the header row 't,x,y,yaw' or 't,x,y,yaw,speed', got '{}'", source_name, line.number,
             line.text);
      }
      columns = names.size();
      return;
    }
    if (fields.size() != columns) {
      fail("{}:{}: expected {} comma-separated values ({}), got {}", source_name, line.number, columns,
           columns == 4 ? "t,x,y,yaw" : "t,x,y,yaw,speed", fields.size());
    }
    static constexpr const char* kNames[] = {"t", "x", "y", "yaw", "speed"};
    double v[5] = {};
    for (size_t c = 0; c < columns; ++c) {
      if (!csv_finite_number(fields[c], v[c])) {
        fail("{}:{}: column '{}': expected a finite number, got '{}'", source_name, line.number, kNames[c], fields[c]);
      }
    }
    TrajectoryPoint p{v[0], v[1], v[2], v[3], std::nullopt};
    if (columns == 5) {
      if (v[4] < 0.0) fail("{}:{}: column 'speed': expected a speed >= 0 m/s, got {}", source_name, line.number, v[4]);
      p.speed_mps = v[4];
    }
    if (!points.empty() && p.t_s < points.back().t_s) {
      fail("{}:{}: t={} is before the previous row's t={} (time must not decrease)", source_name, line.number, p.t_s,
           points.back().t_s);
    }
    points.push_back(p);
  });
  if (columns == 0) fail("{}: empty trajectory: expected a header row 't,x,y,yaw[,speed]' and poses", source_name);
  if (points.empty()) fail("{}: the trajectory has a header but no poses", source_name);
  return points;
}

std::vector<TrajectoryPoint> load_trajectory_csv(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("{}: cannot open trajectory", file.string());
  std::ostringstream text;
  text << in.rdbuf();
  return parse_trajectory_csv(text.str(), file.string());
}

std::vector<double> trajectory_speeds(std::span<const TrajectoryPoint> points) {
  std::vector<double> speeds(points.size(), 0.0);
  double last = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (points[i].speed_mps) {
      last = speeds[i] = *points[i].speed_mps;
      continue;
    }
    // Backward difference; the first point looks forward instead.
    const size_t a = i == 0 ? 0 : i - 1;
    const size_t b = i == 0 ? std::min<size_t>(1, points.size() - 1) : i;
    const double dt = points[b].t_s - points[a].t_s;
    if (dt > 0.0) last = std::hypot(points[b].x - points[a].x, points[b].y - points[a].y) / dt;
    speeds[i] = last;
  }
  return speeds;
}

ReplayResult replay_trajectory(const RouteLookahead& lookahead, std::span<const TrajectoryPoint> points,
                               const SceneContextRules& rules) {
  ReplayResult result;
  SceneContextTracker tracker(rules);
  const std::vector<double> speeds = trajectory_speeds(points);
  const auto& events = lookahead.events();
  std::vector<bool> passed(events.size(), false);
  std::optional<double> first_arc;
  std::optional<double> previous_arc;
  for (size_t i = 0; i < points.size(); ++i) {
    const TrajectoryPoint& p = points[i];
    ReplaySample sample{p, speeds[i], lookahead.match(p.x, p.y, p.yaw, previous_arc), tracker.state().current};
    if (sample.match) {
      const double arc = sample.match->arc_position_m;
      previous_arc = arc;
      if (!first_arc) first_arc = arc;
      sample.context = tracker.update(p.t_s, arc, speeds[i], events).current;
      for (size_t k = 0; k < events.size(); ++k) {
        // Only events the drive approached: ahead of (or at) where it joined the route.
        if (passed[k] || events[k].arc_position_m < *first_arc || arc < events[k].arc_position_m) continue;
        passed[k] = true;
        result.passed.push_back(PassedEvent{events[k], p.t_s});
      }
    } else {
      ++result.off_route_samples;
    }
    if (result.segments.empty() || result.segments.back().context != sample.context) {
      result.segments.push_back(ContextSegment{sample.context, i, i});
    } else {
      result.segments.back().last_sample = i;
    }
    result.samples.push_back(std::move(sample));
  }
  result.timeline = tracker.timeline();
  return result;
}

}  // namespace navee::nav
