// The replay timeline as JSON (DIR/timeline.json of `navee nav replay`).

#include <navee/nav/trajectory.hpp>

#include "events_json.hpp"

namespace navee::nav {
namespace {

double json_seconds(double v) { return std::round(v * 1000.0) / 1000.0; }

// Arc position of a sample; null when it was off the route.
nlohmann::ordered_json sample_arc(const ReplaySample& s) {
  return s.match ? nlohmann::ordered_json(json_metres(s.match->arc_position_m)) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::string replay_timeline_json(const ReplayResult& result, const RouteLookahead& lookahead,
                                 const SceneContextRules& rules, const ReplaySources& sources) {
  nlohmann::ordered_json j;
  j["map"] = sources.map;
  j["trajectory"] = sources.trajectory;
  j["rules"] = rules.source;
  j["route"] = {{"source", sources.route},
                {"lanelets", std::vector<Id>(lookahead.lanelets().begin(), lookahead.lanelets().end())},
                {"length_m", json_metres(lookahead.length_m())}};
  j["samples"] = result.samples.size();
  j["off_route_samples"] = result.off_route_samples;
  if (!result.samples.empty()) {
    j["t_start"] = json_seconds(result.samples.front().pose.t_s);
    j["t_end"] = json_seconds(result.samples.back().pose.t_s);
  }

  nlohmann::ordered_json changes = nlohmann::ordered_json::array();
  for (const ContextChange& c : result.timeline) {
    changes.push_back({{"t", json_seconds(c.t_s)},
                       {"arc_position_m", json_metres(c.arc_position_m)},
                       {"from", c.from.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(c.from)},
                       {"to", c.to},
                       {"cause", c.cause ? event_json(*c.cause) : nlohmann::ordered_json(nullptr)}});
  }
  j["context_changes"] = std::move(changes);

  nlohmann::ordered_json segments = nlohmann::ordered_json::array();
  for (const ContextSegment& s : result.segments) {
    const ReplaySample& a = result.samples[s.first_sample];
    const ReplaySample& b = result.samples[s.last_sample];
    segments.push_back({{"context", s.context},
                        {"t_start", json_seconds(a.pose.t_s)},
                        {"t_end", json_seconds(b.pose.t_s)},
                        {"arc_start_m", sample_arc(a)},
                        {"arc_end_m", sample_arc(b)},
                        {"samples", s.last_sample - s.first_sample + 1}});
  }
  j["segments"] = std::move(segments);

  nlohmann::ordered_json passed = nlohmann::ordered_json::array();
  for (const PassedEvent& p : result.passed) {
    nlohmann::ordered_json e = event_json(p.event);
    e["t"] = json_seconds(p.t_s);
    passed.push_back(std::move(e));
  }
  j["events_passed"] = std::move(passed);

  nlohmann::ordered_json all = nlohmann::ordered_json::array();
  for (const RouteEvent& e : lookahead.events()) all.push_back(event_json(e));
  j["route_events"] = std::move(all);
  return j.dump(2) + "\n";
}

}  // namespace navee::nav
