// Trajectory CSV (t,x,y,yaw[,speed]) with per-line errors, and speeds derived from positions.

#include <navee/core/error.hpp>
#include <navee/nav/trajectory.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace navee::nav {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace

std::vector<TrajectoryPoint> parse_trajectory_csv(std::string_view text, const std::string& source_name) {
  std::vector<TrajectoryPoint> points;
  size_t columns = 0;  // 0 until the header has been read
  size_t line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') {
      if (end == text.size()) break;
      continue;
    }
    const std::vector<std::string_view> fields = split_commas(line);
    if (columns == 0) {
      std::vector<std::string> names;
      for (std::string_view f : fields) names.push_back(lower(f));
      const std::vector<std::string> four{"t", "x", "y", "yaw"};
      std::vector<std::string> five = four;
      five.push_back("speed");
      if (names != four && names != five) {
        fail("{}:{}: expected the header row 't,x,y,yaw' or 't,x,y,yaw,speed', got '{}'", source_name, line_no, line);
      }
      columns = names.size();
      if (end == text.size()) break;
      continue;
    }
    if (fields.size() != columns) {
      fail("{}:{}: expected {} comma-separated values ({}), got {}", source_name, line_no, columns,
           columns == 4 ? "t,x,y,yaw" : "t,x,y,yaw,speed", fields.size());
    }
    static constexpr const char* kNames[] = {"t", "x", "y", "yaw", "speed"};
    double v[5] = {};
    for (size_t c = 0; c < columns; ++c) {
      const std::string_view f = fields[c];
      const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v[c]);
      if (f.empty() || ec != std::errc() || ptr != f.data() + f.size() || !std::isfinite(v[c])) {
        fail("{}:{}: column '{}': expected a finite number, got '{}'", source_name, line_no, kNames[c], f);
      }
    }
    TrajectoryPoint p{v[0], v[1], v[2], v[3], std::nullopt};
    if (columns == 5) {
      if (v[4] < 0.0) fail("{}:{}: column 'speed': expected a speed >= 0 m/s, got {}", source_name, line_no, v[4]);
      p.speed_mps = v[4];
    }
    if (!points.empty() && p.t_s < points.back().t_s) {
      fail("{}:{}: t={} is before the previous row's t={} (time must not decrease)", source_name, line_no, p.t_s,
           points.back().t_s);
    }
    points.push_back(p);
    if (end == text.size()) break;
  }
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
