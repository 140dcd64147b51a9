#pragma once
// Scene contexts: which kind of scene the vehicle is in or about to enter (traffic_light_zone, crosswalk,
// intersection, ...; open_road when none applies), derived from the route events ahead and behind.
//
// Rules come from YAML (config/scene_contexts.yaml documents every key). A context becomes current when one
// of its events is within its enter distance (or enter time at the current speed); it then stays engaged
// until the vehicle has passed that event by the leave distance, or the event has fallen back beyond the
// release reach (the horizon, and at least the enter reach plus a margin) — so a position jittering around
// the enter distance does not flicker. The highest-priority engaged context wins, and no context is left
// before it has been current for its minimum dwell time.

#include <navee/nav/events.hpp>

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navee::nav {

struct ContextRule {
  std::string name;
  std::vector<EventKind> events;  // event kinds that trigger the context
  int priority = 0;               // higher wins when several contexts are engaged
  std::optional<double> horizon_m;  // announced as "next" within max(horizon_m, horizon_s * speed)
  std::optional<double> horizon_s;
  double enter_distance_m = 0.0;       // becomes current within max(enter_distance_m, enter_time_s * speed)
  std::optional<double> enter_time_s;
  double leave_distance_m = 0.0;       // stays current until the event is this far behind
  double release_margin_m = 5.0;       // ahead-side release beyond max(horizon, enter reach + margin)
  double min_dwell_s = 0.0;            // once current, kept at least this long
};

struct SceneContextRules {
  std::string default_context = "open_road";
  double default_min_dwell_s = 0.0;
  std::vector<ContextRule> contexts;
  std::string source = "<built-in>";  // where the rules came from, for messages and reports
};

// Parses and validates rules; errors name the source, the line and the key ("rules.yaml:12: contexts[1]
// (crosswalk).enter_distance_m: expected a number >= 0, got 'near'").
SceneContextRules parse_scene_context_rules(std::string_view yaml_text, const std::string& source_name);
SceneContextRules load_scene_context_rules(const std::filesystem::path& file);
// The shipped defaults (identical to config/scene_contexts.yaml; a test keeps them in step).
SceneContextRules default_scene_context_rules();

// The nearest context that will become current ahead.
struct ContextAhead {
  std::string context;
  double distance_m = 0.0;               // until the context's enter reach is met (0 when already met)
  double event_distance_m = 0.0;         // until the triggering event itself
  std::optional<double> time_to_arrival_s;  // of distance_m at the current speed
  RouteEvent event;
};

struct SceneContextState {
  double t_s = 0.0;
  double arc_position_m = 0.0;
  std::string current;
  double since_s = 0.0;                // when `current` became current
  std::optional<RouteEvent> cause;     // the event that holds `current` (none for the default context)
  std::optional<ContextAhead> next;    // nullopt when nothing is announced within the horizons
  bool changed = false;                // this update changed `current`
};

struct ContextChange {
  double t_s = 0.0;
  double arc_position_m = 0.0;
  std::string from;
  std::string to;
  std::optional<RouteEvent> cause;
};

class SceneContextTracker {
 public:
  explicit SceneContextTracker(SceneContextRules rules);

  // Feeds one pose: time stamp (non-decreasing, else navee::Error), arc position on the route, speed, and
  // the route's events (all of them: passed ones matter for the leave distance). The first update starts
  // the timeline with a change from "" to the initial context.
  const SceneContextState& update(double t_s, double arc_position_m, double speed_mps,
                                  std::span<const RouteEvent> route_events);

  const SceneContextState& state() const { return state_; }
  const std::vector<ContextChange>& timeline() const { return timeline_; }
  const SceneContextRules& rules() const { return rules_; }

 private:
  struct Engaged {
    size_t rule = 0;
    RouteEvent event;
  };
  double min_dwell_of(const std::string& context) const;
  void refresh_engaged(double arc_position_m, double speed_mps, std::span<const RouteEvent> route_events);
  std::optional<ContextAhead> find_next(double arc_position_m, double speed_mps,
                                        std::span<const RouteEvent> route_events) const;

  SceneContextRules rules_;
  std::vector<Engaged> engaged_;
  SceneContextState state_;
  std::vector<ContextChange> timeline_;
  bool started_ = false;
};

}  // namespace navee::nav
