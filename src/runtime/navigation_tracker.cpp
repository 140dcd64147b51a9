#include <navee/core/error.hpp>
#include <navee/runtime/navigation.hpp>

#include <cmath>

namespace navee::runtime {

NavigationTracker::NavigationTracker(const nav::LaneletMap& map, nav::SceneContextRules rules)
    : map_(map), rules_(std::move(rules)) {
  state_.context = rules_.default_context;
}

void NavigationTracker::set_route(std::vector<nav::Id> lanelets, double t_s) {
  auto lookahead = std::make_unique<nav::RouteLookahead>(map_, std::move(lanelets));
  std::lock_guard lock(mutex_);
  if (tracker_) past_timeline_.insert(past_timeline_.end(), tracker_->timeline().begin(), tracker_->timeline().end());
  lookahead_ = std::move(lookahead);
  tracker_ = std::make_unique<nav::SceneContextTracker>(rules_);
  previous_arc_.reset();
  state_.route_t_s = t_s;
}

NavigationSnapshot NavigationTracker::on_pose(double t_s, double x, double y, double yaw, std::optional<double> speed_mps) {
  std::lock_guard lock(mutex_);
  if (state_.pose_t_s && t_s < *state_.pose_t_s)
    fail("pose at t={} s is before the previous pose (t={} s): poses must arrive in time order", t_s, *state_.pose_t_s);
  double speed = 0.0;
  if (speed_mps) {
    speed = *speed_mps;
  } else if (state_.pose_t_s && last_x_ && t_s > *state_.pose_t_s) {
    speed = std::hypot(x - *last_x_, y - *last_y_) / (t_s - *state_.pose_t_s);
  }
  state_.pose_t_s = t_s;
  last_speed_ = speed;
  state_.x = last_x_ = x;
  state_.y = last_y_ = y;
  state_.changed = false;
  state_.on_route = false;
  state_.arc_position_m.reset();
  if (!lookahead_) return state_;  // no route: the context cannot be known (the planner's stale_route)
  const auto match = lookahead_->match(x, y, yaw, previous_arc_);
  if (!match) return state_;  // off the route: the context is left as it was
  previous_arc_ = match->arc_position_m;
  const nav::SceneContextState& s = tracker_->update(t_s, match->arc_position_m, speed, lookahead_->events());
  state_.on_route = true;
  state_.arc_position_m = match->arc_position_m;
  state_.changed = state_.context != s.current;
  state_.context = s.current;
  state_.next_context.reset();
  state_.next_distance_m.reset();
  if (s.next) {
    state_.next_context = s.next->context;
    state_.next_distance_m = s.next->distance_m;
  }
  return state_;
}

NavigationSnapshot NavigationTracker::snapshot() const {
  std::lock_guard lock(mutex_);
  return state_;
}

NavigationFreshness NavigationTracker::freshness(double t_s) const {
  std::lock_guard lock(mutex_);
  NavigationFreshness f;
  if (state_.pose_t_s) f.pose_age_s = std::max(0.0, t_s - *state_.pose_t_s);
  if (state_.route_t_s) f.route_age_s = std::max(0.0, t_s - *state_.route_t_s);
  return f;
}

std::vector<nav::UpcomingEvent> NavigationTracker::upcoming(nav::EventKind kind, double horizon_m) const {
  std::lock_guard lock(mutex_);
  std::vector<nav::UpcomingEvent> out;
  if (!lookahead_ || !state_.on_route || !previous_arc_) return out;
  for (auto& e : lookahead_->upcoming(*previous_arc_, last_speed_, horizon_m))
    if (e.event.kind == kind) out.push_back(std::move(e));
  return out;
}

std::vector<nav::ContextChange> NavigationTracker::timeline() const {
  std::lock_guard lock(mutex_);
  std::vector<nav::ContextChange> all = past_timeline_;
  if (tracker_) all.insert(all.end(), tracker_->timeline().begin(), tracker_->timeline().end());
  return all;
}

}  // namespace navee::runtime
