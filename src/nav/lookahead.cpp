// RouteLookahead: pose matching against the route's centerlines, arc positions, events ahead.

#include <navee/core/error.hpp>
#include <navee/nav/geometry.hpp>
#include <navee/nav/lookahead.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace navee::nav {

RouteLookahead::RouteLookahead(const LaneletMap& map, std::vector<Id> route_lanelets, LookaheadOptions options)
    : lanelets_(std::move(route_lanelets)), options_(options) {
  if (lanelets_.empty()) fail("{}: the route has no lanelets", map.source);
  starts_.push_back(0.0);
  for (const Id id : lanelets_) {
    const Lanelet& ll = map.lanelet(id);
    if (ll.centerline.size() < 2) fail("{}: route lanelet {} has no centerline", map.source, id);
    lanelet_ptrs_.push_back(&ll);
    starts_.push_back(starts_.back() + ll.length);
  }
  events_ = collect_route_events(map, lanelets_);
}

std::optional<RouteMatch> RouteLookahead::match(double x, double y, double yaw,
                                                std::optional<double> previous_arc_m) const {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw)) return std::nullopt;
  std::vector<RouteMatch> candidates;
  std::vector<double> distances;
  for (size_t i = 0; i < lanelet_ptrs_.size(); ++i) {
    const auto& cl = lanelet_ptrs_[i]->centerline;
    const LineProjection proj = project(cl, Point2{x, y});
    if (proj.distance > options_.max_lateral_distance_m) continue;
    const double heading_error = normalize_angle(yaw - proj.heading);
    if (std::abs(heading_error) > options_.max_heading_error_rad) continue;
    candidates.push_back(RouteMatch{i, lanelets_[i], starts_[i] + proj.arc_length, proj.arc_length,
                                    proj.signed_offset, heading_error, proj.foot});
    distances.push_back(proj.distance);
  }
  if (candidates.empty()) return std::nullopt;
  size_t best = static_cast<size_t>(std::min_element(distances.begin(), distances.end()) - distances.begin());
  constexpr double kJump = 10.0;  // metres: farther from the last position than this is another pass
  if (previous_arc_m && std::abs(candidates[best].arc_position_m - *previous_arc_m) > kJump) {
    // Among the candidates about as near as the nearest, take the pass closest to the last position: a
    // route that overlaps itself must not make the arc position jump to the other pass.
    constexpr double kAsNear = 0.5;  // metres
    double best_jump = std::numeric_limits<double>::infinity();
    const double nearest = distances[best];
    for (size_t k = 0; k < candidates.size(); ++k) {
      if (distances[k] > nearest + kAsNear) continue;
      const double jump = std::abs(candidates[k].arc_position_m - *previous_arc_m);
      if (jump < best_jump) {
        best_jump = jump;
        best = k;
      }
    }
  }
  return candidates[best];
}

std::vector<UpcomingEvent> RouteLookahead::upcoming(double arc_position_m, double speed_mps,
                                                    std::optional<double> horizon_m,
                                                    std::optional<double> horizon_s) const {
  const double reach =
      horizon_reach(horizon_m, horizon_s, speed_mps).value_or(std::numeric_limits<double>::infinity());
  return upcoming_events(events_, arc_position_m, speed_mps, reach);
}

Point2 RouteLookahead::point_at_arc(double arc_position_m) const {
  const double s = std::clamp(arc_position_m, 0.0, length_m());
  size_t i = static_cast<size_t>(std::upper_bound(starts_.begin(), starts_.end(), s) - starts_.begin());
  i = std::clamp<size_t>(i, 1, lanelet_ptrs_.size()) - 1;
  return nav::point_at(lanelet_ptrs_[i]->centerline, s - starts_[i]);
}

double RouteLookahead::heading_at_arc(double arc_position_m) const {
  const double s = std::clamp(arc_position_m, 0.0, length_m());
  size_t i = static_cast<size_t>(std::upper_bound(starts_.begin(), starts_.end(), s) - starts_.begin());
  i = std::clamp<size_t>(i, 1, lanelet_ptrs_.size()) - 1;
  return heading_at(lanelet_ptrs_[i]->centerline, s - starts_[i]);
}

}  // namespace navee::nav
