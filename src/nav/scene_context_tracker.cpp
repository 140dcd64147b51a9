// SceneContextTracker: engages contexts from the route events around the vehicle, with hysteresis (enter
// reach, release reach, leave distance) per event and a minimum dwell per context.

#include <navee/core/error.hpp>
#include <navee/nav/scene_context.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace navee::nav {
namespace {

// Events are identified by what they are and where: the caller may rebuild its event list between updates.
bool same_event(const RouteEvent& a, const RouteEvent& b) {
  return a.kind == b.kind && a.lanelet_id == b.lanelet_id && a.element_id == b.element_id &&
         std::abs(a.arc_position_m - b.arc_position_m) < 1e-6;
}

bool triggers(const ContextRule& rule, EventKind kind) {
  return std::find(rule.events.begin(), rule.events.end(), kind) != rule.events.end();
}

double enter_reach(const ContextRule& rule, double speed_mps) {
  return horizon_reach(rule.enter_distance_m, rule.enter_time_s, speed_mps).value_or(rule.enter_distance_m);
}

// Once engaged, an event ahead is let go only beyond this: past the horizon, and never closer than a margin
// beyond the enter reach (else a time-only horizon at low speed would give no hysteresis at all).
double release_reach(const ContextRule& rule, double speed_mps) {
  const double horizon = horizon_reach(rule.horizon_m, rule.horizon_s, speed_mps).value_or(0.0);
  return std::max(horizon, enter_reach(rule, speed_mps) + rule.release_margin_m);
}

}  // namespace

SceneContextTracker::SceneContextTracker(SceneContextRules rules) : rules_(std::move(rules)) {
  state_.current = rules_.default_context;
}

double SceneContextTracker::min_dwell_of(const std::string& context) const {
  for (const ContextRule& r : rules_.contexts) {
    if (r.name == context) return r.min_dwell_s;
  }
  return rules_.default_min_dwell_s;
}

void SceneContextTracker::refresh_engaged(double arc_position_m, double speed_mps,
                                          std::span<const RouteEvent> route_events) {
  // Keep what is still within its band.
  std::vector<Engaged> kept;
  for (const Engaged& g : engaged_) {
    const auto it = std::find_if(route_events.begin(), route_events.end(),
                                 [&](const RouteEvent& e) { return same_event(e, g.event); });
    if (it == route_events.end()) continue;
    const ContextRule& rule = rules_.contexts[g.rule];
    const double d = it->arc_position_m - arc_position_m;
    if (d >= -rule.leave_distance_m && d <= release_reach(rule, speed_mps)) kept.push_back(Engaged{g.rule, *it});
  }
  // Engage what has come within the enter reach (or is passed but still within the leave distance, which
  // matters for the first pose and for poses that jump over the enter band).
  for (size_t ri = 0; ri < rules_.contexts.size(); ++ri) {
    const ContextRule& rule = rules_.contexts[ri];
    const double reach = enter_reach(rule, speed_mps);
    for (const RouteEvent& e : route_events) {
      if (!triggers(rule, e.kind)) continue;
      const double d = e.arc_position_m - arc_position_m;
      if (d < -rule.leave_distance_m || d > reach) continue;
      const bool already = std::any_of(kept.begin(), kept.end(), [&](const Engaged& g) {
        return g.rule == ri && same_event(g.event, e);
      });
      if (!already) kept.push_back(Engaged{ri, e});
    }
  }
  engaged_ = std::move(kept);
}

std::optional<ContextAhead> SceneContextTracker::find_next(double arc_position_m, double speed_mps,
                                                           std::span<const RouteEvent> route_events) const {
  std::optional<ContextAhead> best;
  int best_priority = std::numeric_limits<int>::min();
  for (size_t ri = 0; ri < rules_.contexts.size(); ++ri) {
    const ContextRule& rule = rules_.contexts[ri];
    const double announce = horizon_reach(rule.horizon_m, rule.horizon_s, speed_mps).value_or(0.0);
    const double reach = enter_reach(rule, speed_mps);
    for (const RouteEvent& e : route_events) {
      if (!triggers(rule, e.kind)) continue;
      const double d = e.arc_position_m - arc_position_m;
      if (d < 0.0 || d > std::max(announce, reach)) continue;
      const bool engaged = std::any_of(engaged_.begin(), engaged_.end(), [&](const Engaged& g) {
        return g.rule == ri && same_event(g.event, e);
      });
      if (engaged) continue;
      const double to_enter = std::max(0.0, d - reach);
      const bool better = !best || to_enter < best->distance_m - 1e-9 ||
                          (std::abs(to_enter - best->distance_m) <= 1e-9 && rule.priority > best_priority);
      if (!better) continue;
      best = ContextAhead{rule.name, to_enter, d, time_to_arrival(to_enter, speed_mps), e};
      best_priority = rule.priority;
    }
  }
  return best;
}

const SceneContextState& SceneContextTracker::update(double t_s, double arc_position_m, double speed_mps,
                                                     std::span<const RouteEvent> route_events) {
  if (!std::isfinite(t_s) || !std::isfinite(arc_position_m)) {
    fail("scene context: pose update with a non-finite time ({}) or arc position ({})", t_s, arc_position_m);
  }
  if (started_ && t_s < state_.t_s) {
    fail("scene context: time stamps must not decrease (got t={} after t={})", t_s, state_.t_s);
  }
  if (!std::isfinite(speed_mps) || speed_mps < 0.0) speed_mps = 0.0;

  refresh_engaged(arc_position_m, speed_mps, route_events);

  // The highest-priority engaged context (earlier rule on ties), held by its nearest engaged event.
  std::string desired = rules_.default_context;
  std::optional<RouteEvent> cause;
  int best_priority = std::numeric_limits<int>::min();
  size_t best_rule = rules_.contexts.size();
  double best_abs = std::numeric_limits<double>::infinity();
  for (const Engaged& g : engaged_) {
    const ContextRule& rule = rules_.contexts[g.rule];
    const double abs_d = std::abs(g.event.arc_position_m - arc_position_m);
    const bool better = rule.priority > best_priority ||
                        (rule.priority == best_priority && (g.rule < best_rule || (g.rule == best_rule && abs_d < best_abs)));
    if (!better) continue;
    best_priority = rule.priority;
    best_rule = g.rule;
    best_abs = abs_d;
    desired = rule.name;
    cause = g.event;
  }

  state_.changed = false;
  if (!started_) {
    started_ = true;
    state_.current = desired;
    state_.since_s = t_s;
    state_.cause = cause;
    state_.changed = true;
    timeline_.push_back(ContextChange{t_s, arc_position_m, "", desired, cause});
  } else if (desired != state_.current) {
    if (t_s - state_.since_s >= min_dwell_of(state_.current)) {
      timeline_.push_back(ContextChange{t_s, arc_position_m, state_.current, desired, cause});
      state_.current = desired;
      state_.since_s = t_s;
      state_.cause = cause;
      state_.changed = true;
    }
  } else {
    state_.cause = cause;  // the same context may be held by the next event of its kind
  }
  state_.t_s = t_s;
  state_.arc_position_m = arc_position_m;
  state_.next = find_next(arc_position_m, speed_mps, route_events);
  return state_;
}

}  // namespace navee::nav
