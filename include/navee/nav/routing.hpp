#pragma once
// The routing graph for vehicles over a LaneletMap (Lanelet2's routing, reduced to what navigation
// needs): successors, left/right neighbours with lane-change permission from the shared line's
// type/subtype, and shortest routes by centerline length.

#include <navee/nav/map.hpp>

#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

namespace navee::nav {

struct RoutingOptions {
  double successor_tolerance_m = 0.01;  // bound ends/starts closer than this connect (or share node ids)
  double lane_change_cost_m = 5.0;      // added to the route cost per lane change (not to length_m)
};

// How route lanelet i+1 follows lanelet i.
enum class Transition { successor, lane_change_left, lane_change_right };

struct Route {
  std::vector<Id> lanelets;
  std::vector<Transition> transitions;  // size lanelets.size() - 1
  double length_m = 0.0;                // sum of the route lanelets' centerline lengths
};

struct Neighbour {
  Id lanelet = 0;
  bool lane_change_allowed = false;  // from this lanelet into the neighbour
  bool opposite = false;  // shares the bound but runs the other way (never a lane change)
};

// A pose in map metres; yaw (radians, counter-clockwise from +x) is optional.
struct Pose {
  double x = 0.0;
  double y = 0.0;
  std::optional<double> yaw;
};

class RoutingGraph {
 public:
  // Keeps a reference to `map`, which must outlive the graph.
  explicit RoutingGraph(const LaneletMap& map, RoutingOptions options = {});

  [[nodiscard]] const LaneletMap& map() const { return *map_; }

  // Vehicle-routable lanelets (passable by vehicles, not crosswalks/walkways).
  [[nodiscard]] bool routable(Id lanelet) const;
  [[nodiscard]] std::span<const Id> successors(Id lanelet) const;
  [[nodiscard]] std::span<const Id> predecessors(Id lanelet) const;
  [[nodiscard]] std::optional<Neighbour> left(Id lanelet) const;
  [[nodiscard]] std::optional<Neighbour> right(Id lanelet) const;

  // Dijkstra by centerline length (+ lane_change_cost_m per lane change). nullopt when no route
  // exists; throws navee::Error when an id is unknown or not routable.
  [[nodiscard]] std::optional<Route> shortest_route(Id from, Id to) const;
  // Between poses: each is matched to the routable lanelet containing it (nearest centerline, heading
  // closest to yaw when given); throws navee::Error when a pose is on no lanelet.
  [[nodiscard]] std::optional<Route> shortest_route(const Pose& from, const Pose& to) const;

  // The routable lanelet a pose lies in (nullopt when none); max_heading_error_rad gates by yaw.
  [[nodiscard]] std::optional<Id> match(const Pose& pose, double max_heading_error_rad = 1.0) const;

  // Autoware route input: the lanelet ids of the route segments, in order. Validates that each
  // consecutive pair is a successor or a neighbour (lane change) and throws navee::Error naming the pair
  // otherwise.
  [[nodiscard]] Route route_from_ids(std::span<const Id> lanelets) const;

 private:
  struct Node {
    std::vector<Id> successors;
    std::vector<Id> predecessors;
    std::optional<Neighbour> left;
    std::optional<Neighbour> right;
  };
  const LaneletMap* map_;
  RoutingOptions options_;
  std::unordered_map<Id, Node> nodes_;  // routable lanelets only
};

}  // namespace navee::nav
