// Vehicle routing graph over a LaneletMap: successors, neighbours with lane-change permission, Dijkstra.

#include <navee/core/error.hpp>
#include <navee/nav/geometry.hpp>
#include <navee/nav/routing.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

namespace navee::nav {
namespace {

// Which way a line may be crossed, relative to the line's stored direction.
struct Crossing {
  bool to_left = false;   // from its right side to its left side
  bool to_right = false;  // from its left side to its right side
};

// Lanelet2's vehicle rules (GenericTrafficRules::laneChangeType): an explicit `lane_change` tag wins
// (Autoware maps use lane_change=no); otherwise thin/thick dashed lines may be crossed both ways,
// dashed_solid only from left to right, solid_dashed only from right to left, everything else not.
Crossing line_crossing(const Way& line) {
  Crossing c;
  if (const auto v = line.attributes.boolean("lane_change")) return {*v, *v};
  const auto left_tag = line.attributes.boolean("lane_change:left");
  const auto right_tag = line.attributes.boolean("lane_change:right");
  if (left_tag || right_tag) return {left_tag.value_or(false), right_tag.value_or(false)};
  if (line.type == "line_thin" || line.type == "line_thick") {
    if (line.subtype == "dashed") c = {true, true};
    else if (line.subtype == "dashed_solid") c = {false, true};
    else if (line.subtype == "solid_dashed") c = {true, false};
  }
  return c;
}

bool routable_lanelet(const Lanelet& ll) { return ll.vehicle && ll.subtype != "crosswalk" && ll.subtype != "walkway"; }

struct Cell {
  int64_t x;
  int64_t y;
  bool operator==(const Cell&) const = default;
};
struct CellHash {
  size_t operator()(const Cell& c) const {
    // Unsigned arithmetic: wrap-around is defined, signed overflow is not.
    return static_cast<size_t>(static_cast<uint64_t>(c.x) * 73856093ULL ^ static_cast<uint64_t>(c.y) * 19349663ULL);
  }
};
constexpr double kCellSize = 1.0;
Cell cell_of(Point2 p) {
  // Clamped so that hostile coordinates (1e300, NaN) cannot overflow the cast; real maps are far inside.
  auto cell = [](double v) {
    const double c = std::floor(v / kCellSize);
    return static_cast<int64_t>(std::isfinite(c) ? std::clamp(c, -1e15, 1e15) : 0.0);
  };
  return {cell(p.x), cell(p.y)};
}

}  // namespace

RoutingGraph::RoutingGraph(const LaneletMap& map, RoutingOptions options) : map_(&map), options_(options) {
  std::vector<const Lanelet*> lanelets;
  for (const Lanelet& ll : map.lanelets) {
    if (!routable_lanelet(ll) || ll.left_points.empty() || ll.right_points.empty()) continue;
    lanelets.push_back(&ll);
    nodes_.emplace(ll.id, Node{});
  }

  // Successors: this lanelet's bound ends coincide with the other's bound starts (shared nodes or
  // within the tolerance). A grid over left-bound start points keeps it linear in the map size.
  std::unordered_map<Cell, std::vector<const Lanelet*>, CellHash> starts;
  for (const Lanelet* ll : lanelets) starts[cell_of(ll->left_points.front())].push_back(ll);
  const double tol = options_.successor_tolerance_m;
  for (const Lanelet* from : lanelets) {
    const Point2 left_end = from->left_points.back();
    const Point2 right_end = from->right_points.back();
    const Cell c = cell_of(left_end);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = starts.find(Cell{c.x + dx, c.y + dy});
        if (it == starts.end()) continue;
        for (const Lanelet* to : it->second) {
          if (to == from) continue;
          if (distance(to->left_points.front(), left_end) <= tol && distance(to->right_points.front(), right_end) <= tol) {
            nodes_[from->id].successors.push_back(to->id);
            nodes_[to->id].predecessors.push_back(from->id);
          }
        }
      }
    }
  }

  // Neighbours: lanelets sharing a bound way.
  struct Use {
    const Lanelet* lanelet;
    bool left;  // the way is this lanelet's left bound
    bool inverted;
  };
  std::unordered_map<Id, std::vector<Use>> uses;
  for (const Lanelet* ll : lanelets) {
    uses[ll->left_bound].push_back({ll, true, ll->left_inverted});
    uses[ll->right_bound].push_back({ll, false, ll->right_inverted});
  }
  for (const auto& [way_id, list] : uses) {
    const Way& line = map.way(way_id);
    const Crossing crossing = line_crossing(line);
    for (const Use& a : list) {
      for (const Use& b : list) {
        if (a.lanelet == b.lanelet) continue;
        Neighbour n;
        n.lanelet = b.lanelet->id;
        if (a.left != b.left && a.inverted == b.inverted) {
          // Same direction: leaving `a` across its left bound means crossing the line to its left when
          // `a` runs along the line, to its right when `a` runs against it.
          const bool across_to_left = a.left != a.inverted;
          n.lane_change_allowed = across_to_left ? crossing.to_left : crossing.to_right;
        } else if (a.left == b.left && a.inverted != b.inverted) {
          n.opposite = true;
        } else {
          continue;  // geometrically inconsistent use of the same line
        }
        auto& slot = a.left ? nodes_[a.lanelet->id].left : nodes_[a.lanelet->id].right;
        if (!slot || (slot->opposite && !n.opposite)) slot = n;
      }
    }
  }
}

bool RoutingGraph::routable(Id lanelet) const { return nodes_.count(lanelet) != 0; }

std::span<const Id> RoutingGraph::successors(Id lanelet) const {
  const auto it = nodes_.find(lanelet);
  return it == nodes_.end() ? std::span<const Id>{} : std::span<const Id>(it->second.successors);
}

