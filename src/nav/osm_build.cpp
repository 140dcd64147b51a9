// Second loader pass: Lanelet2 meaning of the OSM relations (lanelets, areas, regulatory elements).

#include <navee/nav/geometry.hpp>

#include "nav/osm_build.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>
#include <unordered_set>

namespace navee::nav::detail {
namespace {

void warn(LaneletMap& map, const char* kind, Id id, std::string message) {
  map.warnings.push_back({kind, id, std::move(message)});
}

// Lanelet2's participant rules for lanelets without `participant:*` tags (vehicle traffic rules of
// GenericTrafficRules: unknown subtypes are not passable).
void derive_participants(Lanelet& ll) {
  const std::string& s = ll.subtype;
  ll.vehicle = s == "road" || s == "highway" || s == "play_street" || s == "bus_lane" || s == "emergency_lane";
  ll.pedestrian = s == "walkway" || s == "crosswalk" || s == "stairs" || s == "play_street" || s == "shared_walkway";
  ll.bicycle = s == "bicycle_lane" || s == "road" || s == "play_street" || s == "shared_walkway";
  // Explicit tags win (Lanelet2: "participant:vehicle=yes" etc., most specific first).
  auto override_with = [&](std::string_view key, bool& flag) {
    if (const auto v = ll.attributes.boolean(key)) flag = *v;
  };
  override_with("participant:vehicle", ll.vehicle);
  override_with("participant:vehicle:car", ll.vehicle);
  override_with("participant:pedestrian", ll.pedestrian);
  override_with("participant:bicycle", ll.bicycle);
}

// Exactly one way in `role` that exists in the map; warns and returns nullptr otherwise.
const Way* single_way(LaneletMap& map, const Relation& rel, const char* role, const char* kind) {
  const auto it = rel.roles.find(role);
  if (it == rel.roles.end() || it->second.empty()) {
    warn(map, kind, rel.id, fmt::format("has no {} bound; skipped", role));
    return nullptr;
  }
  if (it->second.size() != 1) {
    warn(map, kind, rel.id, fmt::format("has {} {} members, expected exactly one; skipped", it->second.size(), role));
    return nullptr;
  }
  const Member m = it->second.front();
  const Way* way = m.type == MemberType::way ? map.find_way(m.id) : nullptr;
  if (way == nullptr) {
    warn(map, kind, rel.id, fmt::format("{} bound references missing way {}; skipped", role, m.id));
    return nullptr;
  }
  return way;
}

// Lanelet2's geometry::align: each bound is turned so that the other bound's middle point lies on the
// correct side of it (left bound: the right bound lies to its right, and vice versa).
bool needs_inversion(const std::vector<Point2>& bound, const std::vector<Point2>& other, bool is_left) {
  const Point2 middle = other.size() > 2 ? other[other.size() / 2]
                                         : Point2{(other.front().x + other.back().x) * 0.5,
                                                  (other.front().y + other.back().y) * 0.5};
  const double offset = project(bound, middle).signed_offset;
  return is_left ? offset > 0.0 : offset < 0.0;
}

std::optional<Lanelet> build_lanelet(LaneletMap& map, const Relation& rel) {
  const Way* left = single_way(map, rel, "left", "lanelet");
  const Way* right = single_way(map, rel, "right", "lanelet");
  if (left == nullptr || right == nullptr) return std::nullopt;
  Lanelet ll;
  ll.id = rel.id;
  ll.left_bound = left->id;
  ll.right_bound = right->id;
  ll.left_points = map.way_points(left->id);
  ll.right_points = map.way_points(right->id);
  for (const auto* bound : {&ll.left_points, &ll.right_points}) {
    if (bound->size() < 2 || polyline_length(*bound) <= 0.0) {
      warn(map, "lanelet", rel.id,
           fmt::format("{} bound way {} is degenerate ({} points, zero length); skipped",
                       bound == &ll.left_points ? "left" : "right", bound == &ll.left_points ? left->id : right->id,
                       bound->size()));
      return std::nullopt;
    }
  }
  ll.left_inverted = needs_inversion(ll.left_points, ll.right_points, true);
  if (ll.left_inverted) std::reverse(ll.left_points.begin(), ll.left_points.end());
  ll.right_inverted = needs_inversion(ll.right_points, ll.left_points, false);
  if (ll.right_inverted) std::reverse(ll.right_points.begin(), ll.right_points.end());

  ll.centerline = centerline(ll.left_points, ll.right_points);
  if (const auto c = rel.roles.find("centerline"); c != rel.roles.end() && c->second.size() == 1) {
    const Member m = c->second.front();
    if (m.type == MemberType::way && map.find_way(m.id) != nullptr) {
      auto given = map.way_points(m.id);
      if (given.size() >= 2) {
        // A given centerline is used in driving direction, like the bounds.
        if (distance(given.front(), ll.centerline.back()) < distance(given.front(), ll.centerline.front()))
          std::reverse(given.begin(), given.end());
        ll.centerline = std::move(given);
      }
    } else {
      warn(map, "lanelet", rel.id, fmt::format("centerline references missing way {}; computed instead", m.id));
    }
  }
  ll.length = polyline_length(ll.centerline);

  ll.attributes = rel.attributes;
  ll.subtype = std::string(ll.attributes.get("subtype", "road"));
  ll.location = ll.attributes.get("location");
  ll.turn_direction = ll.attributes.get("turn_direction");
  ll.one_way = ll.attributes.boolean("one_way").value_or(true);
  ll.speed_limit_kmh = ll.attributes.number("speed_limit");
  derive_participants(ll);

  if (const auto regs = rel.roles.find("regulatory_element"); regs != rel.roles.end()) {
    for (const Member m : regs->second) {
      if (m.type == MemberType::relation && map.find_regulatory_element(m.id) != nullptr) {
        ll.regulatory_elements.push_back(m.id);
      } else {
        warn(map, "lanelet", rel.id, fmt::format("references missing regulatory element {}; reference dropped", m.id));
      }
    }
  }
  return ll;
}

// Joins ways end to end by shared node ids (either orientation), like Lanelet2's assembleBoundary.
// Returns an empty polygon when the ways do not form one closed chain.
std::vector<Point2> assemble_ring(const LaneletMap& map, const std::vector<Id>& way_ids) {
  std::vector<std::vector<Id>> pieces;
  for (Id w : way_ids) pieces.push_back(map.way(w).nodes);
  std::vector<Id> ring = pieces.front();
  pieces.erase(pieces.begin());
  while (!pieces.empty()) {
    const Id last = ring.back();
    auto it = std::find_if(pieces.begin(), pieces.end(),
                           [last](const std::vector<Id>& p) { return p.front() == last || p.back() == last; });
    if (it == pieces.end()) return {};
    if (it->back() == last) std::reverse(it->begin(), it->end());
    ring.insert(ring.end(), it->begin() + 1, it->end());
    pieces.erase(it);
  }
  std::vector<Point2> points;
  points.reserve(ring.size());
  for (Id n : ring) {
    const Node& node = map.node(n);
    points.push_back({node.x, node.y});
  }
  if (points.size() > 1 && ring.front() == ring.back()) points.pop_back();
  return points;
}

std::optional<Area> build_area(LaneletMap& map, const Relation& rel) {
  Area area;
  area.id = rel.id;
  area.attributes = rel.attributes;
  area.subtype = rel.subtype;
  for (const char* role : {"outer", "inner"}) {
    const auto it = rel.roles.find(role);
    if (it == rel.roles.end()) continue;
    const bool outer = std::string_view(role) == "outer";
    auto& target = outer ? area.outer : area.inner;
    for (const Member m : it->second) {
      if (m.type == MemberType::way && map.find_way(m.id) != nullptr) {
        target.push_back(m.id);
      } else {
        warn(map, "area", rel.id, fmt::format("{} member {} is not a way of the map", role, m.id));
        if (outer) return std::nullopt;  // an incomplete outer ring is no area
      }
    }
  }
  if (area.outer.empty()) {
    warn(map, "area", rel.id, "has no outer boundary; skipped");
    return std::nullopt;
  }
  area.outer_polygon = assemble_ring(map, area.outer);
  if (area.outer_polygon.size() < 3) {
    warn(map, "area", rel.id, "outer ways do not form a closed ring of at least 3 points; skipped");
    return std::nullopt;
  }
  if (const auto regs = rel.roles.find("regulatory_element"); regs != rel.roles.end()) {
    for (const Member m : regs->second) {
      if (m.type == MemberType::relation && map.find_regulatory_element(m.id) != nullptr) area.regulatory_elements.push_back(m.id);
      else warn(map, "area", rel.id, fmt::format("references missing regulatory element {}; reference dropped", m.id));
    }
  }
  return area;
}

bool member_exists(const LaneletMap& map, const Member& m) {
  switch (m.type) {
    case MemberType::node: return map.find_node(m.id) != nullptr;
    case MemberType::way: return map.find_way(m.id) != nullptr;
    case MemberType::relation: return map.find_relation(m.id) != nullptr;
  }
  return false;
}

std::optional<RegulatoryElement> build_regulatory_element(LaneletMap& map, const Relation& rel) {
  if (rel.subtype.empty()) {
    warn(map, "regulatory_element", rel.id, "has no 'subtype' tag; skipped");
    return std::nullopt;
  }
  RegulatoryElement reg;
  reg.id = rel.id;
  reg.subtype = rel.subtype;
  reg.attributes = rel.attributes;
  for (const auto& [role, members] : rel.roles) {
    std::vector<Member> kept;
    for (const Member m : members) {
      if (member_exists(map, m)) kept.push_back(m);
      else warn(map, "regulatory_element", rel.id, fmt::format("role '{}' references missing element {}; dropped", role, m.id));
    }
    if (!kept.empty()) reg.roles.emplace(role, std::move(kept));
  }
  return reg;
}

}  // namespace

void build_lanelet_layers(LaneletMap& map) {
  // Regulatory elements first: lanelets and areas keep only references that resolve.
  for (const Relation& rel : map.relations) {
    if (rel.type != "regulatory_element") continue;
    if (auto reg = build_regulatory_element(map, rel)) map.regulatory_elements.push_back(std::move(*reg));
  }
  map.reindex();
  for (const Relation& rel : map.relations) {
    if (rel.type == "lanelet") {
      if (auto ll = build_lanelet(map, rel)) map.lanelets.push_back(std::move(*ll));
    } else if (rel.type == "multipolygon") {
      if (auto area = build_area(map, rel)) map.areas.push_back(std::move(*area));
    }
  }
}

}  // namespace navee::nav::detail
