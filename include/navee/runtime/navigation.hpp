#pragma once
// The navigation side of the runtime: the route and the stream of poses, through the route lookahead and
// the scene-context tracker (with their hysteresis), to the current and the announced next context, and
// how fresh that knowledge is when a frame arrives. Thread-safe: poses may arrive while a frame runs.

#include <navee/nav/lookahead.hpp>
#include <navee/nav/map.hpp>
#include <navee/nav/scene_context.hpp>
#include <navee/runtime/exit_plan.hpp>

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace navee::runtime {

struct NavigationSnapshot {
  std::string context;                      // current (the default context before any matched pose)
  std::optional<std::string> next_context;  // announced ahead within the rules' horizons
  std::optional<double> next_distance_m;
  std::optional<double> pose_t_s, route_t_s;
  std::optional<double> arc_position_m;     // of the newest pose, when it matched the route
  std::optional<double> x, y;               // the newest pose
  bool on_route = false;                    // the newest pose matched the route
  bool changed = false;                     // the newest pose changed the current context
};

class NavigationTracker {
 public:
  // Keeps a reference to `map`, which must outlive the tracker.
  NavigationTracker(const nav::LaneletMap& map, nav::SceneContextRules rules);

  // A new route (the planner's): the lookahead is rebuilt and context tracking starts over on it.
  void set_route(std::vector<nav::Id> lanelets, double t_s);
  // A pose in the map frame; speed derived from the previous pose when not given. Times must not go
  // backwards (navee::Error otherwise).
  NavigationSnapshot on_pose(double t_s, double x, double y, double yaw, std::optional<double> speed_mps = std::nullopt);

  NavigationSnapshot snapshot() const;
  NavigationFreshness freshness(double t_s) const;
  std::vector<nav::ContextChange> timeline() const;  // every context change so far, over all routes
  // Route events of one kind ahead of the newest on-route pose within horizon_m, nearest first (empty
  // off the route or before a route): e.g. the traffic lights whose regulatory elements a traffic-light
  // answer is about.
  std::vector<nav::UpcomingEvent> upcoming(nav::EventKind kind, double horizon_m) const;
  const std::string& default_context() const { return rules_.default_context; }

 private:
  const nav::LaneletMap& map_;
  nav::SceneContextRules rules_;
  mutable std::mutex mutex_;
  std::unique_ptr<nav::RouteLookahead> lookahead_;
  std::unique_ptr<nav::SceneContextTracker> tracker_;
  std::vector<nav::ContextChange> past_timeline_;
  NavigationSnapshot state_;
  std::optional<double> previous_arc_;
  std::optional<double> last_x_, last_y_;
  double last_speed_ = 0.0;
};

}  // namespace navee::runtime