std::span<const Id> RoutingGraph::predecessors(Id lanelet) const {
  const auto it = nodes_.find(lanelet);
  return it == nodes_.end() ? std::span<const Id>{} : std::span<const Id>(it->second.predecessors);
}

std::optional<Neighbour> RoutingGraph::left(Id lanelet) const {
  const auto it = nodes_.find(lanelet);
  return it == nodes_.end() ? std::nullopt : it->second.left;
}

std::optional<Neighbour> RoutingGraph::right(Id lanelet) const {
  const auto it = nodes_.find(lanelet);
  return it == nodes_.end() ? std::nullopt : it->second.right;
}

std::optional<Route> RoutingGraph::shortest_route(Id from, Id to) const {
  for (Id id : {from, to}) {
    const Lanelet* ll = map_->find_lanelet(id);
    if (ll == nullptr) fail("{}: no lanelet with id {}", map_->source, id);
    if (!routable(id)) fail("{}: lanelet {} (subtype {}) is not routable for vehicles", map_->source, id, ll->subtype);
  }
  struct Visit {
    double cost;
    Id id;
    bool operator>(const Visit& o) const { return cost > o.cost; }
  };
  struct Back {
    Id prev = 0;
    Transition how = Transition::successor;
    bool has_prev = false;
  };
  std::unordered_map<Id, double> best;
  std::unordered_map<Id, Back> back;
  std::priority_queue<Visit, std::vector<Visit>, std::greater<>> queue;
  best[from] = map_->lanelet(from).length;
  back[from] = {};
  queue.push({best[from], from});
  auto relax = [&](Id current, double cost, Id next, Transition how, double penalty) {
    const double c = cost + map_->lanelet(next).length + penalty;
    const auto it = best.find(next);
    if (it != best.end() && it->second <= c) return;
    best[next] = c;
    back[next] = {current, how, true};
    queue.push({c, next});
  };
  while (!queue.empty()) {
    const Visit v = queue.top();
    queue.pop();
    if (v.cost > best[v.id]) continue;
    if (v.id == to) break;
    const Node& node = nodes_.at(v.id);
    for (Id s : node.successors) relax(v.id, v.cost, s, Transition::successor, 0.0);
    if (node.left && node.left->lane_change_allowed && !node.left->opposite)
      relax(v.id, v.cost, node.left->lanelet, Transition::lane_change_left, options_.lane_change_cost_m);
    if (node.right && node.right->lane_change_allowed && !node.right->opposite)
      relax(v.id, v.cost, node.right->lanelet, Transition::lane_change_right, options_.lane_change_cost_m);
  }
  if (best.count(to) == 0) return std::nullopt;
  Route route;
  for (Id id = to;;) {
    route.lanelets.push_back(id);
    const Back& b = back.at(id);
    if (!b.has_prev) break;
    route.transitions.push_back(b.how);
    id = b.prev;
  }
  std::reverse(route.lanelets.begin(), route.lanelets.end());
  std::reverse(route.transitions.begin(), route.transitions.end());
  for (Id id : route.lanelets) route.length_m += map_->lanelet(id).length;
  return route;
}

std::optional<Id> RoutingGraph::match(const Pose& pose, double max_heading_error_rad) const {
  std::optional<Id> best;
  double best_distance = std::numeric_limits<double>::infinity();
  const Point2 p{pose.x, pose.y};
  for (const Lanelet& ll : map_->lanelets) {
    if (!routable(ll.id)) continue;
    if (!inside_polygon(lanelet_polygon(ll), p)) continue;
    const LineProjection proj = project(ll.centerline, p);
    if (pose.yaw && std::abs(normalize_angle(*pose.yaw - proj.heading)) > max_heading_error_rad) continue;
    if (proj.distance < best_distance) {
      best_distance = proj.distance;
      best = ll.id;
    }
  }
  return best;
}

std::optional<Route> RoutingGraph::shortest_route(const Pose& from, const Pose& to) const {
  const auto a = match(from);
  if (!a) fail("{}: start pose ({}, {}) is on no routable lanelet", map_->source, from.x, from.y);
  const auto b = match(to);
  if (!b) fail("{}: goal pose ({}, {}) is on no routable lanelet", map_->source, to.x, to.y);
  return shortest_route(*a, *b);
}

Route RoutingGraph::route_from_ids(std::span<const Id> lanelets) const {
  if (lanelets.empty()) fail("{}: route has no lanelets", map_->source);
  Route route;
  for (size_t i = 0; i < lanelets.size(); ++i) {
    const Id id = lanelets[i];
    const Lanelet* ll = map_->find_lanelet(id);
    if (ll == nullptr) fail("{}: route lanelet {} (position {}) is not in the map", map_->source, id, i);
    if (!routable(id)) fail("{}: route lanelet {} (subtype {}) is not routable for vehicles", map_->source, id, ll->subtype);
    route.lanelets.push_back(id);
    route.length_m += ll->length;
    if (i == 0) continue;
    const Id prev = lanelets[i - 1];
    const Node& node = nodes_.at(prev);
    if (std::find(node.successors.begin(), node.successors.end(), id) != node.successors.end()) {
      route.transitions.push_back(Transition::successor);
    } else if (node.left && !node.left->opposite && node.left->lanelet == id) {
      route.transitions.push_back(Transition::lane_change_left);
    } else if (node.right && !node.right->opposite && node.right->lanelet == id) {
      route.transitions.push_back(Transition::lane_change_right);
    } else {
      fail("{}: route lanelet {} (position {}) is neither a successor nor a neighbour of lanelet {}", map_->source, id,
           i, prev);
    }
  }
  return route;
}

}  // namespace navee::nav
